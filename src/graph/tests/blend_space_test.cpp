#include <gtest/gtest.h>

#include <random>

#include "anima/graph/blend_space.h"

namespace anima::graph {
namespace {

TEST(BlendSpace1D, WeightsInterpolateBetweenNeighboursAndClampOutside) {
  const std::vector<float> x = {1.4f, 0.0f, 3.5f};  // walk, idle, run: any order
  const auto order = sort_1d(x);
  std::vector<float> w(3);
  blend_weights_1d(x, order, 0.7f, w);
  EXPECT_FLOAT_EQ(w[1], 0.5f);
  EXPECT_FLOAT_EQ(w[0], 0.5f);
  EXPECT_FLOAT_EQ(w[2], 0.0f);
  blend_weights_1d(x, order, 2.8f, w);
  EXPECT_NEAR(w[0], 1.0f / 3.0f, 1e-6f);
  EXPECT_NEAR(w[2], 2.0f / 3.0f, 1e-6f);
  blend_weights_1d(x, order, -5.0f, w);
  EXPECT_EQ(w[1], 1.0f);
  blend_weights_1d(x, order, 9.0f, w);
  EXPECT_EQ(w[2], 1.0f);
  blend_weights_1d(x, order, std::nanf(""), w);  // NaN: the first sample, never NaN weights
  EXPECT_EQ(w[1], 1.0f);
}

TEST(BlendSpace2D, TriangulationIsDelaunayAndWeightsReproduceThePoint) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<vec2> pts;
    for (int i = 0; i < 4 + trial; ++i) pts.push_back(vec2(u(rng), u(rng)));
    auto t = triangulate(pts);
    ASSERT_TRUE(t) << t.error().what;
    // Euler for a triangulated point set: triangles = 2 n - 2 - hull vertices.
    EXPECT_EQ(t->triangles.size(), 2 * pts.size() - 2 - t->hull.size());
    for (const auto& tri : t->triangles) {
      const vec2 a = pts[tri[0]], b = pts[tri[1]], c = pts[tri[2]];
      EXPECT_GT((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x), 0.0f);  // counter-clockwise
      for (std::size_t k = 0; k < pts.size(); ++k) {
        if (k == tri[0] || k == tri[1] || k == tri[2]) continue;
        const vec2 d = pts[k];
        const double ax = a.x - d.x, ay = a.y - d.y, bx = b.x - d.x, by = b.y - d.y, cx = c.x - d.x, cy = c.y - d.y;
        const double det = (ax * ax + ay * ay) * (bx * cy - cx * by) - (bx * bx + by * by) * (ax * cy - cx * ay) +
                           (cx * cx + cy * cy) * (ax * by - bx * ay);
        EXPECT_LT(det, 1e-4) << "point " << k << " inside a circumcircle (trial " << trial << ")";
      }
    }
    std::vector<float> w(pts.size());
    for (int q = 0; q < 50; ++q) {
      const vec2 p(u(rng) * 1.5f, u(rng) * 1.5f);
      blend_weights_2d(pts, *t, p, w);
      float sum = 0.0f;
      vec2 at(0.0f);
      int nonzero = 0;
      for (std::size_t k = 0; k < pts.size(); ++k) {
        EXPECT_GE(w[k], 0.0f);
        sum += w[k];
        at += w[k] * pts[k];
        nonzero += w[k] > 0.0f;
      }
      EXPECT_NEAR(sum, 1.0f, 1e-5f);
      EXPECT_LE(nonzero, 3);
      // Inside the hull the weights give back the point; outside, a point on the hull no farther
      // from p than any sample is.
      float nearest = 1e9f;
      for (const vec2& s : pts) nearest = std::min(nearest, glm::length(s - p));
      EXPECT_LE(glm::length(at - p), nearest + 1e-4f);
      bool inside = false;
      for (const auto& tri : t->triangles) {
        const vec2 a = pts[tri[0]], b = pts[tri[1]], c = pts[tri[2]];
        auto side = [](vec2 o, vec2 x, vec2 y) { return (x.x - o.x) * (y.y - o.y) - (x.y - o.y) * (y.x - o.x); };
        if (side(a, b, p) > 1e-4f && side(b, c, p) > 1e-4f && side(c, a, p) > 1e-4f) inside = true;
      }
      if (inside) {
        EXPECT_LT(glm::length(at - p), 1e-4f);
      }
    }
  }
}

TEST(BlendSpace2D, TheHintChangesNothingButTheSearch) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  std::vector<vec2> pts;
  for (int i = 0; i < 9; ++i) pts.push_back(vec2(u(rng), u(rng)));
  auto t = triangulate(pts);
  ASSERT_TRUE(t);
  EXPECT_TRUE(t->convex_hull);
  std::uint16_t hint = 0;
  std::vector<float> a(pts.size()), b(pts.size());
  vec2 p(0.0f);
  for (int step = 0; step < 2000; ++step) {
    p += vec2(u(rng), u(rng)) * 0.05f;  // a wandering stick, in and out of the hull
    p = glm::clamp(p, vec2(-4.0f), vec2(4.0f));
    blend_weights_2d(pts, *t, p, a);
    blend_weights_2d(pts, *t, p, b, &hint);
    for (std::size_t k = 0; k < pts.size(); ++k) ASSERT_NEAR(a[k], b[k], 1e-5f) << step;
  }
}

TEST(BlendSpace2D, ASampleAloneGetsAllTheWeight) {
  // The locomotion layout: idle at the centre, walk and run forward, strafes to the sides.
  const std::vector<vec2> pts = {{0, 0}, {0, 1.4f}, {0, 3.5f}, {-1.4f, 0}, {1.4f, 0}};
  auto t = triangulate(pts);
  ASSERT_TRUE(t);
  std::vector<float> w(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    blend_weights_2d(pts, *t, pts[k], w);
    EXPECT_NEAR(w[k], 1.0f, 1e-5f) << k;
  }
  blend_weights_2d(pts, *t, vec2(0.0f, 2.45f), w);  // halfway from walk to run
  EXPECT_NEAR(w[1], 0.5f, 1e-4f);
  EXPECT_NEAR(w[2], 0.5f, 1e-4f);
}

TEST(BlendSpace2D, DegenerateLayoutsAreErrors) {
  EXPECT_FALSE(triangulate(std::vector<vec2>{{0, 0}, {1, 0}}));
  const auto line = triangulate(std::vector<vec2>{{0, 0}, {1, 1}, {2, 2}, {3, 3}});
  ASSERT_FALSE(line);
  EXPECT_NE(line.error().what.find("line"), std::string::npos) << line.error().what;
  const auto dup = triangulate(std::vector<vec2>{{0, 0}, {1, 0}, {0, 1}, {1, 0}});
  ASSERT_FALSE(dup);
}

}  // namespace
}  // namespace anima::graph
