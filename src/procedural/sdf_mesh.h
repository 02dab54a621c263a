#pragma once
// Internal to the procedural module: meshing a signed distance field (negative inside) by
// marching tetrahedra on a regular grid, then evening out the triangles on the surface. Used by
// the body mesh; the field is any type with distance(p) and gradient(p, eps).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "anima/core/math.h"

namespace anima::procedural::detail {

// Distance bounds of the primitives both meshes are built from (negative inside).
// An axis-aligned ellipsoid around the origin, `q` in its frame (Quilez's bound: exact on the
// surface, smooth and cheap elsewhere).
inline float ellipsoid_distance(const vec3& q, const vec3& radii) {
  const float k1 = glm::length(q / (radii * radii));
  if (k1 < 1e-12f) return -std::min(radii.x, std::min(radii.y, radii.z));
  const float k0 = glm::length(q / radii);
  return k0 * (k0 - 1.0f) / k1;
}

// A round cone: the segment a-b with radius ra at a and rb at b, linear between.
inline float round_cone_distance(const vec3& p, const vec3& a, const vec3& b, float ra, float rb) {
  const vec3 ab = b - a;
  const float t = std::clamp(glm::dot(p - a, ab) / glm::dot(ab, ab), 0.0f, 1.0f);
  return glm::length(p - (a + t * ab)) - (ra + (rb - ra) * t);
}

// Polynomial smooth minimum (union) over a blend width k; smooth_max(a, -b, k) subtracts b.
inline float smooth_min(float a, float b, float k) {
  const float h = std::max(k - std::abs(a - b), 0.0f) / k;
  return std::min(a, b) - h * h * k * 0.25f;
}
inline float smooth_max(float a, float b, float k) { return -smooth_min(-a, -b, k); }

struct Grid {
  int nx = 0, ny = 0, nz = 0;
  vec3 origin{0};
  float h = 0;
  std::vector<float> value;
  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * (static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * static_cast<std::size_t>(k));
  }
  vec3 position(std::size_t idx) const {
    const auto x = static_cast<int>(idx % static_cast<std::size_t>(nx));
    const auto y = static_cast<int>((idx / static_cast<std::size_t>(nx)) % static_cast<std::size_t>(ny));
    const auto z = static_cast<int>(idx / (static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny)));
    return origin + vec3(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)) * h;
  }
};

struct Polygoniser {
  const Grid& grid;
  std::vector<vec3> positions;
  std::vector<std::uint32_t> indices;
  std::unordered_map<std::uint64_t, std::uint32_t> edge_vertex;

  std::uint32_t vertex_on_edge(std::size_t a, std::size_t b) {
    if (a > b) std::swap(a, b);
    const std::uint64_t key = static_cast<std::uint64_t>(a) * grid.value.size() + b;
    auto [it, inserted] = edge_vertex.try_emplace(key, static_cast<std::uint32_t>(positions.size()));
    if (inserted) {
      const float va = grid.value[a], vb = grid.value[b];
      const float t = va / (va - vb);  // the signs differ, so va != vb
      positions.push_back(glm::mix(grid.position(a), grid.position(b), t));
    }
    return it->second;
  }

