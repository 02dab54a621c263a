// Shapes: every test against an independent brute force (ray marching, point sampling, the
// edge-crossing criterion for convex polyhedra) on random cases.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "anima/physics/shapes.h"

namespace {

using namespace anima;
using namespace anima::physics;

struct Rng {
  std::mt19937 g;
  explicit Rng(unsigned seed) : g(seed) {}
  float uniform(float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(g); }
  vec3 vec(float lo, float hi) { return vec3(uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)); }
  quat rotation() {
    std::normal_distribution<float> n;
    return glm::normalize(quat(n(g), n(g), n(g), n(g)));
  }
  Obb box(float spread, float min_extent, float max_extent) {
    Obb b;
    b.center = vec(-spread, spread);
    b.axes = glm::mat3_cast(rotation());
    b.half_extents = vec(min_extent, max_extent);
    return b;
  }
};

std::array<vec3, 8> corners(const Obb& b) {
  std::array<vec3, 8> c;
  for (int i = 0; i < 8; ++i) {
    const vec3 s((i & 1) ? 1.0f : -1.0f, (i & 2) ? 1.0f : -1.0f, (i & 4) ? 1.0f : -1.0f);
    c[std::size_t(i)] = b.to_world(s * b.half_extents);
  }
  return c;
}

TEST(Shapes, EigenDecompositionOfSymmetricMatrices) {
  Rng rng(1);
  for (int k = 0; k < 200; ++k) {
    // A random symmetric matrix with known spectrum: R diag(l) R^T.
    const mat3 r = glm::mat3_cast(rng.rotation());
    const vec3 l = rng.vec(-5.0f, 5.0f);
    const mat3 m = r * mat3(l.x, 0, 0, 0, l.y, 0, 0, 0, l.z) * glm::transpose(r);
    const SymmetricEigen e = eigen_symmetric(m);
    EXPECT_GE(e.values[0], e.values[1]);
    EXPECT_GE(e.values[1], e.values[2]);
    for (int c = 0; c < 3; ++c) {
      const vec3 v = e.vectors[c];
      EXPECT_NEAR(glm::length(v), 1.0f, 1e-5f);
      EXPECT_LT(glm::length(m * v - e.values[c] * v), 1e-4f) << "case " << k << " column " << c;
    }
    EXPECT_NEAR(glm::determinant(e.vectors), 1.0f, 1e-5f);
    // The eigenvalues are the spectrum we built in.
    std::array<float, 3> want{l.x, l.y, l.z};
    std::sort(want.begin(), want.end(), std::greater<>());
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(e.values[c], want[std::size_t(c)], 1e-4f);
  }
}

TEST(Shapes, FittedBoxesContainThePointsTouchEveryFaceAndFindTheirAxes) {
  Rng rng(2);
  for (int k = 0; k < 50; ++k) {
    // Points filling a rotated box with distinct extents (3 : 1 : 0.4).
    const Obb truth{rng.vec(-10.0f, 10.0f), glm::mat3_cast(rng.rotation()), vec3(3.0f, 1.0f, 0.4f)};
    std::vector<vec3> pts;
    for (int i = 0; i < 4000; ++i) pts.push_back(truth.to_world(rng.vec(-1.0f, 1.0f) * truth.half_extents));
    const Obb fit = Obb::fit(pts);
    for (const vec3& p : pts) {
      const vec3 l = glm::abs(fit.to_local(p));
      EXPECT_LE(l.x, fit.half_extents.x * (1.0f + 1e-5f) + 1e-5f);
      EXPECT_LE(l.y, fit.half_extents.y * (1.0f + 1e-5f) + 1e-5f);
      EXPECT_LE(l.z, fit.half_extents.z * (1.0f + 1e-5f) + 1e-5f);
    }
    // Principal axes: the longest first, each within 3 degrees of the true one (uniform samples).
    for (int c = 0; c < 3; ++c) {
      const float cosang = std::abs(glm::dot(fit.axes[c], truth.axes[c]));
      EXPECT_GT(cosang, std::cos(glm::radians(3.0f))) << "case " << k << " axis " << c;
      // Extents: the samples fall short of the faces a little, a tilt of the long axis widens
      // the short ones a little (3 x sin 0.5 degree = 0.026).
      EXPECT_NEAR(fit.half_extents[c], truth.half_extents[c], 0.05f);
    }
    EXPECT_NEAR(fit.volume() / truth.volume(), 1.0f, 0.15f);
    EXPECT_NEAR(glm::determinant(fit.axes), 1.0f, 1e-5f);
    // With given axes the box is tight: some point on each of the six faces.
    const Obb given = Obb::fit(pts, truth.axes);
    for (int c = 0; c < 3; ++c)
      for (float side : {-1.0f, 1.0f}) {
        float best = 1e9f;
        for (const vec3& p : pts) best = std::min(best, given.half_extents[c] - side * given.to_local(p)[c]);
        EXPECT_LT(std::abs(best), 1e-4f);
      }
  }
  // Degenerate: points on a line give zero extents across it.
  std::vector<vec3> line;
  for (int i = 0; i < 10; ++i) line.push_back(vec3(1.0f, 2.0f, 3.0f) + vec3(1.0f, 1.0f, 0.0f) * float(i));
  const Obb l = Obb::fit(line);
  EXPECT_NEAR(l.half_extents.x, 9.0f * std::sqrt(2.0f) / 2.0f, 1e-4f);
  EXPECT_NEAR(l.half_extents.y, 0.0f, 1e-4f);
  EXPECT_NEAR(l.half_extents.z, 0.0f, 1e-4f);
}

