#include "anima/skin/tangents.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <unordered_map>

namespace anima::skin {
namespace {

// Bit pattern of (position, normal, uv): the weld key.
struct Key {
  std::uint32_t bits[8];
  bool operator==(const Key& o) const { return std::memcmp(bits, o.bits, sizeof bits) == 0; }
};
struct KeyHash {
  std::size_t operator()(const Key& k) const {
    std::uint64_t h = 1469598103934665603ull;
    for (std::uint32_t b : k.bits) {
      h ^= b;
      h *= 1099511628211ull;
    }
    return static_cast<std::size_t>(h);
  }
};

Key key_of(const vec3& p, const vec3& n, const vec2& uv) {
  Key k{};
  const float f[8] = {p.x, p.y, p.z, n.x, n.y, n.z, uv.x, uv.y};
  for (int i = 0; i < 8; ++i) {
    const float v = f[i] == 0.0f ? 0.0f : f[i];  // -0 and +0 weld
    std::memcpy(&k.bits[i], &v, 4);
  }
  return k;
}

// v minus its component along unit n; zero when n is zero.
vec3 project(const vec3& v, const vec3& n) { return v - n * glm::dot(n, v); }

vec3 unit_or_zero(const vec3& v) {
  const float len2 = glm::dot(v, v);
  return len2 > 0.0f && std::isfinite(len2) ? v / std::sqrt(len2) : vec3(0.0f);
}

// Any unit vector orthogonal to unit n (the axis least aligned with n, made orthogonal).
vec3 any_orthogonal(const vec3& n) {
  const vec3 a = std::abs(n.x) <= std::abs(n.y) && std::abs(n.x) <= std::abs(n.z) ? vec3(1, 0, 0)
                 : std::abs(n.y) <= std::abs(n.z)                                  ? vec3(0, 1, 0)
                                                                                   : vec3(0, 0, 1);
  const vec3 t = unit_or_zero(project(a, n));
  return t == vec3(0.0f) ? vec3(1, 0, 0) : t;
}

}  // namespace

Status generate_tangents(std::span<const vec3> positions, std::span<const vec3> normals, std::span<const vec2> uvs,
                         std::span<const std::uint32_t> indices, std::span<vec4> out) {
  const std::size_t n = positions.size();
  if (normals.size() != n || uvs.size() != n)
    return make_error("generate_tangents: " + std::to_string(n) + " positions but " + std::to_string(normals.size()) +
                      " normals and " + std::to_string(uvs.size()) + " UVs (tangents need both, one per vertex)");
  if (out.size() != n)
    return make_error("generate_tangents: the output has " + std::to_string(out.size()) + " tangents for " +
                      std::to_string(n) + " vertices");
  if (indices.size() % 3 != 0)
    return make_error("generate_tangents: " + std::to_string(indices.size()) + " indices is not a triangle list");
  for (std::size_t i = 0; i < indices.size(); ++i)
    if (indices[i] >= n)
      return make_error("generate_tangents: index " + std::to_string(i) + " is " + std::to_string(indices[i]) +
                        ", the mesh has " + std::to_string(n) + " vertices");

  // Weld: each vertex points at the first vertex with the same position, normal and UV.
  std::vector<std::uint32_t> rep(n);
  {
    std::unordered_map<Key, std::uint32_t, KeyHash> first;
    first.reserve(n);
    for (std::size_t v = 0; v < n; ++v)
      rep[v] = first.try_emplace(key_of(positions[v], normals[v], uvs[v]), static_cast<std::uint32_t>(v)).first->second;
  }
  std::vector<vec3> unit_normal(n);
  for (std::size_t v = 0; v < n; ++v) unit_normal[v] = unit_or_zero(normals[v]);

  std::vector<vec3> sum_t(n, vec3(0.0f)), sum_b(n, vec3(0.0f));
  for (std::size_t f = 0; f + 2 < indices.size(); f += 3) {
    const std::uint32_t idx[3] = {indices[f], indices[f + 1], indices[f + 2]};
    const vec3 e1 = positions[idx[1]] - positions[idx[0]], e2 = positions[idx[2]] - positions[idx[0]];
    const vec2 d1 = uvs[idx[1]] - uvs[idx[0]], d2 = uvs[idx[2]] - uvs[idx[0]];
    const float det = d1.x * d2.y - d2.x * d1.y;  // twice the signed UV area
    const vec3 area = glm::cross(e1, e2);
    if (!(std::abs(det) > 0.0f) || !(glm::dot(area, area) > 0.0f)) continue;  // degenerate: no contribution
    // dP/du and dP/dv of the triangle's linear UV map (the division by det keeps the orientation).
    const vec3 t = (e1 * d2.y - e2 * d1.y) / det;
    const vec3 b = (e2 * d1.x - e1 * d2.x) / det;
    if (!std::isfinite(glm::dot(t, t)) || !std::isfinite(glm::dot(b, b))) continue;
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t v = idx[c];
      const vec3& nv = unit_normal[v];
      // Corner angle between the two edges leaving this corner, in the normal's plane.
      const vec3 a0 = unit_or_zero(project(positions[idx[(c + 1) % 3]] - positions[v], nv));
      const vec3 a1 = unit_or_zero(project(positions[idx[(c + 2) % 3]] - positions[v], nv));
      if (a0 == vec3(0.0f) || a1 == vec3(0.0f)) continue;
      const float angle = std::acos(std::clamp(glm::dot(a0, a1), -1.0f, 1.0f));
      const std::uint32_t r = rep[v];
      sum_t[r] += angle * unit_or_zero(project(t, nv));
      sum_b[r] += angle * unit_or_zero(project(b, nv));
    }
  }

  for (std::size_t v = 0; v < n; ++v) {
    const std::uint32_t r = rep[v];
    const vec3& nv = unit_normal[v];
    vec3 t = unit_or_zero(project(sum_t[r], nv));
    if (t == vec3(0.0f)) {
      out[v] = vec4(any_orthogonal(nv), 1.0f);
      continue;
    }
    const float w = glm::dot(glm::cross(nv, t), sum_b[r]) < 0.0f ? -1.0f : 1.0f;
    out[v] = vec4(t, w);
  }
  return ok();
}

Status generate_tangents(const SkinnedMesh& mesh, std::span<vec4> out) {
  if (mesh.normals.empty()) return make_error("generate_tangents: mesh '" + mesh.name + "' has no normals");
  if (mesh.uvs.empty()) return make_error("generate_tangents: mesh '" + mesh.name + "' has no UVs");
  return generate_tangents(mesh.positions, mesh.normals, mesh.uvs, mesh.indices, out);
}

Result<std::vector<vec4>> generate_tangents(const SkinnedMesh& mesh) {
  std::vector<vec4> out(mesh.vertex_count());
  ANIMA_CHECK(generate_tangents(mesh, out));
  return out;
}

}  // namespace anima::skin