  // Emits a triangle facing away from the inside corners of its tetrahedron.
  void triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c, const vec3& outward) {
    const vec3 n = glm::cross(positions[b] - positions[a], positions[c] - positions[a]);
    if (glm::dot(n, outward) < 0.0f) std::swap(b, c);
    indices.insert(indices.end(), {a, b, c});
  }

  void tetrahedron(const std::array<std::size_t, 4>& g) {
    std::array<std::size_t, 4> in{}, out{};
    int n_in = 0, n_out = 0;
    vec3 c_in(0), c_out(0);
    for (std::size_t v : g) {
      if (grid.value[v] < 0.0f) in[static_cast<std::size_t>(n_in++)] = v, c_in += grid.position(v);
      else out[static_cast<std::size_t>(n_out++)] = v, c_out += grid.position(v);
    }
    if (n_in == 0 || n_out == 0) return;
    const vec3 outward = c_out / static_cast<float>(n_out) - c_in / static_cast<float>(n_in);
    if (n_in == 1 || n_out == 1) {
      const bool one_in = n_in == 1;
      const std::size_t apex = one_in ? in[0] : out[0];
      const auto& others = one_in ? out : in;
      triangle(vertex_on_edge(apex, others[0]), vertex_on_edge(apex, others[1]), vertex_on_edge(apex, others[2]),
               outward);
      return;
    }
    const std::uint32_t e00 = vertex_on_edge(in[0], out[0]), e01 = vertex_on_edge(in[0], out[1]);
    const std::uint32_t e11 = vertex_on_edge(in[1], out[1]), e10 = vertex_on_edge(in[1], out[0]);
    triangle(e00, e01, e11, outward);
    triangle(e00, e11, e10, outward);
  }

  void run() {
    static constexpr std::array<std::array<int, 3>, 6> kPermutations = {
        {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
    for (int k = 0; k + 1 < grid.nz; ++k)
      for (int j = 0; j + 1 < grid.ny; ++j)
        for (int i = 0; i + 1 < grid.nx; ++i) {
          std::array<std::size_t, 8> corner{};
          int inside = 0;
          for (int c = 0; c < 8; ++c) {
            corner[static_cast<std::size_t>(c)] = grid.index(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
            inside += grid.value[corner[static_cast<std::size_t>(c)]] < 0.0f ? 1 : 0;
          }
          if (inside == 0 || inside == 8) continue;
          for (const auto& perm : kPermutations) {
            const int b0 = 1 << perm[0], b1 = b0 | (1 << perm[1]);
            tetrahedron({corner[0], corner[static_cast<std::size_t>(b0)], corner[static_cast<std::size_t>(b1)], corner[7]});
          }
        }
  }
};

// Marching tetrahedra leaves many slivers. A few rounds of moving each vertex towards the mean
// of its neighbours and projecting it back onto the surface (one Newton step along the field
// gradient) even out the triangles without changing the shape or the connectivity.
// `only`, when given, names the vertices that may move (one flag per vertex).
template <class Field>
void relax(const Field& body, std::vector<vec3>& positions, const std::vector<std::uint32_t>& indices, float h, int iterations = 3,
           const std::vector<char>* only = nullptr) {
  const std::size_t n = positions.size();
  std::vector<std::uint32_t> start(n + 1, 0), neighbours;
  for (std::uint32_t i : indices) start[i + 1] += 2;
  for (std::size_t v = 0; v < n; ++v) start[v + 1] += start[v];
  neighbours.resize(start[n]);
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3)
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t a = indices[t + static_cast<std::size_t>(e)], b = indices[t + static_cast<std::size_t>((e + 1) % 3)],
                          c = indices[t + static_cast<std::size_t>((e + 2) % 3)];
      neighbours[fill[a]++] = b;
      neighbours[fill[a]++] = c;  // every neighbour is seen twice: weights stay uniform
    }
  std::vector<vec3> next(n);
  for (int iteration = 0; iteration < iterations; ++iteration) {
    for (std::size_t v = 0; v < n; ++v) {
      if (only && !(*only)[v]) {
        next[v] = positions[v];
        continue;
      }
      vec3 mean(0.0f);
      for (std::uint32_t k = start[v]; k < start[v + 1]; ++k) mean += positions[neighbours[k]];
      const auto count = static_cast<float>(start[v + 1] - start[v]);
      vec3 p = count > 0 ? glm::mix(positions[v], mean / count, 0.5f) : positions[v];
      // The field is close to a distance, so one step along the gradient lands on the surface;
      // the clamp keeps a bad step in thin parts from jumping to another sheet.
      const float d = std::clamp(body.distance(p), -0.5f * h, 0.5f * h);
      next[v] = p - d * body.gradient(p, 0.25f * h);
    }
    positions.swap(next);
  }
}

