// Writes the input meshes of the MikkTSpace comparison (tangents_mikktspace_test.cpp) as JSON:
//   skin_mikktspace_meshes OUT.json
// then tools/mikktspace-reference/generate.mjs runs the reference MikkTSpace implementation on
// them and writes src/skin/tests/data/mikktspace_reference.json (see its README.md).
// Every mesh is procedural (nothing from other projects). Floats are rounded to 7 significant
// digits here, so the C++ test and the reference read exactly the same float values.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "anima/core/math.h"
#include "anima/procedural/humanoid.h"

using namespace anima;

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

struct Mesh {
  std::string name, note;
  std::vector<vec3> p, n;
  std::vector<vec2> uv;
  std::vector<std::uint32_t> idx;
  std::uint32_t add(vec3 pos, vec3 nrm, vec2 t) {
    p.push_back(pos);
    n.push_back(nrm);
    uv.push_back(t);
    return std::uint32_t(p.size() - 1);
  }
  void tri(std::uint32_t a, std::uint32_t b, std::uint32_t c) { idx.insert(idx.end(), {a, b, c}); }
};

double round7(float f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.7g", double(f));
  const double d = std::strtod(buf, nullptr);
  return d == 0.0 ? 0.0 : d;  // no -0 in the fixture
}

// u = longitude / 2pi, v = colatitude / pi; the seam column is duplicated (u = 0 and u = 1),
// each pole is one vertex per segment (distinct u), as UV spheres are usually exported.
Mesh uv_sphere(int segments, int rings) {
  Mesh m;
  m.name = "uv_sphere";
  m.note = "UV sphere with a duplicated seam column, one pole vertex per segment";
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s <= segments; ++s) {
      const float theta = kPi * float(r) / rings, phi = 2.0f * kPi * float(s) / segments;
      const vec3 q(std::cos(phi) * std::sin(theta), std::cos(theta), -std::sin(phi) * std::sin(theta));
      m.add(q, q, vec2(float(s) / segments, float(r) / rings));
    }
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const std::uint32_t a = std::uint32_t(r * (segments + 1) + s), b = a + 1, c = a + std::uint32_t(segments) + 1,
                          d = c + 1;
      // CCW seen from outside (z = -sin(phi): phi runs counter-clockwise seen from +y).
      if (r > 0) m.tri(a, d, b);
      if (r + 1 < rings) m.tri(a, c, d);
    }
  return m;
}

// A gently curved plane over x in [-1, 1], y in [0, 1] whose left half has u flipped
// (u = |x|): the x = 0 column is shared by both halves, MikkTSpace splits it by handedness.
Mesh mirrored_plane(int cells) {
  Mesh m;
  m.name = "mirrored_plane";
  m.note = "curved plane, left half u mirrored (u = |x|), mirror column shared";
  const int nx = 2 * cells;
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i <= nx; ++i) {
      const float x = -1.0f + 2.0f * float(i) / nx, y = float(j) / cells;
      const float z = 0.08f * std::sin(2.0f * x + 1.0f) * std::cos(3.0f * y);
      const float dzdx = 0.16f * std::cos(2.0f * x + 1.0f) * std::cos(3.0f * y);
      const float dzdy = -0.24f * std::sin(2.0f * x + 1.0f) * std::sin(3.0f * y);
      m.add(vec3(x, y, z), glm::normalize(vec3(-dzdx, -dzdy, 1.0f)), vec2(std::abs(x), y));
    }
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::uint32_t a = std::uint32_t(j * (nx + 1) + i), b = a + 1, c = a + std::uint32_t(nx) + 1, d = c + 1;
      if ((i + j) % 2 == 0) {
        m.tri(a, b, d);
        m.tri(a, d, c);
      } else {
        m.tri(a, b, c);
        m.tri(b, d, c);
      }
    }
  return m;
}

// A closed cylinder: side with a duplicated seam (u around, v up), caps with their own
// vertices and normals and planar UVs (u = x, v = z), so the two caps have opposite handedness.
Mesh cylinder(int segments, int rows) {
  Mesh m;
  m.name = "cylinder";
  m.note = "cylinder, side seam duplicated, flat caps with planar UVs (opposite handedness)";
  const float radius = 0.4f, height = 1.2f;
  for (int r = 0; r <= rows; ++r)
    for (int s = 0; s <= segments; ++s) {
      const float phi = 2.0f * kPi * float(s) / segments;
      const vec3 dir(std::cos(phi), 0.0f, -std::sin(phi));
      m.add(vec3(radius * dir.x, height * float(r) / rows, radius * dir.z), dir,
            vec2(float(s) / segments, float(r) / rows));
    }
  for (int r = 0; r < rows; ++r)
    for (int s = 0; s < segments; ++s) {
      const std::uint32_t a = std::uint32_t(r * (segments + 1) + s), b = a + 1, c = a + std::uint32_t(segments) + 1,
                          d = c + 1;
      m.tri(a, b, d);
      m.tri(a, d, c);
    }
  for (int cap = 0; cap < 2; ++cap) {
    const float y = cap ? height : 0.0f;
    const vec3 nrm(0.0f, cap ? 1.0f : -1.0f, 0.0f);
    const std::uint32_t centre = m.add(vec3(0, y, 0), nrm, vec2(0.5f, 0.5f));
    const std::uint32_t first = std::uint32_t(m.p.size());
    for (int s = 0; s < segments; ++s) {
      const float phi = 2.0f * kPi * float(s) / segments;
      const vec3 q(radius * std::cos(phi), y, -radius * std::sin(phi));
      m.add(q, nrm, vec2(0.5f + q.x, 0.5f + q.z));
    }
    for (int s = 0; s < segments; ++s) {
      const std::uint32_t a = first + std::uint32_t(s), b = first + std::uint32_t((s + 1) % segments);
      if (cap)
        m.tri(centre, a, b);  // CCW seen from +y
      else
        m.tri(centre, b, a);
    }
  }
  return m;
}

