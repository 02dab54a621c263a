#include "anima/graph/blend_space.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>

namespace anima::graph {

std::vector<std::uint16_t> sort_1d(std::span<const float> x) {
  std::vector<std::uint16_t> order(x.size());
  std::iota(order.begin(), order.end(), std::uint16_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::uint16_t a, std::uint16_t b) { return x[a] < x[b]; });
  return order;
}

void blend_weights_1d(std::span<const float> x, std::span<const std::uint16_t> order, float p, std::span<float> w) {
  std::fill(w.begin(), w.end(), 0.0f);
  if (order.empty()) return;
  if (!(p > x[order.front()])) {  // also NaN: the first sample
    w[order.front()] = 1.0f;
    return;
  }
  if (p >= x[order.back()]) {
    w[order.back()] = 1.0f;
    return;
  }
  for (std::size_t k = 1; k < order.size(); ++k) {
    const float x0 = x[order[k - 1]], x1 = x[order[k]];
    if (p > x1) continue;
    const float u = (p - x0) / (x1 - x0);
    w[order[k - 1]] = 1.0f - u;
    w[order[k]] = u;
    return;
  }
}

namespace {

struct P {
  double x, y;
};

double cross(P o, P a, P b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

// > 0 when d is strictly inside the circumcircle of the counter-clockwise triangle abc.
double in_circle(P a, P b, P c, P d) {
  const double ax = a.x - d.x, ay = a.y - d.y, bx = b.x - d.x, by = b.y - d.y, cx = c.x - d.x, cy = c.y - d.y;
  return (ax * ax + ay * ay) * (bx * cy - cx * by) - (bx * bx + by * by) * (ax * cy - cx * ay) +
         (cx * cx + cy * cy) * (ax * by - bx * ay);
}

}  // namespace

Result<Triangulation> triangulate(std::span<const vec2> points) {
  const std::size_t n = points.size();
  if (n < 3) return make_error("a 2D blend space needs at least 3 samples (it has " + std::to_string(n) + ")");
  if (n > 1000) return make_error("a 2D blend space takes at most 1000 samples");
  // Normalize to the unit box so that tolerances do not depend on the parameters' units.
  double lo_x = points[0].x, hi_x = lo_x, lo_y = points[0].y, hi_y = lo_y;
  for (const vec2& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return make_error("a sample position is not finite");
    lo_x = std::min<double>(lo_x, p.x), hi_x = std::max<double>(hi_x, p.x);
    lo_y = std::min<double>(lo_y, p.y), hi_y = std::max<double>(hi_y, p.y);
  }
  const double size = std::max(hi_x - lo_x, hi_y - lo_y);
  if (!(size > 0.0)) return make_error("all samples are at one point");
  std::vector<P> q(n + 3);
  for (std::size_t i = 0; i < n; ++i) q[i] = P{(points[i].x - lo_x) / size, (points[i].y - lo_y) / size};
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if (std::hypot(q[i].x - q[j].x, q[i].y - q[j].y) < 1e-6)
        return make_error("samples " + std::to_string(i) + " and " + std::to_string(j) + " are at the same point");
  bool collinear = true;
  for (std::size_t k = 2; k < n && collinear; ++k)
    for (std::size_t j = 1; j < k && collinear; ++j)
      if (std::abs(cross(q[0], q[j], q[k])) > 1e-9) collinear = false;
  if (collinear) return make_error("all samples lie on one line: use a 1D blend space");
  // Bowyer-Watson from a super-triangle well outside the unit box.
  q[n] = P{-20.0, -20.0};
  q[n + 1] = P{21.0, -20.0};
  q[n + 2] = P{0.5, 30.0};
  struct Tri {
    std::uint32_t v[3];
  };
  std::vector<Tri> tris{Tri{{static_cast<std::uint32_t>(n), static_cast<std::uint32_t>(n + 1),
                             static_cast<std::uint32_t>(n + 2)}}};
  std::vector<std::array<std::uint32_t, 2>> edges;
  for (std::uint32_t i = 0; i < n; ++i) {
    edges.clear();
    std::vector<Tri> keep;
    keep.reserve(tris.size() + 2);
    for (const Tri& t : tris) {
      if (in_circle(q[t.v[0]], q[t.v[1]], q[t.v[2]], q[i]) > 1e-12) {
        for (int e = 0; e < 3; ++e) edges.push_back({t.v[e], t.v[(e + 1) % 3]});
      } else {
        keep.push_back(t);
      }
    }
    // The cavity's boundary: edges that belong to one removed triangle only.
    for (std::size_t a = 0; a < edges.size(); ++a) {
      bool shared = false;
      for (std::size_t b = 0; b < edges.size(); ++b)
        if (a != b && edges[a][0] == edges[b][1] && edges[a][1] == edges[b][0]) shared = true;
      if (!shared) keep.push_back(Tri{{edges[a][0], edges[a][1], i}});
    }
    tris = std::move(keep);
  }
  Triangulation out;
  for (const Tri& t : tris) {
    if (t.v[0] >= n || t.v[1] >= n || t.v[2] >= n) continue;
    // Slivers from (nearly) collinear runs on the hull carry no area: leave them out.
    if (cross(q[t.v[0]], q[t.v[1]], q[t.v[2]]) < 1e-12) continue;
    out.triangles.push_back({static_cast<std::uint16_t>(t.v[0]), static_cast<std::uint16_t>(t.v[1]),
                             static_cast<std::uint16_t>(t.v[2])});
  }
  for (const auto& t : out.triangles) {
    const vec2 a = points[t[0]], b = points[t[1]], c = points[t[2]];
    const double d = (double(b.y) - c.y) * (double(a.x) - c.x) + (double(c.x) - b.x) * (double(a.y) - c.y);
    const double m0 = (double(b.y) - c.y) / d, m1 = (double(c.x) - b.x) / d;
    const double m3 = (double(c.y) - a.y) / d, m4 = (double(a.x) - c.x) / d;
    out.barycentric.push_back({float(m0), float(m1), float(-m0 * c.x - m1 * c.y), float(m3), float(m4),
                               float(-m3 * c.x - m4 * c.y)});
  }
  // Hull: directed edges with no opposite edge in another triangle.
  for (const auto& t : out.triangles)
    for (int e = 0; e < 3; ++e) {
      const std::uint16_t a = t[static_cast<std::size_t>(e)], b = t[static_cast<std::size_t>((e + 1) % 3)];
      bool inner = false;
      for (const auto& u : out.triangles)
        for (int f = 0; f < 3; ++f)
          if (u[static_cast<std::size_t>(f)] == b && u[static_cast<std::size_t>((f + 1) % 3)] == a) inner = true;
      if (!inner) out.hull.push_back({a, b});
    }
  if (out.triangles.empty()) return make_error("the samples form no triangle");
  // Convex when every hull edge has all samples on its inner (left) side.
  out.convex_hull = true;
  for (const auto& e : out.hull)
    for (std::size_t i = 0; i < n && out.convex_hull; ++i)
      if (cross(q[e[0]], q[e[1]], q[i]) < -1e-9) out.convex_hull = false;
  return out;
}

namespace {

// Barycentric weights of p in triangle k.
void barycentric_of(std::span<const vec2> points, const Triangulation& t, std::size_t k, vec2 p, float w[3]) {
  if (t.barycentric.size() == t.triangles.size()) {
    const auto& m = t.barycentric[k];
    w[0] = m[0] * p.x + m[1] * p.y + m[2];
    w[1] = m[3] * p.x + m[4] * p.y + m[5];
  } else {
    const vec2 a = points[t.triangles[k][0]], b = points[t.triangles[k][1]], c = points[t.triangles[k][2]];
    const float d = (b.y - c.y) * (a.x - c.x) + (c.x - b.x) * (a.y - c.y);
    w[0] = ((b.y - c.y) * (p.x - c.x) + (c.x - b.x) * (p.y - c.y)) / d;
    w[1] = ((c.y - a.y) * (p.x - c.x) + (a.x - c.x) * (p.y - c.y)) / d;
  }
  w[2] = 1.0f - w[0] - w[1];
}

void put_triangle(const Triangulation& t, std::size_t k, const float bw[3], std::span<float> w) {
  float sum = 0.0f;
  for (int i = 0; i < 3; ++i) sum += std::max(bw[i], 0.0f);
  for (int i = 0; i < 3; ++i) w[t.triangles[k][static_cast<std::size_t>(i)]] += std::max(bw[i], 0.0f) / sum;
}

}  // namespace

void blend_weights_2d(std::span<const vec2> points, const Triangulation& t, vec2 p, std::span<float> w,
                      std::uint16_t* hint) {
  std::fill(w.begin(), w.end(), 0.0f);
  if (t.triangles.empty()) return;
  if (!std::isfinite(p.x) || !std::isfinite(p.y)) p = points[t.triangles[0][0]];
  const std::size_t nt = t.triangles.size();
  // The hint first: still inside the same triangle, or (convex hull) still outside the same
  // edge with its foot inside the edge, where that edge's foot is the nearest hull point.
  if (hint && *hint < nt) {
    float bw[3];
    barycentric_of(points, t, *hint, p, bw);
    if (std::min({bw[0], bw[1], bw[2]}) >= 0.0f) return put_triangle(t, *hint, bw, w);
  } else if (hint && t.convex_hull && *hint - nt < t.hull.size()) {
    const auto& e = t.hull[*hint - nt];
    const vec2 a = points[e[0]], ab = points[e[1]] - a, ap = p - a;
    const float len2 = glm::dot(ab, ab), u = len2 > 0.0f ? glm::dot(ap, ab) / len2 : -1.0f;
    if (ab.x * ap.y - ab.y * ap.x < 0.0f && u > 0.0f && u < 1.0f) {  // right of a CCW edge: outside
      w[e[0]] += 1.0f - u;
      w[e[1]] += u;
      return;
    }
  }
  // Inside a triangle: barycentric weights (the one with the least negative weight wins, so a
  // point on a shared edge is not lost to rounding).
  float best = -std::numeric_limits<float>::infinity();
  std::size_t best_t = 0;
  float best_w[3] = {0, 0, 0};
  for (std::size_t k = 0; k < nt; ++k) {
    float bw[3];
    barycentric_of(points, t, k, p, bw);
    const float m = std::min({bw[0], bw[1], bw[2]});
    if (m > best) {
      best = m;
      best_t = k;
      std::copy(bw, bw + 3, best_w);
      if (m >= 0.0f) break;  // inside: no other triangle does better than share an edge
    }
  }
  if (best >= -1e-5f) {
    if (hint) *hint = static_cast<std::uint16_t>(best_t);
    return put_triangle(t, best_t, best_w, w);
  }
  // Outside: the nearest point on the hull, between the two samples of its edge.
  float best_d = std::numeric_limits<float>::infinity();
  std::size_t best_e = 0;
  float eu = 0.0f;
  for (std::size_t k = 0; k < t.hull.size(); ++k) {
    const auto& e = t.hull[k];
    const vec2 a = points[e[0]], b = points[e[1]], ab = b - a;
    const float len2 = glm::dot(ab, ab);
    const float u = len2 > 0.0f ? std::clamp(glm::dot(p - a, ab) / len2, 0.0f, 1.0f) : 0.0f;
    const vec2 c = a + u * ab;
    const float dd = glm::dot(p - c, p - c);
    if (dd < best_d) best_d = dd, best_e = k, eu = u;
  }
  if (hint) *hint = static_cast<std::uint16_t>(nt + best_e);
  w[t.hull[best_e][0]] += 1.0f - eu;
  w[t.hull[best_e][1]] += eu;
}

}  // namespace anima::graph
