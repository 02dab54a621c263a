// Simplify per submesh with meshoptimizer, then keep only the vertices used.
#include "anima/mesh_lod/mesh_lod.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

namespace anima::mesh_lod {

namespace {

// Keeps the entries of `v` whose vertex survives (remap[i] != ~0u), in their new order.
template <class T>
void compact(std::vector<T>& v, const std::vector<std::uint32_t>& remap, std::size_t kept, std::size_t per_vertex = 1) {
  if (v.empty()) return;
  std::vector<T> out(kept * per_vertex);
  for (std::size_t i = 0; i < remap.size(); ++i)
    if (remap[i] != ~0u)
      for (std::size_t k = 0; k < per_vertex; ++k) out[remap[i] * per_vertex + k] = v[i * per_vertex + k];
  v = std::move(out);
}

float point_triangle_distance(const vec3& p, const vec3& a, const vec3& b, const vec3& c) {
  // Closest point on a triangle (Ericson, Real-Time Collision Detection 5.1.5), by regions.
  const vec3 ab = b - a, ac = c - a, ap = p - a;
  const float d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0f && d2 <= 0.0f) return glm::length(p - a);
  const vec3 bp = p - b;
  const float d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0f && d4 <= d3) return glm::length(p - b);
  const float vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0f && d1 >= 0.0f && d3 <= 0.0f) return glm::length(p - (a + ab * (d1 / (d1 - d3))));
  const vec3 cp = p - c;
  const float d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0f && d5 <= d6) return glm::length(p - c);
  const float vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0f && d2 >= 0.0f && d6 <= 0.0f) return glm::length(p - (a + ac * (d2 / (d2 - d6))));
  const float va = d3 * d6 - d5 * d4;
  if (va <= 0.0f && (d4 - d3) >= 0.0f && (d5 - d6) >= 0.0f)
    return glm::length(p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))));
  const float denom = 1.0f / (va + vb + vc);
  return glm::length(p - (a + ab * (vb * denom) + ac * (vc * denom)));
}

}  // namespace

Result<MeshLod> simplify(const SkinnedMesh& mesh, std::size_t joint_count, const LodOptions& o) {
  if (!(o.triangle_ratio > 0.0f && o.triangle_ratio <= 1.0f)) return make_error("triangle_ratio must be in (0, 1]", "mesh_lod::simplify");
  if (!(o.max_error >= 0.0f) || !std::isfinite(o.max_error)) return make_error("max_error must be finite and >= 0", "mesh_lod::simplify");
  ANIMA_CHECK(mesh.validate(joint_count));
  const std::size_t n = mesh.vertex_count();
  MeshLod out;
  out.mesh = mesh;
  SkinnedMesh& m = out.mesh;
  if (mesh.indices.empty()) return out;
  // Each submesh (the whole index buffer without any) on its own, so materials stay apart.
  std::vector<Submesh> parts = mesh.submeshes;
  if (parts.empty()) parts.push_back({0, static_cast<std::uint32_t>(mesh.indices.size()), -1});
  const float scale = meshopt_simplifyScale(&mesh.positions[0].x, n, sizeof(vec3));
  std::vector<std::uint32_t> indices;
  std::vector<Submesh> new_parts;
  float worst = 0.0f;
  for (const Submesh& s : parts) {
    const std::uint32_t* first = mesh.indices.data() + s.first_index;
    const std::size_t target = std::max<std::size_t>(3, static_cast<std::size_t>(std::lround(s.index_count / 3 * o.triangle_ratio)) * 3);
    std::vector<std::uint32_t> simplified(s.index_count);
    float error = 0.0f;
    const std::size_t count = meshopt_simplify(simplified.data(), first, s.index_count, &mesh.positions[0].x, n, sizeof(vec3), target,
                                               o.max_error, o.lock_borders ? meshopt_SimplifyLockBorder : 0u, &error);
    worst = std::max(worst, error);
    new_parts.push_back({static_cast<std::uint32_t>(indices.size()), static_cast<std::uint32_t>(count), s.material});
    indices.insert(indices.end(), simplified.begin(), simplified.begin() + static_cast<std::ptrdiff_t>(count));
  }
  // Keep the vertices used, in first-use order (good for the vertex cache).
  std::vector<std::uint32_t> remap(n, ~0u);
  std::uint32_t kept = 0;
  for (std::uint32_t& i : indices) {
    if (remap[i] == ~0u) remap[i] = kept++;
    i = remap[i];
  }
  compact(m.positions, remap, kept);
  compact(m.normals, remap, kept);
  compact(m.tangents, remap, kept);
  compact(m.uvs, remap, kept);
  compact(m.colors, remap, kept);
  compact(m.joints, remap, kept, m.influences_per_vertex);
  compact(m.weights, remap, kept, m.influences_per_vertex);
  for (MorphTarget& t : m.morph_targets) {
    compact(t.position_deltas, remap, kept);
    compact(t.normal_deltas, remap, kept);
    compact(t.tangent_deltas, remap, kept);
  }
  m.indices = std::move(indices);
  m.submeshes = mesh.submeshes.empty() ? std::vector<Submesh>{} : new_parts;
  out.triangle_ratio = static_cast<float>(m.triangle_count()) / static_cast<float>(mesh.triangle_count());
  out.error = worst * scale;
  ANIMA_CHECK(m.validate(joint_count));
  return out;
}

float surface_deviation(const SkinnedMesh& original, const SkinnedMesh& lod) {
  float worst = 0.0f;
  for (const vec3& p : original.positions) {
    float best = std::numeric_limits<float>::max();
    for (std::size_t t = 0; t + 2 < lod.indices.size() && best > 0.0f; t += 3)
      best = std::min(best, point_triangle_distance(p, lod.positions[lod.indices[t]], lod.positions[lod.indices[t + 1]],
                                                     lod.positions[lod.indices[t + 2]]));
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace anima::mesh_lod
