#pragma once
// The interactive viewer (`anima view FILE`): a GLFW window with the SceneRenderer drawing the
// asset and Dear ImGui panels around it.
//
//  - Opens any file the importers read (argument, or dropped on the window); orbit (left drag),
//    pan (right or middle drag), zoom (wheel), F frames the model.
//  - Panels: clips (click to cross-fade to one), timeline (play/pause/step/scrub/speed), the
//    animation controller's tracks (weight, speed, enabled, cross-fade buttons), the skeleton
//    tree (select a joint to see its transforms; the selection is highlighted in the 3D view,
//    where a click near a joint selects it), display toggles (skeleton, wireframe, grid, normal
//    maps, joint axes, bounds, normals, tangents, LBS/DQS, GPU/CPU skinning), morph-target
//    weights, wrinkle-map region weights, stats (joints, vertices, materials' shading, update
//    and render milliseconds).
//  - IK panel: two-bone, look-at, CCD and FABRIK requests (anima::ik) run in order on every
//    frame's pose after the animation controller, each with its target (two-bone: and pole)
//    drawn as a gizmo in the 3D view. A left press within 10 px of a gizmo grabs it (the camera
//    does not orbit): dragging moves it in the plane facing the camera, Shift + vertical drag
//    moves it along the eye's ray (up: away). See ik_tools.h.
//  - F12 (or the Screenshot button) writes the window to a PNG. With screenshot_path set, the
//    viewer renders after_frames frames, writes the screenshot and returns (for tests under
//    Xvfb: `xvfb-run -a anima view FILE --screenshot OUT.png --after-frames N`).
//
// Everything GL runs on the calling thread; the window owns the only context.

#include <filesystem>
#include <string>

#include "anima/core/result.h"

namespace anima::viewer {

struct ViewerOptions {
  std::filesystem::path file;             // may be empty: an empty scene until a file is dropped
  int width = 1280, height = 720;         // window size in pixels
  std::filesystem::path screenshot_path;  // non-empty: screenshot after after_frames, then exit
  int after_frames = 10;
  bool vsync = true;
  // Debug drawing at start (the display panel toggles it): joint axes, bounds (per-joint boxes,
  // the mesh's box and sphere), vertex normals, tangents and bitangents.
  bool debug_axes = false, debug_bounds = false, debug_normals = false, debug_tangents = false;
  std::string selected_joint;  // a joint name selected at start (highlighted); empty: none
  // Adds a two-bone IK request at start, on the selected joint's limb (or a leg found by name),
  // so a screenshot shows the IK gizmos and the solve.
  bool ik_demo = false;
  // Switches to the ragdoll after the first frame (the Physics panel's button), so a screenshot
  // shows it fallen. Needs a humanoid.
  bool ragdoll = false;
};

// Runs until the window closes (or the screenshot is written). Errors: no display, no 4.5 core
// context, a file that does not load (as the importers report it), a screenshot that cannot be
// written.
Status run_viewer(const ViewerOptions& options);

}  // namespace anima::viewer