// Finer triangles where the field has features smaller than the grid (a lid's rim): every
// triangle whose centre `select` picks is split into four at its edges' middles, put back on the
// surface; a neighbour sharing one split edge is split in two, one sharing more in four too, so
// the mesh stays closed. The new region is then relaxed at half the cell.
template <class Field, class Select>
void refine(const Field& field, std::vector<vec3>& positions, std::vector<std::uint32_t>& indices, float h, Select&& select,
            int relax_iterations = 3) {
  const std::size_t triangles = indices.size() / 3;
  auto key = [](std::uint32_t a, std::uint32_t b) { return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b); };
  std::vector<char> split(triangles, 0);
  std::unordered_map<std::uint64_t, std::uint32_t> middle;  // split edge -> its new vertex
  auto mark = [&](std::size_t t) {
    split[t] = 1;
    for (int e = 0; e < 3; ++e) middle.emplace(key(indices[3 * t + std::size_t(e)], indices[3 * t + std::size_t((e + 1) % 3)]), 0u);
  };
  for (std::size_t t = 0; t < triangles; ++t) {
    const vec3 c = (positions[indices[3 * t]] + positions[indices[3 * t + 1]] + positions[indices[3 * t + 2]]) / 3.0f;
    if (select(c)) mark(t);
  }
  auto split_edges = [&](std::size_t t) {
    int n = 0;
    for (int e = 0; e < 3; ++e) n += middle.count(key(indices[3 * t + std::size_t(e)], indices[3 * t + std::size_t((e + 1) % 3)])) > 0;
    return n;
  };
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t t = 0; t < triangles; ++t)
      if (!split[t] && split_edges(t) >= 2) mark(t), changed = true;
  }
  std::vector<char> moving(positions.size(), 0);
  for (auto& [edge, vertex] : middle) {
    const auto a = std::uint32_t(edge >> 32), b = std::uint32_t(edge & 0xffffffffu);
    vec3 m = 0.5f * (positions[a] + positions[b]);
    for (int k = 0; k < 3; ++k) m -= std::clamp(field.distance(m), -0.25f * h, 0.25f * h) * field.gradient(m, 0.1f * h);
    vertex = std::uint32_t(positions.size());
    positions.push_back(m);
    moving[a] = moving[b] = 1;
  }
  moving.resize(positions.size(), 1);
  std::vector<std::uint32_t> out;
  out.reserve(indices.size() + 9 * middle.size());
  for (std::size_t t = 0; t < triangles; ++t) {
    const std::array<std::uint32_t, 3> v{indices[3 * t], indices[3 * t + 1], indices[3 * t + 2]};
    if (split[t]) {
      const std::uint32_t ab = middle.at(key(v[0], v[1])), bc = middle.at(key(v[1], v[2])), ca = middle.at(key(v[2], v[0]));
      out.insert(out.end(), {v[0], ab, ca, ab, v[1], bc, ca, bc, v[2], ab, bc, ca});
      continue;
    }
    bool done = false;
    for (int e = 0; e < 3 && !done; ++e) {
      const std::uint32_t a = v[std::size_t(e)], b = v[std::size_t((e + 1) % 3)], c = v[std::size_t((e + 2) % 3)];
      if (const auto f = middle.find(key(a, b)); f != middle.end()) {
        out.insert(out.end(), {a, f->second, c, f->second, b, c});
        done = true;
      }
    }
    if (!done) out.insert(out.end(), v.begin(), v.end());
  }
  indices = std::move(out);
  relax(field, positions, indices, 0.5f * h, relax_iterations, &moving);
}

// Samples `field` on a grid of cell `h` covering [lo, hi] with two cells of margin (lo.x and
// hi.x should be symmetric about 0 for a mirror-symmetric grid), meshes it and relaxes it.
template <class Field>
void mesh_field(const Field& field, const vec3& lo, const vec3& hi, float h, std::vector<vec3>& positions, std::vector<std::uint32_t>& indices,
                int relax_iterations = 3) {
  Grid grid;
  grid.h = h;
  grid.origin = lo - 2.0f * h;
  const vec3 cells = (hi - lo) / h + 4.0f;
  grid.nx = static_cast<int>(std::ceil(cells.x)) + 1;
  grid.ny = static_cast<int>(std::ceil(cells.y)) + 1;
  grid.nz = static_cast<int>(std::ceil(cells.z)) + 1;
  grid.value.resize(static_cast<std::size_t>(grid.nx) * static_cast<std::size_t>(grid.ny) * static_cast<std::size_t>(grid.nz));
  for (std::size_t i = 0; i < grid.value.size(); ++i) grid.value[i] = field.distance(grid.position(i));
  Polygoniser poly{grid, {}, {}, {}};
  poly.edge_vertex.reserve(grid.value.size() / 4);
  poly.run();
  relax(field, poly.positions, poly.indices, h, relax_iterations);
  positions = std::move(poly.positions);
  indices = std::move(poly.indices);
}

}  // namespace anima::procedural::detail
