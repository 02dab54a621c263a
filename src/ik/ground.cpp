// Ground raycasts: a 2D grid walk over x-z (Amanatides-Woo) with Moller-Trumbore triangle tests.
#include "anima/ik/ground.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace anima::ik {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Ray-triangle (two-sided): t along the (unit) ray, or false.
bool hit_triangle(const vec3& o, const vec3& d, const vec3& a, const vec3& b, const vec3& c, float& t, vec3& normal) {
  const vec3 e1 = b - a, e2 = c - a;
  const vec3 p = glm::cross(d, e2);
  const float det = glm::dot(e1, p);
  if (std::abs(det) < 1e-12f) return false;
  const float inv = 1.0f / det;
  const vec3 s = o - a;
  const float u = glm::dot(s, p) * inv;
  if (u < -1e-6f || u > 1.0f + 1e-6f) return false;
  const vec3 q = glm::cross(s, e1);
  const float v = glm::dot(d, q) * inv;
  if (v < -1e-6f || u + v > 1.0f + 1e-6f) return false;
  t = glm::dot(e2, q) * inv;
  normal = glm::normalize(glm::cross(e1, e2));
  if (glm::dot(normal, d) > 0.0f) normal = -normal;
  return true;
}

// Visits the cells of a columns x rows grid (cell size `cell`, corner `origin` in x-z) that the
// ray o + t d crosses for t in [0, t_max], nearest first: visit(i, k, t_enter, t_exit) returns
// true to stop.
template <class Visit>
void walk_cells(const vec3& o, const vec3& d, float t_max, vec2 origin, float cell, std::size_t columns, std::size_t rows,
                Visit&& visit) {
  // Clip to the grid's x-z rectangle.
  const float x0 = origin.x, x1 = origin.x + cell * float(columns), z0 = origin.y, z1 = origin.y + cell * float(rows);
  float t0 = 0.0f, t1 = t_max;
  const float ox[2] = {o.x, o.z}, dx[2] = {d.x, d.z}, lo[2] = {x0, z0}, hi[2] = {x1, z1};
  for (int a = 0; a < 2; ++a) {
    if (std::abs(dx[a]) < 1e-12f) {
      if (ox[a] < lo[a] || ox[a] > hi[a]) return;
      continue;
    }
    float ta = (lo[a] - ox[a]) / dx[a], tb = (hi[a] - ox[a]) / dx[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return;
  const vec3 start = o + d * t0;
  auto index = [&](float v, float o0, std::size_t n) {
    return static_cast<long>(std::clamp(std::floor((v - o0) / cell), 0.0f, float(n) - 1.0f));
  };
  long i = index(start.x, x0, columns), k = index(start.z, z0, rows);
  const long step_i = d.x > 0.0f ? 1 : -1, step_k = d.z > 0.0f ? 1 : -1;
  auto next_boundary = [&](long c, long step, float o0) { return o0 + cell * float(c + (step > 0 ? 1 : 0)); };
  float t_next_i = std::abs(d.x) < 1e-12f ? kInf : (next_boundary(i, step_i, x0) - o.x) / d.x;
  float t_next_k = std::abs(d.z) < 1e-12f ? kInf : (next_boundary(k, step_k, z0) - o.z) / d.z;
  const float dt_i = std::abs(d.x) < 1e-12f ? kInf : cell / std::abs(d.x);
  const float dt_k = std::abs(d.z) < 1e-12f ? kInf : cell / std::abs(d.z);
  float t_enter = t0;
  while (true) {
    const float t_exit = std::min({t_next_i, t_next_k, t1});
    if (visit(std::size_t(i), std::size_t(k), t_enter, t_exit)) return;
    if (t_exit >= t1) return;
    if (t_next_i < t_next_k) {
      i += step_i;
      t_next_i += dt_i;
    } else {
      k += step_k;
      t_next_k += dt_k;
    }
    if (i < 0 || k < 0 || i >= long(columns) || k >= long(rows)) return;
    t_enter = t_exit;
  }
}

bool unit_ray(const vec3& dir, float max_distance, vec3& d) {
  const float len = glm::length(dir);
  if (!(len > 0.0f) || !std::isfinite(len) || !(max_distance >= 0.0f)) return false;
  d = dir / len;
  return true;
}

}  // namespace

// ------------------------------------------------------------------------------------ heightfield

Result<HeightfieldGround> HeightfieldGround::create(std::size_t columns, std::size_t rows, vec2 origin, float cell,
                                                    std::vector<float> heights) {
  if (columns < 2 || rows < 2) return make_error("heightfield: needs at least 2 x 2 heights, got " + std::to_string(columns) + " x " + std::to_string(rows));
  if (!(cell > 0.0f) || !std::isfinite(cell)) return make_error("heightfield: the cell size must be positive and finite");
  if (heights.size() != columns * rows)
    return make_error("heightfield: " + std::to_string(heights.size()) + " heights for " + std::to_string(columns) + " x " +
                      std::to_string(rows));
  for (std::size_t i = 0; i < heights.size(); ++i)
    if (!std::isfinite(heights[i])) return make_error("heightfield: height " + std::to_string(i) + " is not finite");
  HeightfieldGround g;
  g.columns_ = columns, g.rows_ = rows, g.origin_ = origin, g.cell_ = cell, g.heights_ = std::move(heights);
  return g;
}

float HeightfieldGround::height_at(float x, float z) const {
  const float u = (x - origin_.x) / cell_, v = (z - origin_.y) / cell_;
  if (!(u >= 0.0f && v >= 0.0f && u <= float(columns_ - 1) && v <= float(rows_ - 1))) return std::numeric_limits<float>::quiet_NaN();
  const std::size_t i = std::min(std::size_t(u), columns_ - 2), k = std::min(std::size_t(v), rows_ - 2);
  const float fu = u - float(i), fv = v - float(k);
  auto h = [&](std::size_t a, std::size_t b) { return heights_[b * columns_ + a]; };
  // The two triangles of the cell: (i,k) (i+1,k) (i+1,k+1) below the diagonal, (i,k) (i+1,k+1) (i,k+1) above.
  if (fu >= fv) return h(i, k) + fu * (h(i + 1, k) - h(i, k)) + fv * (h(i + 1, k + 1) - h(i + 1, k));
  return h(i, k) + fv * (h(i, k + 1) - h(i, k)) + fu * (h(i + 1, k + 1) - h(i, k + 1));
}

bool HeightfieldGround::raycast(const vec3& origin, const vec3& dir, float max_distance, RayHit& hit) const {
  vec3 d;
  if (!unit_ray(dir, max_distance, d)) return false;
  bool found = false;
  // Vertices are at cell corners: the grid of cells is (columns - 1) x (rows - 1).
  walk_cells(origin, d, max_distance, origin_, cell_, columns_ - 1, rows_ - 1, [&](std::size_t i, std::size_t k, float, float t_exit) {
    auto p = [&](std::size_t a, std::size_t b) {
      return vec3(origin_.x + cell_ * float(a), heights_[b * columns_ + a], origin_.y + cell_ * float(b));
    };
    const vec3 v00 = p(i, k), v10 = p(i + 1, k), v11 = p(i + 1, k + 1), v01 = p(i, k + 1);
    float best = kInf;
    vec3 n(0.0f, 1.0f, 0.0f);
    for (int tri = 0; tri < 2; ++tri) {
      float t;
      vec3 nt;
      if (hit_triangle(origin, d, v00, tri == 0 ? v10 : v11, tri == 0 ? v11 : v01, t, nt) && t >= 0.0f && t <= max_distance && t < best)
        best = t, n = nt;
    }
    if (best <= t_exit + 1e-6f && best < kInf) {
      hit = RayHit{origin + d * best, n, best};
      found = true;
      return true;
    }
    return false;
  });
  return found;
}

// --------------------------------------------------------------------------------------- triangles

Result<TriangleGround> TriangleGround::create(std::vector<vec3> positions, std::vector<std::uint32_t> indices, float cell) {
  if (indices.empty() || indices.size() % 3 != 0)
    return make_error("triangle ground: " + std::to_string(indices.size()) + " indices (a positive multiple of 3 is needed)");
  for (std::size_t i = 0; i < indices.size(); ++i)
    if (indices[i] >= positions.size())
      return make_error("triangle ground: index " + std::to_string(i) + " is " + std::to_string(indices[i]) + ", past the " +
                        std::to_string(positions.size()) + " positions");
  vec2 lo(kInf), hi(-kInf);
  for (const vec3& p : positions) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return make_error("triangle ground: a position is not finite");
    lo = glm::min(lo, vec2(p.x, p.z)), hi = glm::max(hi, vec2(p.x, p.z));
  }
  const std::size_t triangles = indices.size() / 3;
  if (!(cell > 0.0f)) {
    // About two triangles per cell for evenly spread triangles, at least 1 mm.
    float extent = 0.0f;
    for (std::size_t t = 0; t < triangles; ++t) {
      const vec3 &a = positions[indices[3 * t]], &b = positions[indices[3 * t + 1]], &c = positions[indices[3 * t + 2]];
      extent += std::max({std::abs(a.x - b.x), std::abs(b.x - c.x), std::abs(a.x - c.x), std::abs(a.z - b.z), std::abs(b.z - c.z),
                          std::abs(a.z - c.z)});
    }
    cell = std::max(1e-3f, extent / float(triangles));
  }
  TriangleGround g;
  g.cell_ = cell;
  g.origin_ = lo;
  g.columns_ = std::max<std::size_t>(1, std::size_t(std::ceil((hi.x - lo.x) / cell)));
  g.rows_ = std::max<std::size_t>(1, std::size_t(std::ceil((hi.y - lo.y) / cell)));
  if (g.columns_ * g.rows_ > (std::size_t(1) << 24))
    return make_error("triangle ground: the grid would have " + std::to_string(g.columns_ * g.rows_) + " cells (give a larger cell size)");
  auto cell_range = [&](float a, float b, float o, std::size_t n, std::size_t& first, std::size_t& last) {
    first = std::size_t(std::clamp(std::floor((a - o) / cell), 0.0f, float(n - 1)));
    last = std::size_t(std::clamp(std::floor((b - o) / cell), 0.0f, float(n - 1)));
  };
  std::vector<std::uint32_t> count(g.columns_ * g.rows_ + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      for (std::size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
      g.cell_start_.assign(count.begin(), count.end());
      g.cell_triangles_.resize(count.back());
    }
    std::vector<std::uint32_t> fill = pass == 1 ? std::vector<std::uint32_t>(count.begin(), count.end() - 1) : std::vector<std::uint32_t>();
    for (std::size_t t = 0; t < triangles; ++t) {
      const vec3 &a = positions[indices[3 * t]], &b = positions[indices[3 * t + 1]], &c = positions[indices[3 * t + 2]];
      std::size_t i0, i1, k0, k1;
      cell_range(std::min({a.x, b.x, c.x}), std::max({a.x, b.x, c.x}), g.origin_.x, g.columns_, i0, i1);
      cell_range(std::min({a.z, b.z, c.z}), std::max({a.z, b.z, c.z}), g.origin_.y, g.rows_, k0, k1);
      for (std::size_t k = k0; k <= k1; ++k)
        for (std::size_t i = i0; i <= i1; ++i) {
          const std::size_t cidx = k * g.columns_ + i;
          if (pass == 0) ++count[cidx + 1];
          else g.cell_triangles_[fill[cidx]++] = std::uint32_t(t);
        }
    }
  }
  g.positions_ = std::move(positions);
  g.indices_ = std::move(indices);
  return g;
}

