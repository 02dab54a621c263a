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

  // Per triangle, as MikkTSpace classifies them: kDegenerate (two coincident positions: left out
  // entirely), kAny (zero UV area or a vanishing UV derivative: contributes nothing, but joins
  // the neighbouring group and connects it across), kGood (contributes, orientation = the sign of
  // its UV area). Three distinct collinear positions are not degenerate there: such a sliver
  // contributes, at its middle corner with the angle pi.
  enum : std::uint8_t { kDegenerate, kAny, kGood };
  const std::size_t faces = indices.size() / 3;
  std::vector<std::uint8_t> kind(faces, kDegenerate);
  std::vector<std::uint8_t> preserving(faces, 0);  // UV orientation (det > 0): w = +1
  std::vector<vec3> face_t(faces), face_b(faces);   // dP/du, dP/dv
  for (std::size_t f = 0; f < faces; ++f) {
    const std::uint32_t* idx = &indices[3 * f];
    const vec3 &p0 = positions[idx[0]], &p1 = positions[idx[1]], &p2 = positions[idx[2]];
    if (p0 == p1 || p0 == p2 || p1 == p2) continue;
    const vec3 e1 = p1 - p0, e2 = p2 - p0;
    const vec2 d1 = uvs[idx[1]] - uvs[idx[0]], d2 = uvs[idx[2]] - uvs[idx[0]];
    const float det = d1.x * d2.y - d2.x * d1.y;  // twice the signed UV area
    preserving[f] = det > 0.0f;
    kind[f] = kAny;
    if (!(std::abs(det) > 0.0f)) continue;
    // The UV map's derivatives (the division by det keeps the orientation).
    const vec3 t = (e1 * d2.y - e2 * d1.y) / det, b = (e2 * d1.x - e1 * d2.x) / det;
    const float t2 = glm::dot(t, t), b2 = glm::dot(b, b);
    if (!(t2 > 0.0f) || !(b2 > 0.0f) || !std::isfinite(t2) || !std::isfinite(b2)) continue;
    face_t[f] = t;
    face_b[f] = b;
    kind[f] = kGood;
  }

  // Edge neighbours between non-degenerate triangles over the welded vertices: edge c of a face
  // (corner c to corner c + 1) pairs with the first still unpaired opposite edge, as MikkTSpace
  // pairs them (consistently wound neighbours only; a non-manifold edge pairs once).
  constexpr std::uint32_t kNone = ~std::uint32_t(0);
  std::vector<std::uint32_t> welded_corner(indices.size());
  for (std::size_t i = 0; i < indices.size(); ++i) welded_corner[i] = rep[indices[i]];
  const auto welded = [&](std::size_t f, int c) { return welded_corner[3 * f + std::size_t(c)]; };
  std::vector<std::uint32_t> neighbour(3 * faces, kNone);  // face across edge 3f + c
  {
    // The edges leaving each welded vertex (3f + c, by face), as compressed rows.
    std::vector<std::uint32_t> start(n + 1, 0), leaving;
    for (std::size_t f = 0; f < faces; ++f)
      if (kind[f] != kDegenerate)
        for (int c = 0; c < 3; ++c) ++start[welded(f, c) + 1];
    for (std::size_t v = 0; v < n; ++v) start[v + 1] += start[v];
    leaving.resize(start[n]);
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t f = 0; f < faces; ++f)
      if (kind[f] != kDegenerate)
        for (int c = 0; c < 3; ++c) leaving[fill[welded(f, c)]++] = std::uint32_t(3 * f + std::size_t(c));
    for (std::size_t f = 0; f < faces; ++f) {
      if (kind[f] == kDegenerate) continue;
      for (int c = 0; c < 3; ++c) {
        const std::size_t e = 3 * f + std::size_t(c);
        if (neighbour[e] != kNone) continue;
        const std::uint32_t from = welded(f, c), to = welded(f, (c + 1) % 3);
        for (std::uint32_t i = start[to]; i < start[to + 1]; ++i) {
          const std::uint32_t other = leaving[i], g = other / 3;
          if (neighbour[other] == kNone && g != f && welded(g, int(other % 3 + 1) % 3) == from) {
            neighbour[e] = g;
            neighbour[other] = std::uint32_t(f);
            break;
          }
        }
      }
    }
  }

  // MikkTSpace's groups: per welded vertex, the faces around it connected across the edges that
  // meet there, of one UV orientation (a kAny face takes the orientation of the first group that
  // reaches it). MikkTSpace gives every group its own frame, splitting the vertex (mirrored UVs,
  // fans that touch only at the vertex); here a vertex keeps one tangent, the heaviest group's
  // (by angle weight), computed as MikkTSpace computes it.
  struct Group {
    vec3 t{0.0f}, b{0.0f};
    float weight = 0.0f;
    bool preserving = false;
    std::uint32_t vertex = 0;  // welded
  };
  std::vector<Group> groups;
  groups.reserve(n);
  std::vector<std::uint32_t> corner_group(3 * faces, kNone);
  std::vector<std::uint32_t> stack;
  for (std::size_t f = 0; f < faces; ++f) {
    if (kind[f] != kGood) continue;
    for (int c = 0; c < 3; ++c) {
      if (corner_group[3 * f + std::size_t(c)] != kNone) continue;
      const std::uint32_t g = std::uint32_t(groups.size()), v = welded(f, c);
      groups.push_back(Group{vec3(0.0f), vec3(0.0f), 0.0f, preserving[f] != 0, v});
      corner_group[3 * f + std::size_t(c)] = g;
      stack.assign({neighbour[3 * f + std::size_t(c)], neighbour[3 * f + std::size_t((c + 2) % 3)]});
      while (!stack.empty()) {
        const std::uint32_t h = stack.back();
        stack.pop_back();
        if (h == kNone) continue;
        int k = 0;
        while (k < 3 && welded(h, k) != v) ++k;
        if (k == 3 || corner_group[3 * h + std::size_t(k)] != kNone) continue;
        if (kind[h] == kAny && corner_group[3 * h] == kNone && corner_group[3 * h + 1] == kNone &&
            corner_group[3 * h + 2] == kNone)
          preserving[h] = groups[g].preserving;
        if ((preserving[h] != 0) != groups[g].preserving) continue;
        corner_group[3 * h + std::size_t(k)] = g;
        stack.push_back(neighbour[3 * h + std::size_t((k + 2) % 3)]);
        stack.push_back(neighbour[3 * h + std::size_t(k)]);
      }
    }
  }

  // Each good corner adds its face's derivatives, projected into the plane of the vertex normal
  // and normalized, weighted by the corner's angle between its two edges in that plane. As in
  // MikkTSpace an edge that vanishes there (an edge along the normal) stays a zero vector, which
  // makes the cosine 0: weight pi / 2.
  for (std::size_t f = 0; f < faces; ++f) {
    if (kind[f] != kGood) continue;
    const std::uint32_t* idx = &indices[3 * f];
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t v = idx[c];
      const vec3& nv = unit_normal[v];
      const vec3 a0 = unit_or_zero(project(positions[idx[(c + 1) % 3]] - positions[v], nv));
      const vec3 a1 = unit_or_zero(project(positions[idx[(c + 2) % 3]] - positions[v], nv));
      const float angle = std::acos(std::clamp(glm::dot(a0, a1), -1.0f, 1.0f));
      Group& g = groups[corner_group[3 * f + std::size_t(c)]];
      g.t += angle * unit_or_zero(project(face_t[f], nv));
      g.b += angle * unit_or_zero(project(face_b[f], nv));
      g.weight += angle;
    }
  }

  // Per welded vertex the heaviest group whose tangent does not vanish (ties: the first made).
  std::vector<std::uint32_t> best(n, kNone);
  for (std::uint32_t g = 0; g < groups.size(); ++g) {
    const std::uint32_t v = groups[g].vertex;
    if (unit_or_zero(project(groups[g].t, unit_normal[v])) == vec3(0.0f)) continue;
    if (best[v] == kNone || groups[g].weight > groups[best[v]].weight) best[v] = g;
  }

  for (std::size_t v = 0; v < n; ++v) {
    const std::uint32_t g = best[rep[v]];
    const vec3& nv = unit_normal[v];
    if (g == kNone) {
      out[v] = vec4(any_orthogonal(nv), 1.0f);
      continue;
    }
    const vec3 t = unit_or_zero(project(groups[g].t, nv));
    // Handedness from the normal: +1 where cross(n, t) points along the bitangent sum. Where the
    // normals agree with the winding (counter-clockwise around them) this is MikkTSpace's sign,
    // the group's UV orientation; with normals against the winding the two differ.
    const float w = glm::dot(glm::cross(nv, t), groups[g].b) < 0.0f ? -1.0f : 1.0f;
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
