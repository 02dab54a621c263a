// SceneRenderer::set_static_mesh: a model-space mesh drawn with the scene (the IK demo's terrain).
// Without one (or after removing it) the picture is byte-identical to a renderer that never had
// one; a wall behind the figure fills its projected rectangle and hides nothing of the figure;
// a wall in front hides the figure; vertex colours (set and replaced in place) tint it; bad
// input is an Error. Needs an EGL display (skips with a message otherwise).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "anima/render/camera.h"
#include "anima/render/renderer.h"
#include "test_context.h"
#include "test_figure.h"

namespace anima::render {
namespace {

constexpr int kW = 320;
constexpr int kH = 240;
const vec3 kClear(0.10f, 0.80f, 0.15f);  // a green nothing in the scene has

RenderOptions options() { return test::plain_options(kW, kH, kClear); }

// Looking straight down -z at the figure, so walls at constant z project to rectangles.
Camera front_camera() {
  Camera c;
  c.eye = vec3(0.0f, 1.0f, 5.0f);
  c.target = vec3(0.0f, 1.0f, 0.0f);
  return c;
}

vec2 project(const Camera& camera, const vec3& p) {
  const vec4 c = camera.view_projection(static_cast<float>(kW) / kH) * vec4(p, 1.0f);
  const vec3 ndc = vec3(c) / c.w;
  return vec2((ndc.x * 0.5f + 0.5f) * kW, (1.0f - (ndc.y * 0.5f + 0.5f)) * kH);
}

struct Wall {
  std::vector<vec3> positions, normals;
  std::vector<vec4> colors;
  std::vector<std::uint32_t> indices{0, 1, 2, 0, 2, 3};
};
// A quad at depth z, x in [-w, w], y in [y0, y1], facing +z (towards the camera).
Wall wall(float z, float w, float y0, float y1, vec4 color) {
  Wall q;
  q.positions = {{-w, y0, z}, {w, y0, z}, {w, y1, z}, {-w, y1, z}};
  q.normals.assign(4, vec3(0, 0, 1));
  q.colors.assign(4, color);
  return q;
}

const std::uint8_t* px(const Image& im, int x, int y) { return &im.rgba8[(static_cast<std::size_t>(y) * im.width + x) * 4]; }
bool is_background(const Image& im, int x, int y) {
  const std::uint8_t* p = px(im, x, y);
  return std::abs(p[0] - static_cast<int>(std::lround(kClear.r * 255))) <= 3 &&
         std::abs(p[1] - static_cast<int>(std::lround(kClear.g * 255))) <= 3 &&
         std::abs(p[2] - static_cast<int>(std::lround(kClear.b * 255))) <= 3;
}
// Red clearly dominant (the wall's colour), blue clearly dominant.
bool reddish(const Image& im, int x, int y) { const auto* p = px(im, x, y); return p[0] > p[1] + 40 && p[0] > p[2] + 40; }
bool bluish(const Image& im, int x, int y) { const auto* p = px(im, x, y); return p[2] > p[0] + 40 && p[2] > p[1] + 40; }

// The projected rectangle of a wall, shrunk by `inset` pixels (MSAA edge samples stay out).
struct Rect { int x0, y0, x1, y1; bool contains(int x, int y) const { return x >= x0 && x < x1 && y >= y0 && y < y1; } };
Rect projected(const Camera& c, const Wall& q, int inset) {
  const vec2 a = project(c, q.positions[3]), b = project(c, q.positions[1]);  // top left, bottom right
  return {static_cast<int>(std::ceil(std::min(a.x, b.x))) + inset, static_cast<int>(std::ceil(std::min(a.y, b.y))) + inset,
          static_cast<int>(std::floor(std::max(a.x, b.x))) - inset, static_cast<int>(std::floor(std::max(a.y, b.y))) - inset};
}

TEST(StaticMesh, NoneOrRemovedLeavesThePictureByteIdentical) {
  REQUIRE_EGL();
  const Asset asset = test::make_test_figure();
  auto plain = SceneRenderer::create(*ctx, asset, options());
  auto with = SceneRenderer::create(*ctx, asset, options());
  ASSERT_TRUE(plain && with);
  const Camera camera = front_camera();
  Image a, b, c;
  ASSERT_TRUE((*plain)->render(camera, a));
  EXPECT_EQ((*with)->static_mesh_vertex_count(), 0u);
  const Wall q = wall(-1.0f, 1.5f, 0.0f, 2.0f, vec4(1, 0, 0, 1));
  ASSERT_TRUE((*with)->set_static_mesh(q.positions, q.normals, q.colors, q.indices));
  EXPECT_EQ((*with)->static_mesh_vertex_count(), 4u);
  ASSERT_TRUE((*with)->render(camera, b));
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.rgba8.size(); ++i) differ += a.rgba8[i] != b.rgba8[i];
  EXPECT_GT(differ, 10000u);  // the wall is there
  ASSERT_TRUE((*with)->set_static_mesh({}, {}, {}, {}));
  EXPECT_EQ((*with)->static_mesh_vertex_count(), 0u);
  ASSERT_TRUE((*with)->render(camera, c));
  EXPECT_EQ(a.rgba8, c.rgba8);
}

TEST(StaticMesh, AWallBehindFillsItsRectangleAndHidesNothingOfTheFigure) {
  REQUIRE_EGL();
  const Asset asset = test::make_test_figure();
  auto r = SceneRenderer::create(*ctx, asset, options());
  // The same scene on a magenta background: pixels equal in both are covered by the figure alone
  // (no background in their samples), so nothing behind the figure may change them.
  RenderOptions magenta = options();
  magenta.clear_color = vec3(0.9f, 0.1f, 0.8f);
  auto r2 = SceneRenderer::create(*ctx, asset, magenta);
  ASSERT_TRUE(r && r2);
  const Camera camera = front_camera();
  Image a, a2, b;
  ASSERT_TRUE((*r)->render(camera, a));
  ASSERT_TRUE((*r2)->render(camera, a2));
  const Wall q = wall(-1.0f, 1.5f, 0.0f, 2.0f, vec4(1, 0, 0, 1));
  ASSERT_TRUE((*r)->set_static_mesh(q.positions, q.normals, q.colors, q.indices, vec4(0.9f, 0.9f, 0.9f, 1.0f)));
  ASSERT_TRUE((*r)->render(camera, b));
  const Rect inside = projected(camera, q, 2), outside = projected(camera, q, -2);
  ASSERT_GT(inside.x1 - inside.x0, 100);
  ASSERT_GT(inside.y1 - inside.y0, 60);
  std::size_t solid = 0, edge = 0, wall_pixels = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      if (std::memcmp(px(a, x, y), px(a2, x, y), 4) == 0 && !is_background(a, x, y)) {
        ++solid;
        ASSERT_EQ(std::memcmp(px(a, x, y), px(b, x, y), 4), 0) << x << ", " << y;  // the figure is in front
      } else if (!is_background(a, x, y)) {
        ++edge;  // part figure, part background (now part wall)
      } else if (inside.contains(x, y)) {
        ASSERT_TRUE(reddish(b, x, y)) << x << ", " << y;
        ++wall_pixels;
      } else if (!outside.contains(x, y)) {
        ASSERT_EQ(std::memcmp(px(a, x, y), px(b, x, y), 4), 0) << x << ", " << y;  // nothing drawn there
      }
    }
  EXPECT_GT(solid, 3000u);  // 3771 measured, 528 edge pixels, 18859 of the wall
  EXPECT_LT(edge, solid / 2);
  EXPECT_GT(wall_pixels, 15000u);
}

