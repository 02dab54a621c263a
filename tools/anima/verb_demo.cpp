// anima demo [--out DIR] [--size WxH] [--seconds S]: the procedural character walks, then runs,
// rendered to DIR/demo.mp4 and DIR/demo.png with no asset files and no display.
#include <chrono>
#include <cstdio>
#include <string>

#include "anima/procedural/humanoid.h"
#include "anima/render/demo.h"
#include "anima/render/video.h"
#include "verbs.h"

namespace anima::tool {

void add_demo_verb(CLI::App& app) {
  struct Options {
    std::string out = "out", size = "960x540";
    float seconds = 6.0f;
    int fps = 30;
    bool no_video = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* verb = app.add_subcommand("demo", "Render the built-in demo: a procedural character walks, then runs");
  verb->footer(
      "Builds the procedural humanoid (no asset files), crossfades its walk into its run halfway through\n"
      "(0.5 s, phase-synchronized, root motion continuous), and films it with a following camera at a\n"
      "3/4 front view. Writes DIR/demo.mp4 (needs ffmpeg) and DIR/demo.png (a contact sheet of 12 frames).\n"
      "Examples:\n"
      "  anima demo\n"
      "  anima demo --out /tmp/demo --size 640x360 --seconds 4\n"
      "  anima demo --no-video");
  verb->add_option("--out", opt->out, "Output folder (default out/; created when missing)");
  verb->add_option("--size", opt->size, "Frame size WxH (default 960x540)");
  verb->add_option("--seconds", opt->seconds, "Length in seconds (default 6)");
  verb->add_option("--fps", opt->fps, "Frames per second (default 30)");
  verb->add_flag("--no-video", opt->no_video, "Only write the contact sheet (no ffmpeg needed)");
  add_verb(app, verb, [opt]() -> int {
    render::DemoSettings settings;
    int w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(opt->size.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X'))
      return report_error(make_error("--size must look like 960x540, got '" + opt->size + "'"));
    settings.width = w;
    settings.height = h;
    settings.seconds = opt->seconds;
    settings.fps = opt->fps;
    settings.out_dir = opt->out;
    settings.video = !opt->no_video;
    if (settings.video)
      if (auto ffmpeg = render::find_ffmpeg(); !ffmpeg)
        return report_error(make_error(ffmpeg.error().what + " (or pass --no-video)", ffmpeg.error().where));
    const auto start = std::chrono::steady_clock::now();
    auto asset = procedural::make_humanoid();
    if (!asset) return report_error(asset.error());
    auto outputs = render::render_demo(*asset, settings);
    if (!outputs) return report_error(outputs.error());
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr, "anima: demo: %d frames, %.1f m travelled, %.1f s\n", outputs->frames, outputs->distance_m,
                 seconds);
    if (!outputs->video.empty()) std::printf("%s\n", outputs->video.c_str());
    std::printf("%s\n", outputs->sheet.c_str());
    return 0;
  });
}

}  // namespace anima::tool
