// skin::generate_tangents against the reference MikkTSpace implementation.
//
// tests/data/mikktspace_reference.json holds procedural meshes (skin_mikktspace_meshes) and the
// tangent the reference (npm mikktspace 1.1.1 = gltf-rs/mikktspace in WebAssembly) gives every
// triangle corner; tools/mikktspace-reference/README.md says how to regenerate it.
//
// Per corner: the angle between anima's tangent (of the corner's vertex) and the reference's,
// and whether the handedness w agrees. Corners fall in three classes:
//  - regular: every corner of the welded vertex has the same reference frame (anima's model,
//    one tangent per vertex, can represent it): tight bounds;
//  - split: MikkTSpace gives the corners of one welded vertex different frames (faces of
//    opposite UV handedness around a mirror line, or fans not connected by edges). anima keeps
//    one tangent per vertex, so it must match one of them (the heaviest, by angle), not all;
//  - undefined: the vertex has no corner with non-zero UV area and angle (MikkTSpace writes a
//    default, anima any unit vector orthogonal to the normal): not compared.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "anima/skin/tangents.h"

namespace anima {
namespace {

struct RefMesh {
  std::string name;
  std::vector<vec3> positions, normals;
  std::vector<vec2> uvs;
  std::vector<std::uint32_t> indices;
  std::vector<vec4> reference;  // one per index
};

std::vector<RefMesh> load_fixture() {
  const std::filesystem::path path = std::filesystem::path(ANIMA_SKIN_TEST_DATA_DIR) / "mikktspace_reference.json";
  std::ifstream f(path);
  if (!f) {
    ADD_FAILURE() << "cannot open " << path;
    return {};
  }
  const nlohmann::json j = nlohmann::json::parse(f);
  std::vector<RefMesh> out;
  for (const auto& m : j.at("meshes")) {
    RefMesh r;
    r.name = m.at("name").get<std::string>();
    const auto p = m.at("positions").get<std::vector<float>>(), n = m.at("normals").get<std::vector<float>>(),
               t = m.at("uvs").get<std::vector<float>>(), tan = m.at("tangents").get<std::vector<float>>();
    r.indices = m.at("indices").get<std::vector<std::uint32_t>>();
    for (std::size_t v = 0; v + 2 < p.size(); v += 3) r.positions.emplace_back(p[v], p[v + 1], p[v + 2]);
    for (std::size_t v = 0; v + 2 < n.size(); v += 3) r.normals.emplace_back(n[v], n[v + 1], n[v + 2]);
    for (std::size_t v = 0; v + 1 < t.size(); v += 2) r.uvs.emplace_back(t[v], t[v + 1]);
    for (std::size_t c = 0; c + 3 < tan.size(); c += 4) r.reference.emplace_back(tan[c], tan[c + 1], tan[c + 2], tan[c + 3]);
    EXPECT_EQ(r.reference.size(), r.indices.size()) << r.name;
    out.push_back(std::move(r));
  }
  return out;
}

float angle_deg(const vec3& a, const vec3& b) {
  return float(std::atan2(double(glm::length(glm::cross(a, b))), double(glm::dot(a, b))) * 180.0 /
               std::numbers::pi);
}

// MikkTSpace's weld key: bit-identical position, normal and UV (+0 and -0 alike).
std::string weld_key(const RefMesh& m, std::uint32_t v) {
  float f[8] = {m.positions[v].x, m.positions[v].y, m.positions[v].z, m.normals[v].x,
                m.normals[v].y,   m.normals[v].z,   m.uvs[v].x,       m.uvs[v].y};
  for (float& x : f) x = x == 0.0f ? 0.0f : x;
  return std::string(reinterpret_cast<const char*>(f), sizeof f);
}

struct Stats {
  std::size_t corners = 0, regular = 0, split = 0, undefined = 0;
  std::size_t sign_mismatch = 0;        // regular corners with a different w
  std::size_t split_vertices = 0, split_unmatched = 0;  // split vertices matching none of their frames
  std::size_t split_corners_matched = 0;
  float max_deg = 0.0f, p99_deg = 0.0f, p50_deg = 0.0f;
};

constexpr float kSplitMatchDeg = 0.05f;  // "anima picked this one of the vertex's frames"

// Compares anima's per-vertex tangents with the reference's per-corner ones.
Stats compare(const RefMesh& m, const std::vector<vec4>& anima) {
  Stats s;
  s.corners = m.indices.size();
  // Welded groups of corners.
  std::map<std::string, std::vector<std::size_t>> groups;
  for (std::size_t c = 0; c < m.indices.size(); ++c) groups[weld_key(m, m.indices[c])].push_back(c);
  // Vertices with a corner that defines a tangent: in a face with non-zero UV area and no two
  // coincident positions, with a corner angle of more than 0.1 degrees (slivers have 0 at their
  // ends, and there the reference and anima write an arbitrary vector).
  std::vector<char> defined(m.positions.size(), 0);
  for (std::size_t f = 0; f + 2 < m.indices.size(); f += 3) {
    const std::uint32_t* v = &m.indices[f];
    const vec2 d1 = m.uvs[v[1]] - m.uvs[v[0]], d2 = m.uvs[v[2]] - m.uvs[v[0]];
    if (d1.x * d2.y - d2.x * d1.y == 0.0f) continue;
    for (int c = 0; c < 3; ++c) {
      const vec3 a = m.positions[v[(c + 1) % 3]] - m.positions[v[c]], b = m.positions[v[(c + 2) % 3]] - m.positions[v[c]];
      if (glm::dot(a, a) == 0.0f || glm::dot(b, b) == 0.0f) goto next_face;
    }
    for (int c = 0; c < 3; ++c) {
      const vec3 a = m.positions[v[(c + 1) % 3]] - m.positions[v[c]], b = m.positions[v[(c + 2) % 3]] - m.positions[v[c]];
      if (angle_deg(a, b) > 0.1f) defined[v[c]] = 1;
    }
  next_face:;
  }
  std::vector<float> angles;
  for (const auto& [key, corners] : groups) {
    bool any_defined = false;
    for (std::size_t c : corners) any_defined = any_defined || defined[m.indices[c]];
    if (!any_defined) {
      s.undefined += corners.size();
      continue;
    }
    const vec4& first = m.reference[corners.front()];
    bool split = false;
    for (std::size_t c : corners)
      split = split || m.reference[c].w != first.w || angle_deg(vec3(m.reference[c]), vec3(first)) > 1e-3f;
    if (!split) {
      for (std::size_t c : corners) {
        const vec4& a = anima[m.indices[c]];
        angles.push_back(angle_deg(vec3(a), vec3(m.reference[c])));
        s.sign_mismatch += a.w != m.reference[c].w;
      }
      s.regular += corners.size();
      continue;
    }
    ++s.split_vertices;
    s.split += corners.size();
    std::size_t matched = 0;
    for (std::size_t c : corners) {
      const vec4& a = anima[m.indices[c]];
      matched += a.w == m.reference[c].w && angle_deg(vec3(a), vec3(m.reference[c])) <= kSplitMatchDeg;
    }
    s.split_corners_matched += matched;
    s.split_unmatched += matched == 0;
  }
  if (!angles.empty()) {
    std::sort(angles.begin(), angles.end());
    s.max_deg = angles.back();
    s.p99_deg = angles[std::min(angles.size() - 1, std::size_t(0.99 * double(angles.size())))];
    s.p50_deg = angles[angles.size() / 2];
  }
  return s;
}

// The bounds every fixture mesh has to meet. Measured: at most 1.3e-5 degrees on every mesh
// (float rounding; see the printed table), so these leave room for other compilers and FMA
// while a real difference in the algorithm (weights, welding, grouping) shows as degrees.
constexpr float kMaxDeg = 0.01f, kP99Deg = 0.001f;

// The one known difference: anima's handedness follows the vertex normal (w = +1 where
// cross(n, t) points along dP/dv), MikkTSpace's the UV winding alone (w = +1 where the UV area
// is positive, counter-clockwise). They agree wherever the normals agree with the winding, and
// are opposite on every corner of "flipped_normals", whose normals point against it.
bool w_opposite(const std::string& name) { return name == "flipped_normals"; }

void expect_within_bounds(const std::string& name, const Stats& s) {
  EXPECT_LE(s.max_deg, kMaxDeg) << name;
  EXPECT_LE(s.p99_deg, kP99Deg) << name;
  EXPECT_EQ(s.sign_mismatch, w_opposite(name) ? s.regular : 0u) << name;
  EXPECT_EQ(s.split_unmatched, 0u) << name;
}

bool within_bounds(const std::string& name, const Stats& s) {
  return s.max_deg <= kMaxDeg && s.p99_deg <= kP99Deg && s.sign_mismatch == (w_opposite(name) ? s.regular : 0u) &&
         s.split_unmatched == 0;
}

std::vector<vec4> anima_tangents(const RefMesh& m) {
  std::vector<vec4> out(m.positions.size());
  const Status st = skin::generate_tangents(m.positions, m.normals, m.uvs, m.indices, out);
  EXPECT_TRUE(st) << m.name << ": " << st.error().message();
  return out;
}

TEST(TangentsMikkTSpace, MatchesTheReferenceOnEveryFixtureMesh) {
  const std::vector<RefMesh> meshes = load_fixture();
  ASSERT_GE(meshes.size(), 7u);
  std::printf("[ mikktspace ] %-16s %7s %7s %5s %5s %10s %10s %10s %5s %11s\n", "mesh", "corners", "regular", "split",
              "undef", "max deg", "p99 deg", "p50 deg", "w!=", "split match");
  std::size_t regular = 0, split_vertices = 0;
  for (const RefMesh& m : meshes) {
    const Stats s = compare(m, anima_tangents(m));
    std::printf("[ mikktspace ] %-16s %7zu %7zu %5zu %5zu %10.2e %10.2e %10.2e %5zu %5zu/%-5zu\n", m.name.c_str(),
                s.corners, s.regular, s.split, s.undefined, double(s.max_deg), double(s.p99_deg), double(s.p50_deg),
                s.sign_mismatch, s.split_corners_matched, s.split);
    expect_within_bounds(m.name, s);
    regular += s.regular;
    split_vertices += s.split_vertices;
    // Where MikkTSpace splits is known per mesh: the mirror column of the mirrored plane, the
    // vertices of the perturbed grid's two folded (UV-reversed) triangles, and the middle of
    // zero_area's collinear sliver (a fan of its own: its other corners are not welded).
    if (m.name == "mirrored_plane" || m.name == "perturbed_grid" || m.name == "zero_area") {
      EXPECT_GT(s.split_vertices, 0u) << m.name;
    } else {
      EXPECT_EQ(s.split_vertices, 0u) << m.name;
    }
  }
  EXPECT_GT(regular, 4500u);
  EXPECT_GT(split_vertices, 0u);
}

// The comparison has to be able to fail: tangents turned by 5 degrees about the normal, one
// flipped handedness, or a vertex frame that matches neither of its split frames.
TEST(TangentsMikkTSpace, TheComparisonCatchesWrongTangents) {
  const std::vector<RefMesh> meshes = load_fixture();
  ASSERT_FALSE(meshes.empty());
  for (const RefMesh& m : meshes) {
    const std::vector<vec4> good = anima_tangents(m);
    ASSERT_TRUE(within_bounds(m.name, compare(m, good))) << m.name;
    std::vector<vec4> turned = good;
    for (std::size_t v = 0; v < turned.size(); ++v) {
      const quat q = glm::angleAxis(glm::radians(5.0f), glm::normalize(m.normals[v]));
      turned[v] = vec4(q * vec3(turned[v]), turned[v].w);
    }
    const Stats st = compare(m, turned);
    EXPECT_FALSE(within_bounds(m.name, st)) << m.name;
    EXPECT_GT(st.max_deg, 4.9f) << m.name;
    if (st.split > 0) {
      EXPECT_EQ(st.split_unmatched, st.split_vertices) << m.name;
    }
    std::vector<vec4> flipped = good;
    flipped[m.indices[0]].w = -flipped[m.indices[0]].w;
    EXPECT_FALSE(within_bounds(m.name, compare(m, flipped))) << m.name;
  }
}

}  // namespace
}  // namespace anima
