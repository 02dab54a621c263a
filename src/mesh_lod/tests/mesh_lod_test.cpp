// Mesh LODs of the procedural humanoid's body and CesiumMan: the triangle share asked for (or
// the error bound first), the surface measured within the bound, fewer vertices to skin, and
// every vertex kept skinned exactly as before.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <tuple>

#include "anima/mesh_lod/mesh_lod.h"
#include "anima/procedural/humanoid.h"
#include "anima/test/test_support.h"

namespace anima::mesh_lod {
namespace {

float extent(const SkinnedMesh& m) {
  vec3 lo(1e30f), hi(-1e30f);
  for (const vec3& p : m.positions) lo = glm::min(lo, p), hi = glm::max(hi, p);
  return glm::length(hi - lo);
}

void check_lods(const Asset& a, const char* label) {
  const SkinnedMesh& full = a.meshes[0];
  const float size = extent(full);
  std::size_t previous_vertices = full.vertex_count(), previous_triangles = full.triangle_count();
  for (float ratio : {0.5f, 0.25f, 0.1f}) {
    LodOptions o;
    o.triangle_ratio = ratio;
    o.max_error = 0.02f;
    auto lod = simplify(full, a.skeleton.joint_count(), o);
    ASSERT_TRUE(lod) << lod.error().message();
    const float deviation = surface_deviation(full, lod->mesh);
    std::printf("[ %-8s ] ratio %.2f: %zu -> %zu triangles (%.3f), %zu -> %zu vertices, error %.2f mm (estimated %.2f), extent %.2f m\n",
                label, ratio, full.triangle_count(), lod->mesh.triangle_count(), lod->triangle_ratio, full.vertex_count(),
                lod->mesh.vertex_count(), 1000.0f * deviation, 1000.0f * lod->error, size);
    // The share asked for down to a quarter; below, the locked seams may stop it first
    // (CesiumMan's UV seams: 0.20 for 0.1 asked), but it still goes further than the level before.
    if (ratio >= 0.25f) {
      EXPECT_LE(lod->triangle_ratio, ratio * 1.05f + 0.01f);
    }
    EXPECT_LT(lod->mesh.triangle_count(), previous_triangles);
    previous_triangles = lod->mesh.triangle_count();
    EXPECT_LT(deviation, 0.02f * size * 1.5f);  // the bound (meshoptimizer's estimate is not exact: measured)
    EXPECT_LT(lod->mesh.vertex_count(), previous_vertices);
    previous_vertices = lod->mesh.vertex_count();
    // Kept vertices are original vertices with their weights: find each among the originals.
    std::map<std::tuple<float, float, float>, std::size_t> where;
    for (std::size_t v = 0; v < full.vertex_count(); ++v) where[{full.positions[v].x, full.positions[v].y, full.positions[v].z}] = v;
    const SkinnedMesh& m = lod->mesh;
    for (std::size_t v = 0; v < m.vertex_count(); ++v) {
      const auto it = where.find({m.positions[v].x, m.positions[v].y, m.positions[v].z});
      ASSERT_NE(it, where.end());
      for (std::uint32_t k = 0; k < m.influences_per_vertex; ++k) {
        const std::size_t a_i = it->second * full.influences_per_vertex + k, b_i = v * m.influences_per_vertex + k;
        if (full.weights[a_i] > 0.0f) {
          EXPECT_EQ(full.joints[a_i], m.joints[b_i]);
        }
        EXPECT_EQ(full.weights[a_i], m.weights[b_i]);
      }
    }
  }
}

TEST(MeshLod, TheProceduralBody) {
  const Asset a = procedural::make_humanoid().value();
  check_lods(a, "humanoid");
}

TEST(MeshLod, CesiumMan) {
  const auto path = test::asset("gltf/CesiumMan.gltf");
  if (!path) GTEST_SKIP() << test::why_unavailable("gltf/CesiumMan.gltf");
  check_lods(test::load(*path).value(), "cesium");
}

TEST(MeshLod, BadOptionsAreErrors) {
  const Asset a = procedural::make_humanoid().value();
  LodOptions o;
  o.triangle_ratio = 0.0f;
  EXPECT_FALSE(simplify(a.meshes[0], a.skeleton.joint_count(), o));
  o.triangle_ratio = 0.5f;
  o.max_error = -1.0f;
  EXPECT_FALSE(simplify(a.meshes[0], a.skeleton.joint_count(), o));
  // Ratio 1: the mesh as it is (no triangle lost).
  o.max_error = 0.0f;
  o.triangle_ratio = 1.0f;
  auto same = simplify(a.meshes[0], a.skeleton.joint_count(), o);
  ASSERT_TRUE(same);
  EXPECT_EQ(same->mesh.triangle_count(), a.meshes[0].triangle_count());
}

}  // namespace
}  // namespace anima::mesh_lod