TEST(StaticMesh, AWallInFrontHidesTheFigureAndColoursCanBeReplaced) {
  REQUIRE_EGL();
  const Asset asset = test::make_test_figure();
  auto r = SceneRenderer::create(*ctx, asset, options());
  ASSERT_TRUE(r);
  const Camera camera = front_camera();
  // Covers the figure's legs (y 0.2..0.8 m) from z = +0.5 m; normals left out (computed).
  const Wall q = wall(0.5f, 0.6f, 0.2f, 0.8f, vec4(0, 0, 1, 1));
  ASSERT_TRUE((*r)->set_static_mesh(q.positions, {}, q.colors, q.indices));
  Image b;
  ASSERT_TRUE((*r)->render(camera, b));
  const Rect inside = projected(camera, q, 2);
  std::size_t blue = 0, total = 0;
  for (int y = inside.y0; y < inside.y1; ++y)
    for (int x = inside.x0; x < inside.x1; ++x) {
      ++total;
      blue += bluish(b, x, y);
    }
  ASSERT_GT(total, 2000u);
  EXPECT_EQ(blue, total);  // no pixel of the legs shows through
  // Above the wall the figure is still drawn.
  std::size_t figure_above = 0;
  const int top = static_cast<int>(project(camera, vec3(0, 0.85f, 0)).y);
  for (int y = 0; y < top; ++y)
    for (int x = 0; x < kW; ++x) figure_above += !is_background(b, x, y);
  EXPECT_GT(figure_above, 1000u);

  // New colours in place: red now, the wall's pixels follow.
  const std::vector<vec4> red(4, vec4(1, 0, 0, 1));
  ASSERT_TRUE((*r)->set_static_mesh_colors(red));
  ASSERT_TRUE((*r)->render(camera, b));
  std::size_t now_red = 0;
  for (int y = inside.y0; y < inside.y1; ++y)
    for (int x = inside.x0; x < inside.x1; ++x) now_red += reddish(b, x, y);
  EXPECT_EQ(now_red, total);
  EXPECT_FALSE((*r)->set_static_mesh_colors(std::vector<vec4>(3, vec4(1))));
}

TEST(StaticMesh, BadInputIsAnError) {
  REQUIRE_EGL();
  const Asset asset = test::make_test_figure();
  auto r = SceneRenderer::create(*ctx, asset, options());
  ASSERT_TRUE(r);
  const Wall q = wall(0.0f, 1.0f, 0.0f, 1.0f, vec4(1));
  SceneRenderer& s = **r;
  auto message = [](const Status& st) { return st ? std::string() : st.error().message(); };
  EXPECT_NE(message(s.set_static_mesh(q.positions, std::vector<vec3>(3), q.colors, q.indices)).find("3 normals"), std::string::npos);
  EXPECT_NE(message(s.set_static_mesh(q.positions, q.normals, std::vector<vec4>(5), q.indices)).find("5 colours"), std::string::npos);
  EXPECT_NE(message(s.set_static_mesh(q.positions, q.normals, q.colors, std::vector<std::uint32_t>{0, 1})).find("whole triangles"),
            std::string::npos);
  EXPECT_NE(message(s.set_static_mesh(q.positions, q.normals, q.colors, std::vector<std::uint32_t>{0, 1, 4})).find("past the 4"),
            std::string::npos);
  std::vector<vec3> bad = q.positions;
  bad[2].y = NAN;
  EXPECT_NE(message(s.set_static_mesh(bad, q.normals, q.colors, q.indices)).find("non-finite"), std::string::npos);
  EXPECT_EQ(s.static_mesh_vertex_count(), 0u);  // nothing was set
}

}  // namespace
}  // namespace anima::render