// A grid with random position jitter and height, normals tilted away from the face normals,
// and a sheared, noisy UV map (u and v far from orthogonal on the surface).
Mesh perturbed_grid(int cells, std::uint32_t seed) {
  Mesh m;
  m.name = "perturbed_grid";
  m.note = "jittered grid, random heights, tilted normals, sheared noisy UVs";
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i <= cells; ++i) {
      const float x = float(i) / cells + 0.3f / cells * unit(rng), y = float(j) / cells + 0.3f / cells * unit(rng);
      const float z = 0.05f * unit(rng);
      const vec3 nrm = glm::normalize(vec3(0.25f * unit(rng), 0.25f * unit(rng), 1.0f));
      const vec2 t(0.9f * x + 0.55f * y + 0.01f * unit(rng), 0.35f * x + 0.7f * y + 0.01f * unit(rng));
      m.add(vec3(x, y, z), nrm, t);
    }
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      const std::uint32_t a = std::uint32_t(j * (cells + 1) + i), b = a + 1, c = a + std::uint32_t(cells) + 1, d = c + 1;
      m.tri(a, b, d);
      m.tri(a, d, c);
    }
  return m;
}

// A bent grid whose rows 2 and 3 have the same v: the strip between them is triangles with
// zero UV area (collinear UVs) that share every vertex with good triangles; plus a flap.
Mesh degenerate_uv(int cells) {
  Mesh m;
  m.name = "degenerate_uv";
  m.note = "grid with a strip of zero-UV-area triangles (rows with equal v) and a flap with a collinear-UV triangle";
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i <= cells; ++i) {
      const float x = float(i) / cells, y = float(j) / cells, z = 0.3f * x * x;
      const float v = j <= 2 ? y : float(j - 1) / cells;  // rows 2 and 3 share v
      m.add(vec3(x, y, z), glm::normalize(vec3(-0.6f * x, 0.0f, 1.0f)), vec2(x + 0.2f * y, v));
    }
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      const std::uint32_t a = std::uint32_t(j * (cells + 1) + i), b = a + 1, c = a + std::uint32_t(cells) + 1, d = c + 1;
      m.tri(a, b, d);
      m.tri(a, d, c);
    }
  // An extra flap below the bottom edge: a triangle sharing the grid's edge 0-1 whose tip has
  // vertex 0's UV (0, 0), so its UV area is zero; the tip has no other face (no tangent defined).
  const std::uint32_t tip = m.add(vec3(0.5f / cells, -0.4f / cells, 0.0f), vec3(0, 0, 1), m.uv[0]);
  m.tri(1, 0, tip);
  return m;
}

// A tilted planar grid with two zero-area slivers, as welding or a seam leaves them, both with
// non-zero UV area: one with two coincident positions (of different UV; MikkTSpace drops it),
// one with three collinear positions whose middle corner, a grid vertex, has angle pi
// (MikkTSpace counts it).
Mesh zero_area(int cells) {
  Mesh m;
  m.name = "zero_area";
  m.note = "tilted plane with zero-area slivers (coincident / collinear positions, non-zero UV area)";
  const vec3 nrm = glm::normalize(vec3(-0.2f, -0.1f, 1.0f));
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i <= cells; ++i) {
      const float x = float(i) / cells, y = float(j) / cells;
      m.add(vec3(x, y, 0.2f * x + 0.1f * y), nrm, vec2(x, y));
    }
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      const std::uint32_t a = std::uint32_t(j * (cells + 1) + i), b = a + 1, c = a + std::uint32_t(cells) + 1, d = c + 1;
      m.tri(a, b, d);
      m.tri(a, d, c);
    }
  const auto at = [&](int i, int j) { return std::uint32_t(j * (cells + 1) + i); };
  // Coincident: grid vertex (3, 2), its neighbour (4, 3) and a copy of (3, 2) with another UV.
  const std::uint32_t v = at(3, 2);
  m.tri(v, at(4, 3), m.add(m.p[v], m.n[v], m.uv[v] + vec2(0.05f, 0.13f)));
  // Collinear: copies of (2, 1) and (2, 3) with other UVs, and grid vertex (2, 2) between them.
  const std::uint32_t lo = at(2, 1), hi = at(2, 3);
  m.tri(m.add(m.p[lo], m.n[lo], m.uv[lo] + vec2(0.1f, 0.0f)), m.add(m.p[hi], m.n[hi], m.uv[hi] + vec2(0.05f, -0.1f)),
        at(2, 2));
  return m;
}

