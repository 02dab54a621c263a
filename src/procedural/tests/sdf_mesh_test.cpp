// Meshing a distance field and refining part of the mesh, on a sphere whose answer is known:
// closed and consistently wound before and after, vertices on the sphere, and the refined part's
// edges half as long.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "../sdf_mesh.h"

namespace anima::procedural::detail {
namespace {

struct Sphere {
  float radius = 0.0517f;  // off the grid points: exact zeros make triangles whose winding can not be told
  float distance(const vec3& p) const { return glm::length(p) - radius; }
  vec3 gradient(const vec3& p, float) const { return glm::length(p) > 1e-9f ? glm::normalize(p) : vec3(0, 1, 0); }
};

// Directed edges each once, with their reverse once: closed and consistently wound.
std::size_t bad_edges(const std::vector<std::uint32_t>& indices) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3)
    for (std::size_t e = 0; e < 3; ++e) ++directed[{indices[t + e], indices[t + (e + 1) % 3]}];
  std::size_t bad = 0;
  for (const auto& [edge, count] : directed) {
    const auto reverse = directed.find({edge.second, edge.first});
    if (count != 1 || reverse == directed.end() || reverse->second != 1) ++bad;
  }
  return bad;
}

// The mean edge length of the triangles whose centre `pick` selects.
template <class Pick>
float mean_edge(const std::vector<vec3>& p, const std::vector<std::uint32_t>& indices, Pick&& pick) {
  double sum = 0.0;
  int n = 0;
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    const vec3 a = p[indices[t]], b = p[indices[t + 1]], c = p[indices[t + 2]];
    if (!pick((a + b + c) / 3.0f)) continue;
    sum += glm::length(b - a) + glm::length(c - b) + glm::length(a - c);
    n += 3;
  }
  return n > 0 ? float(sum / n) : 0.0f;
}

TEST(SdfMesh, RefiningACapKeepsTheSphereClosedAndHalvesItsEdges) {
  const Sphere sphere;
  const float h = 0.01f;
  std::vector<vec3> p;
  std::vector<std::uint32_t> indices;
  mesh_field(sphere, vec3(-0.06f), vec3(0.06f), h, p, indices);
  ASSERT_GT(indices.size(), 300u);
  ASSERT_EQ(bad_edges(indices), 0u);
  const auto cap = [](const vec3& c) { return c.y > 0.03f; };
  const auto far = [](const vec3& c) { return c.y < -0.01f; };
  const float cap_before = mean_edge(p, indices, cap), far_before = mean_edge(p, indices, far);
  const std::size_t triangles_before = indices.size() / 3, vertices_before = p.size();

  refine(sphere, p, indices, h, cap);
  EXPECT_EQ(bad_edges(indices), 0u);
  EXPECT_GT(indices.size() / 3, triangles_before + 30);
  for (std::size_t v = 0; v < p.size(); ++v) ASSERT_LT(std::abs(sphere.distance(p[v])), 0.02f * h) << v;
  for (std::size_t v = vertices_before; v < p.size(); ++v) EXPECT_GT(p[v].y, 0.02f) << "new vertices only round the cap";
  // Finer on the cap (its middle: the edge of the region is relaxed against coarser triangles),
  // the same elsewhere.
  EXPECT_NEAR(mean_edge(p, indices, [](const vec3& c) { return c.y > 0.04f; }) / cap_before, 0.5f, 0.1f);
  EXPECT_NEAR(mean_edge(p, indices, far) / far_before, 1.0f, 1e-6f);
}

}  // namespace
}  // namespace anima::procedural::detail