TEST(Shapes, BoxContainmentClosestPointsAndBounds) {
  Rng rng(3);
  for (int k = 0; k < 100; ++k) {
    const Obb b = rng.box(2.0f, 0.1f, 2.0f);
    const auto cs = corners(b);
    // Bounds: every corner inside, and each bound face touched by a corner.
    const Aabb bb = b.bounds();
    const Aabb of = Aabb::of(cs);
    EXPECT_LT(glm::length(bb.min - of.min), 1e-5f);
    EXPECT_LT(glm::length(bb.max - of.max), 1e-5f);
    // Samples of the box, for brute-force closest points.
    std::vector<vec3> inside;
    for (int i = 0; i < 2000; ++i) inside.push_back(b.to_world(rng.vec(-1.0f, 1.0f) * b.half_extents));
    for (const vec3& c : cs) inside.push_back(c);
    for (int i = 0; i < 50; ++i) {
      const vec3 p = rng.vec(-5.0f, 5.0f);
      const vec3 q = b.closest_point(p);
      // The local coordinates decide containment; compare with the corners' convex hull test via
      // the face planes.
      bool in_planes = true;
      for (int c = 0; c < 3; ++c) in_planes &= std::abs(glm::dot(p - b.center, b.axes[c])) <= b.half_extents[c];
      EXPECT_EQ(b.contains(p), in_planes);
      if (in_planes) {
        EXPECT_LT(glm::length(q - p), 1e-5f);
        continue;
      }
      float brute = 1e9f;
      for (const vec3& s : inside) brute = std::min(brute, glm::distance(s, p));
      EXPECT_LE(glm::distance(q, p), brute + 1e-5f);
      EXPECT_TRUE(b.contains(q + (b.center - q) * 1e-5f));
    }
  }
}

// Ray marching: the first t on a fine grid where `inside` holds.
template <class Inside>
float march(const Ray& ray, float max_t, float step, Inside inside) {
  for (float t = 0.0f; t <= max_t; t += step)
    if (inside(ray.origin + ray.direction * t)) return t;
  return -1.0f;
}