// A patch of a sphere with its normals pointing inward (against the CCW winding), as in
// inside-out or badly exported geometry: MikkTSpace's handedness follows the UV winding only.
Mesh flipped_normals() {
  Mesh m = uv_sphere(10, 6);
  m.name = "flipped_normals";
  m.note = "UV sphere (10x6) with normals negated (pointing against the winding)";
  for (vec3& nrm : m.n) nrm = -nrm;
  return m;
}

// Part of the procedural character's body mesh (the head and neck, detail 1) with a cylindrical
// UV projection about the body's vertical axis; triangles across the projection's seam (at the
// back, u = 0 / 1) get duplicated vertices with u + 1, as a real UV seam would.
Mesh character_head() {
  Mesh m;
  m.name = "procedural_head";
  procedural::HumanoidOptions opt;
  opt.mesh_detail = 1;
  auto body = procedural::make_humanoid_mesh(opt);
  if (!body) {
    std::fprintf(stderr, "skin_mikktspace_meshes: %s\n", body.error().message().c_str());
    std::exit(1);
  }
  const float y_min = 0.86f * opt.height_m;
  m.note = "procedural humanoid (detail 1) head and neck above y = 0.86 H, cylindrical UVs with a seam at the back";
  std::map<std::uint32_t, std::uint32_t> kept, wrapped;
  auto u_of = [](const vec3& q) { return 0.5f + std::atan2(q.x, q.z) / (2.0f * kPi); };  // 0.5 at the front (+z)
  for (std::size_t f = 0; f + 2 < body->indices.size(); f += 3) {
    const std::uint32_t v[3] = {body->indices[f], body->indices[f + 1], body->indices[f + 2]};
    bool inside = true;
    float u[3];
    for (int c = 0; c < 3; ++c) {
      inside = inside && body->positions[v[c]].y > y_min;
      u[c] = u_of(body->positions[v[c]]);
    }
    if (!inside) continue;
    const bool across = std::max({u[0], u[1], u[2]}) - std::min({u[0], u[1], u[2]}) > 0.5f;
    std::uint32_t out[3];
    for (int c = 0; c < 3; ++c) {
      const bool wrap = across && u[c] < 0.5f;
      auto& table = wrap ? wrapped : kept;
      auto it = table.find(v[c]);
      if (it == table.end()) {
        const vec3& q = body->positions[v[c]];
        const vec2 t(u[c] + (wrap ? 1.0f : 0.0f), (q.y - y_min) / (opt.height_m - y_min));
        it = table.emplace(v[c], m.add(q, glm::normalize(body->normals[v[c]]), t)).first;
      }
      out[c] = it->second;
    }
    m.tri(out[0], out[1], out[2]);
  }
  return m;
}

nlohmann::json to_json(const Mesh& m) {
  nlohmann::json j;
  j["name"] = m.name;
  j["note"] = m.note;
  auto& p = j["positions"] = nlohmann::json::array();
  auto& n = j["normals"] = nlohmann::json::array();
  auto& t = j["uvs"] = nlohmann::json::array();
  for (std::size_t v = 0; v < m.p.size(); ++v) {
    for (int k = 0; k < 3; ++k) p.push_back(round7(m.p[v][k]));
    for (int k = 0; k < 3; ++k) n.push_back(round7(m.n[v][k]));
    for (int k = 0; k < 2; ++k) t.push_back(round7(m.uv[v][k]));
  }
  j["indices"] = m.idx;
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: skin_mikktspace_meshes OUT.json\n");
    return 2;
  }
  const std::vector<Mesh> meshes = {uv_sphere(24, 12), mirrored_plane(5),  cylinder(16, 3),       perturbed_grid(9, 20261213u),
                                    degenerate_uv(6),  zero_area(5), flipped_normals(), character_head()};
  nlohmann::json out;
  out["meshes"] = nlohmann::json::array();
  for (const Mesh& m : meshes) {
    out["meshes"].push_back(to_json(m));
    std::fprintf(stderr, "%-16s %5zu vertices %5zu triangles\n", m.name.c_str(), m.p.size(), m.idx.size() / 3);
  }
  std::ofstream f(argv[1]);
  f << out.dump() << "\n";
  if (!f) {
    std::fprintf(stderr, "skin_mikktspace_meshes: cannot write %s\n", argv[1]);
    return 1;
  }
  return 0;
}