bool TriangleGround::raycast(const vec3& origin, const vec3& dir, float max_distance, RayHit& hit) const {
  vec3 d;
  if (!unit_ray(dir, max_distance, d)) return false;
  bool found = false;
  walk_cells(origin, d, max_distance, origin_, cell_, columns_, rows_,
             [&](std::size_t i, std::size_t k, float, float t_exit) {
               const std::size_t c = k * columns_ + i;
               float best = kInf;
               vec3 n(0.0f, 1.0f, 0.0f);
               for (std::uint32_t s = cell_start_[c]; s < cell_start_[c + 1]; ++s) {
                 const std::uint32_t t = cell_triangles_[s];
                 float tt;
                 vec3 nt;
                 if (hit_triangle(origin, d, positions_[indices_[3 * t]], positions_[indices_[3 * t + 1]], positions_[indices_[3 * t + 2]], tt, nt) &&
                     tt >= 0.0f && tt <= max_distance && tt < best)
                   best = tt, n = nt;
               }
               // A triangle hit beyond this cell may be beaten by one in a later cell: only hits
               // inside the cell's stretch of the ray are final.
               if (best < kInf && best <= t_exit + 1e-5f) {
                 hit = RayHit{origin + d * best, n, best};
                 found = true;
                 return true;
               }
               return false;
             });
  return found;
}

}  // namespace anima::ik
