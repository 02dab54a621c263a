// The viewer opens a window (under Xvfb), loads CesiumMan, renders a few frames and writes a
// screenshot that shows the model in the 3D view and the UI panel beside it.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <unistd.h>

#include <stb_image.h>

#include "anima/core/test_support.h"
#include "anima/viewer/viewer.h"

namespace anima {
namespace {

struct Picture {
  int w = 0, h = 0;
  std::vector<unsigned char> rgb;
  const unsigned char* at(int x, int y) const { return &rgb[(static_cast<std::size_t>(y) * w + x) * 3]; }
};

Picture read_png(const std::filesystem::path& p) {
  Picture pic;
  int n = 0;
  unsigned char* data = stbi_load(p.string().c_str(), &pic.w, &pic.h, &n, 3);
  if (data != nullptr) {
    pic.rgb.assign(data, data + static_cast<std::size_t>(pic.w) * pic.h * 3);
    stbi_image_free(data);
  }
  return pic;
}

// Share of pixels in [x0, x1) x [y0, y1) that differ from `ref` by more than 12 levels.
double share_differing(const Picture& p, int x0, int y0, int x1, int y1, const unsigned char* ref) {
  std::size_t differ = 0, total = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x, ++total) {
      const unsigned char* c = p.at(x, y);
      int d = 0;
      for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(c[k]) - int(ref[k])));
      differ += d > 12;
    }
  return total ? double(differ) / double(total) : 0.0;
}

TEST(Viewer, ScreenshotShowsTheModelAndThePanels) {
  if (std::getenv("DISPLAY") == nullptr) GTEST_SKIP() << "no DISPLAY (run under xvfb-run -a)";
  ANIMA_REQUIRE_ASSET(path, "gltf/CesiumMan.gltf");
  const auto out = std::filesystem::temp_directory_path() / ("anima-view-" + std::to_string(::getpid()) + ".png");
  viewer::ViewerOptions o;
  o.file = path;
  o.width = 960;
  o.height = 540;
  o.screenshot_path = out;
  o.after_frames = 5;
  o.vsync = false;
  auto st = viewer::run_viewer(o);
  ASSERT_TRUE(st.has_value()) << st.error().message();
  const Picture p = read_png(out);
  ASSERT_EQ(p.w, 960);
  ASSERT_EQ(p.h, 540);
  // The 3D view's background: the top-right corner (the panel sits on the left).
  const unsigned char* bg = p.at(p.w - 2, 2);
  // Right of the panel (x > 360): the model covers part of the view, not all of it.
  const double model = share_differing(p, 360, 0, p.w, p.h, bg);
  // The panel (x 10..340, y 10..300): UI text and widgets, not the 3D background.
  const double panel = share_differing(p, 10, 10, 340, 300, bg);
  std::printf("[ viewer   ] model covers %.1f%% of the view, the panel differs on %.1f%% of its area\n", 100 * model,
              100 * panel);
  EXPECT_GT(model, 0.03);
  EXPECT_LT(model, 0.6);
  EXPECT_GT(panel, 0.5);
  if (!std::getenv("ANIMA_KEEP_SCREENSHOT")) std::filesystem::remove(out);
  // A file that does not load is an error, not a crash.
  o.file = "/nonexistent/file.gltf";
  EXPECT_FALSE(viewer::run_viewer(o).has_value());
}

}  // namespace
}  // namespace anima
