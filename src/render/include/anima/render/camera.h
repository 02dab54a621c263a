#pragma once
// Camera framing: where to put the eye so a character fills the picture, from its bounds.
// Y is up; characters face +z. The default view is 3/4 front: in front of the character,
// turned 35 degrees towards +x and looking slightly down. Framing works from the bounds alone,
// so assets in centimetres or metres frame the same.

#include <span>
#include <vector>

#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/skin/asset.h"

namespace anima::render {

struct Bounds {
  vec3 min{1e30f};
  vec3 max{-1e30f};

  bool valid() const { return min.x <= max.x && min.y <= max.y && min.z <= max.z; }
  void extend(const vec3& p) { min = glm::min(min, p); max = glm::max(max, p); }
  void extend(const Bounds& b) { if (b.valid()) { extend(b.min); extend(b.max); } }
  vec3 center() const { return 0.5f * (min + max); }
  vec3 size() const { return max - min; }
};

// Bounds of the asset posed by `model` (joint model transforms, skeleton.joint_count() of them):
// every mesh skinned on the CPU (morph targets ignored), plus the joint positions. An asset with
// neither meshes nor joints gives an Error. Allocates (setup-time helper, not a per-frame job).
Result<Bounds> posed_bounds(const Asset& asset, std::span<const mat4> model);

struct Camera {
  vec3 eye{0.0f, 1.0f, 5.0f};
  vec3 target{0.0f, 1.0f, 0.0f};
  vec3 up{0.0f, 1.0f, 0.0f};
  float fov_y_deg = 35.0f;
  float near_m = 0.05f;  // clip planes, in the asset's units despite the name
  float far_m = 100.0f;

  mat4 view() const;
  mat4 projection(float aspect) const;  // OpenGL clip space
  mat4 view_projection(float aspect) const { return projection(aspect) * view(); }
};

struct FramingOptions {
  float yaw_deg = 35.0f;    // turn of the eye around +y, from the +z front towards +x
  float pitch_deg = 12.0f;  // eye above the target, looking down
  float fov_y_deg = 35.0f;
  float margin = 1.15f;     // >1 leaves room around the bounds (1.15: the box fills ~87%)
};

// The camera that looks at the centre of `bounds` from the framing direction, at the smallest
// distance where all eight corners fit inside the picture (aspect = width / height) with the margin.
Camera frame_bounds(const Bounds& bounds, float aspect, const FramingOptions& options = {});

// A camera per frame that follows a moving character: one distance for all frames, the
// smallest that fits every frame's bounds around its own centre (so the size on screen stays
// steady), and the target is the bounds
// centre averaged over a centred window of `smoothing_frames` frames (so limb swing does not
// shake the picture). Returns one camera per entry of per_frame (invalid bounds are skipped
// when averaging; all invalid gives an empty vector).
std::vector<Camera> follow_cameras(std::span<const Bounds> per_frame, float aspect,
                                   int smoothing_frames, const FramingOptions& options = {});

}  // namespace anima::render
