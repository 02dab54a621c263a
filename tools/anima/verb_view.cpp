// anima view [FILE] [--size WxH] [--screenshot OUT.png --after-frames N]
// The interactive viewer (GLFW + Dear ImGui); see src/viewer/include/anima/viewer/viewer.h.
#include <cstdio>
#include <string>

#include "anima/core/file.h"
#include "anima/viewer/viewer.h"
#include "verbs.h"

namespace anima::tool {

void add_view_verb(CLI::App& app) {
  struct Options {
    std::string file, size = "1280x720", screenshot;
    int after_frames = 10;
    bool ragdoll = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* verb = app.add_subcommand("view", "Open an asset in the interactive viewer (needs a display)");
  verb->footer(
      "Mouse: left drag orbits, right or middle drag pans, the wheel zooms; F frames the model, F12 writes a\n"
      "screenshot. Drop a file on the window to open it. Panels: clips, timeline, controller tracks,\n"
      "skeleton, display (skeleton, wireframe, grid, LBS/DQS, GPU/CPU skinning), morph targets, IK, physics\n"
      "(the Ragdoll button turns a humanoid into a ragdoll; then a click on a body pushes it), stats.\n"
      "Without a display: xvfb-run -a anima view FILE --screenshot OUT.png --after-frames N\n"
      "Examples:\n"
      "  anima view CesiumMan.gltf\n"
      "  anima view walk.fbx --size 1920x1080\n"
      "  xvfb-run -a anima view CesiumMan.gltf --screenshot shot.png --after-frames 5\n"
      "  xvfb-run -a anima view CesiumMan.gltf --ragdoll --screenshot fallen.png --after-frames 90");
  verb->add_option("file", opt->file, "Asset file (optional: drop one on the window)");
  verb->add_option("--size", opt->size, "Window size WxH (default 1280x720)");
  auto* shot = verb->add_option("--screenshot", opt->screenshot, "Render, write this PNG and exit");
  verb->add_flag("--ragdoll", opt->ragdoll, "Start as a ragdoll (after the first frame)");
  verb->add_option("--after-frames", opt->after_frames, "Frames rendered before the screenshot (default 10)")
      ->needs(shot)
      ->check(CLI::Range(1, 100000));
  add_verb(app, verb, [opt]() -> int {
    int w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(opt->size.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X'))
      return report_error(make_error("--size must look like 1280x720, got '" + opt->size + "'")), 2;
    if (!opt->screenshot.empty() && extension_of(opt->screenshot) != ".png")
      return report_error(make_error("--screenshot writes PNG: use a .png name", {}, opt->screenshot)), 2;
    viewer::ViewerOptions o;
    o.file = opt->file;
    o.width = w;
    o.height = h;
    o.screenshot_path = opt->screenshot;
    o.after_frames = opt->after_frames;
    o.vsync = opt->screenshot.empty();
    o.ragdoll = opt->ragdoll;
    auto st = viewer::run_viewer(o);
    if (!st) return report_error(st.error().in_file(opt->file));
    if (!opt->screenshot.empty()) std::printf("%s\n", opt->screenshot.c_str());
    return 0;
  });
}

}  // namespace anima::tool