template <class Shape, class Inside>
void check_rays(Rng& rng, const Shape& shape, Inside inside, int& hits, int& misses) {
  const float max_t = 12.0f, step = 2e-3f;
  for (int i = 0; i < 40; ++i) {
    Ray ray{rng.vec(-4.0f, 4.0f), glm::normalize(rng.vec(-1.0f, 1.0f))};
    if (i % 3 == 0) ray.direction = glm::normalize(-ray.origin + rng.vec(-0.5f, 0.5f));  // aimed near the middle
    const auto hit = raycast(ray, shape, max_t);
    const float t = march(ray, max_t, step, inside);
    if (t < 0.0f) {
      // Nothing within the grid: the exact test may only graze (enter less than a step deep).
      if (hit) {
        EXPECT_TRUE(!inside(ray.origin + ray.direction * (hit->t + 1e-4f)) || hit->t > max_t - step);
      }
      ++misses;
      continue;
    }
    ASSERT_TRUE(hit.has_value()) << "march hit at " << t;
    EXPECT_LE(hit->t, t + 1e-5f);
    EXPECT_GE(hit->t, t - step - 1e-5f);
    EXPECT_NEAR(glm::length(hit->normal), 1.0f, 1e-4f);
    if (hit->t > 0.0f) {
      // The normal points out: just outside along it is outside, just inside against it inside.
      const vec3 p = ray.origin + ray.direction * hit->t;
      EXPECT_FALSE(inside(p + hit->normal * 1e-3f));
      EXPECT_LT(glm::dot(hit->normal, ray.direction), 1e-4f);
    }
    ++hits;
  }
}

TEST(Shapes, RaycastsAgreeWithRayMarching) {
  Rng rng(4);
  int hits = 0, misses = 0;
  for (int k = 0; k < 20; ++k) {
    const Obb b = rng.box(1.0f, 0.2f, 1.5f);
    check_rays(rng, b, [&](const vec3& p) { return b.contains(p); }, hits, misses);
    const Aabb a{rng.vec(-2.0f, 0.0f), rng.vec(0.2f, 2.0f)};
    check_rays(rng, a, [&](const vec3& p) { return a.contains(p); }, hits, misses);
    const Sphere s{rng.vec(-1.0f, 1.0f), rng.uniform(0.2f, 2.0f)};
    check_rays(rng, s, [&](const vec3& p) { return glm::distance(p, s.center) <= s.radius; }, hits, misses);
    const Capsule c{rng.vec(-2.0f, 2.0f), rng.vec(-2.0f, 2.0f), rng.uniform(0.1f, 1.0f)};
    check_rays(rng, c, [&](const vec3& p) {
      return glm::distance(p, c.a + (c.b - c.a) * closest_on_segment(c.a, c.b, p)) <= c.radius;
    }, hits, misses);
    const Plane pl = Plane::through(rng.vec(-1.0f, 1.0f), rng.vec(-1.0f, 1.0f));
    check_rays(rng, pl, [&](const vec3& p) { return pl.signed_distance(p) <= 0.0f; }, hits, misses);
  }
  // Both outcomes were exercised.
  EXPECT_GT(hits, 500);
  EXPECT_GT(misses, 500);
  // Degenerate rays hit nothing.
  EXPECT_FALSE(raycast(Ray{vec3(5.0f), vec3(0.0f)}, Sphere{vec3(0.0f), 1.0f}, 10.0f).has_value());
  // A capsule with both ends together is a sphere.
  const auto h = raycast(Ray{vec3(0.0f, 0.0f, -5.0f), vec3(0.0f, 0.0f, 1.0f)}, Capsule{vec3(0.0f), vec3(0.0f), 1.0f}, 10.0f);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(h->t, 4.0f, 1e-6f);
}

// Convex polyhedra intersect iff an edge of one meets the other's solid (every vertex of their
// intersection lies on such an edge): the segments clipped against the boxes' slabs.
bool segment_meets(const vec3& p0, const vec3& p1, const Obb& b) {
  const vec3 o = b.to_local(p0), d = b.to_local(p1) - o;
  float lo = 0.0f, hi = 1.0f;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(d[i]) < 1e-12f) {
      if (std::abs(o[i]) > b.half_extents[i]) return false;
      continue;
    }
    float t0 = (-b.half_extents[i] - o[i]) / d[i], t1 = (b.half_extents[i] - o[i]) / d[i];
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
    if (lo > hi) return false;
  }
  return true;
}

bool brute_overlap(const Obb& a, const Obb& b) {
  static const int edges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3}, {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  const auto ca = corners(a), cb = corners(b);
  for (const auto& e : edges) {
    if (segment_meets(ca[std::size_t(e[0])], ca[std::size_t(e[1])], b)) return true;
    if (segment_meets(cb[std::size_t(e[0])], cb[std::size_t(e[1])], a)) return true;
  }
  return false;
}

