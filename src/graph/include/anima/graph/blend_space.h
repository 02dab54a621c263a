#pragma once
// Blend-space weights: where a parameter value falls among the sample points of a 1D or 2D
// blend space, as one weight per sample (summing to 1). 2D spaces are triangulated once
// (Delaunay), so samples may lie anywhere, not only on a grid: inside the hull a point gets the
// barycentric weights of its triangle, outside it the weights of the nearest point on the hull.
// At most two (1D) or three (2D) weights are non-zero, so a blend space samples that many clips.

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "anima/core/math.h"
#include "anima/core/result.h"

namespace anima::graph {

// 1D: `x` the samples' positions (distinct, any order), `order` their indices sorted by x
// (sort_1d). weights has x.size() entries.
std::vector<std::uint16_t> sort_1d(std::span<const float> x);
void blend_weights_1d(std::span<const float> x, std::span<const std::uint16_t> order, float p, std::span<float> weights);

struct Triangulation {
  std::vector<std::array<std::uint16_t, 3>> triangles;  // counter-clockwise
  std::vector<std::array<std::uint16_t, 2>> hull;       // boundary edges
  // Per triangle, the affine map from a point to its first two barycentric weights:
  // w0 = m[0] x + m[1] y + m[2], w1 = m[3] x + m[4] y + m[5] (w2 = 1 - w0 - w1).
  std::vector<std::array<float, 6>> barycentric;
  bool convex_hull = false;  // the hull edges bound a convex polygon (what Delaunay gives)
};
// Delaunay triangulation of at least three points. Errors: fewer than 3, two points closer
// than 1e-6 of the layout's size, or all on one line (use a 1D space).
Result<Triangulation> triangulate(std::span<const vec2> points);
// `hint` (optional, per caller: start at 0) remembers the triangle or hull edge the last point
// fell on; a point near the last one is then placed without searching. The weights are the
// same with or without it.
void blend_weights_2d(std::span<const vec2> points, const Triangulation& t, vec2 p, std::span<float> weights,
                      std::uint16_t* hint = nullptr);

}  // namespace anima::graph
