// Changing an asset's unit: the procedural humanoid (metres) to centimetres and back. Skinned
// in its rest pose and in a sampled walk frame, every vertex lands 100 times as far from the
// origin; the round trip gives the asset back.
#include <gtest/gtest.h>

#include <vector>

#include "anima/offline/units.h"
#include "anima/procedural/humanoid.h"
#include "anima/skeleton/skeleton.h"

namespace anima::offline {
namespace {

// Linear-blend skinning of every vertex of mesh 0 by the clip's pose at t (the rest pose when
// clip is null), written out by hand so the test does not lean on the code it checks.
std::vector<vec3> skinned(const Asset& a, const Clip* clip, float t) {
  const Skeleton& sk = a.skeleton;
  std::vector<Transform> local(sk.rest_pose().begin(), sk.rest_pose().end());
  if (clip) {
    EXPECT_TRUE(clip::sample(*clip, sk, t, local));
  }
  std::vector<mat4> model(sk.joint_count());
  EXPECT_TRUE(skeleton::local_to_model(sk, local, model));
  const SkinnedMesh& m = a.meshes[0];
  std::vector<vec3> out(m.vertex_count(), vec3(0.0f));
  for (std::size_t v = 0; v < m.vertex_count(); ++v)
    for (std::uint32_t k = 0; k < m.influences_per_vertex; ++k) {
      const std::size_t i = v * m.influences_per_vertex + k;
      const std::size_t j = m.joints[i];
      out[v] += m.weights[i] * vec3(model[j] * m.inverse_bind[j] * vec4(m.positions[v], 1.0f));
    }
  return out;
}

TEST(Units, ScalingKeepsSkinningExactAndRoundTrips) {
  const Asset metres = procedural::make_humanoid().value();
  ASSERT_FALSE(metres.clips.empty());
  Asset cm = metres;
  ASSERT_TRUE(scale_units(cm, 100.0f));
  EXPECT_FLOAT_EQ(cm.unit_m, metres.unit_m / 100.0f);
  ASSERT_TRUE(cm.validate());
  const Clip& walk_m = metres.clips[0];
  const Clip& walk_cm = cm.clips[0];
  for (const Clip* c : {static_cast<const Clip*>(nullptr), &walk_m}) {
    const float t = 0.37f * walk_m.duration_s;
    const std::vector<vec3> a = skinned(metres, c, t);
    const std::vector<vec3> b = skinned(cm, c ? &walk_cm : nullptr, t);
    float worst = 0.0f, size = 0.0f;
    for (std::size_t v = 0; v < a.size(); ++v) {
      worst = std::max(worst, glm::length(b[v] - 100.0f * a[v]));
      size = std::max(size, glm::length(100.0f * a[v]));
    }
    EXPECT_GT(size, 150.0f);  // a 1.8 m figure, in centimetres
    EXPECT_LT(worst, 1e-4f * size) << (c ? "walk" : "rest");
  }
  // Back to metres: what it was.
  Asset back = cm;
  ASSERT_TRUE(to_metres(back));
  EXPECT_NEAR(back.unit_m, 1.0f, 1e-6f);
  for (std::size_t j = 0; j < back.skeleton.joint_count(); ++j)
    EXPECT_NEAR(glm::length(back.skeleton.rest_pose()[j].translation - metres.skeleton.rest_pose()[j].translation), 0.0f, 1e-6f);
  EXPECT_FALSE(scale_units(back, 0.0f));
  EXPECT_FALSE(scale_units(back, std::nanf("")));
}

TEST(Units, TurningAnAssetTurnsItsSkinnedSurface) {
  const Asset a = procedural::make_humanoid().value();
  Asset turned = a;
  const quat r = glm::angleAxis(1.5707963f, vec3(0.0f, 1.0f, 0.0f));  // +z -> +x
  ASSERT_TRUE(rotate_asset(turned, r));
  ASSERT_TRUE(turned.validate());
  for (const Clip* c : {static_cast<const Clip*>(nullptr), &a.clips[0]}) {
    const float t = 0.37f * a.clips[0].duration_s;
    const std::vector<vec3> before = skinned(a, c, t);
    const std::vector<vec3> after = skinned(turned, c ? &turned.clips[0] : nullptr, t);
    float worst = 0.0f;
    for (std::size_t v = 0; v < before.size(); ++v) worst = std::max(worst, glm::length(after[v] - r * before[v]));
    EXPECT_LT(worst, 1e-4f) << (c ? "walk" : "rest");
  }
  EXPECT_FALSE(rotate_asset(turned, quat(std::nanf(""), 0.0f, 0.0f, 0.0f)));
}

}  // namespace
}  // namespace anima::offline