Obb grown(Obb b, float by) {
  b.half_extents += vec3(by);
  return b;
}

TEST(Shapes, BoxBoxSeparatingAxesAgreeWithEdgeCrossings) {
  Rng rng(5);
  int overlapping = 0, separate = 0, edge_cases = 0;
  for (int k = 0; k < 20000; ++k) {
    const Obb a = rng.box(1.5f, 0.05f, 1.0f), b = rng.box(1.5f, 0.05f, 1.0f);
    // Skip the cases that touch within 1e-3 (rounding decides those).
    const bool shrunk = brute_overlap(grown(a, -1e-3f), grown(b, -1e-3f)), big = brute_overlap(grown(a, 1e-3f), grown(b, 1e-3f));
    if (shrunk != big) {
      ++edge_cases;
      continue;
    }
    EXPECT_EQ(overlap(a, b), shrunk) << "case " << k;
    EXPECT_EQ(overlap(b, a), shrunk);
    (shrunk ? overlapping : separate) += 1;
  }
  EXPECT_GT(overlapping, 3000);
  EXPECT_GT(separate, 3000);
  EXPECT_LT(edge_cases, 2000);
  // Parallel boxes (edge cross products are zero): side by side with a gap, then touching.
  Obb p{vec3(0.0f), mat3(1.0f), vec3(1.0f)}, q{vec3(2.1f, 0.0f, 0.0f), mat3(1.0f), vec3(1.0f)};
  EXPECT_FALSE(overlap(p, q));
  q.center.x = 1.99f;
  EXPECT_TRUE(overlap(p, q));
  // Edge against edge: two boxes turned 45 degrees about different axes, the edges 0.01 apart.
  const float s = std::sqrt(2.0f);
  Obb e1{vec3(0.0f), glm::mat3_cast(glm::angleAxis(glm::radians(45.0f), vec3(0, 0, 1))), vec3(1.0f)};
  Obb e2{vec3(0.0f, 2.0f * s + 0.01f, 0.0f), glm::mat3_cast(glm::angleAxis(glm::radians(45.0f), vec3(1, 0, 0))), vec3(1.0f)};
  EXPECT_FALSE(overlap(e1, e2));
  EXPECT_FALSE(brute_overlap(e1, e2));
  e2.center.y = 2.0f * s - 0.01f;
  EXPECT_TRUE(overlap(e1, e2));
  EXPECT_TRUE(brute_overlap(e1, e2));
}

TEST(Shapes, AabbAndSphereBoxOverlap) {
  Rng rng(6);
  for (int k = 0; k < 2000; ++k) {
    const Aabb a{rng.vec(-2.0f, 0.0f), rng.vec(0.0f, 2.0f)};
    Aabb b{rng.vec(-3.0f, 1.0f), vec3(0.0f)};
    b.max = b.min + rng.vec(0.1f, 2.0f);
    const Obb oa{a.center(), mat3(1.0f), a.half_extents()}, ob{b.center(), mat3(1.0f), b.half_extents()};
    EXPECT_EQ(overlap(a, b), brute_overlap(oa, ob));
    const Sphere s{rng.vec(-3.0f, 3.0f), rng.uniform(0.1f, 1.0f)};
    const Obb box = rng.box(1.0f, 0.2f, 1.0f);
    // Brute force: the center's distance to a 30 x 30 grid on each face (inside: 0), with the
    // cases within the grid's error of the radius skipped.
    float dist = 1e9f;
    if (box.contains(s.center)) {
      dist = 0.0f;
    } else {
      for (int axis = 0; axis < 3; ++axis)
        for (float side : {-1.0f, 1.0f})
          for (int u = 0; u <= 30; ++u)
            for (int v = 0; v <= 30; ++v) {
              vec3 l;
              l[axis] = side;
              l[(axis + 1) % 3] = -1.0f + float(u) / 15.0f;
              l[(axis + 2) % 3] = -1.0f + float(v) / 15.0f;
              dist = std::min(dist, glm::distance(box.to_world(l * box.half_extents), s.center));
            }
    }
    if (std::abs(dist - s.radius) < 0.05f) continue;
    const bool want = dist <= s.radius;
    EXPECT_EQ(overlap(s, box), want);
  }
}

}  // namespace
