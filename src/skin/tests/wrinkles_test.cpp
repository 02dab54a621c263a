// Wrinkle region weights from morph weights and joint bends.
#include <gtest/gtest.h>

#include "anima/skin/wrinkles.h"

namespace anima {
namespace {

TEST(Wrinkles, WeightsFromMorphTargetsAndJointBends) {
  Transform root, elbow;
  elbow.translation = {0, 1, 0};
  auto skel = Skeleton::create({"shoulder", "elbow"}, {-1, 0}, {root, elbow});
  ASSERT_TRUE(skel);
  SkinnedMesh mesh;
  mesh.name = "face";
  mesh.morph_targets.resize(2);
  mesh.morph_targets[0].name = "smile";
  mesh.morph_targets[1].name = "frown";
  std::vector<skin::WrinkleDriver> drivers(3);
  drivers[0].kind = skin::WrinkleDriver::Kind::kMorphTarget;
  drivers[0].morph_target = "frown";
  drivers[0].scale = 2.0f;
  drivers[1].kind = skin::WrinkleDriver::Kind::kJointBend;
  drivers[1].joint = 1;
  drivers[1].start_deg = 20.0f;
  drivers[1].full_deg = 110.0f;
  // drivers[2] stays kNone.
  std::vector<Transform> pose(skel->rest_pose().begin(), skel->rest_pose().end());
  pose[1].rotation = glm::angleAxis(glm::radians(65.0f), vec3(1, 0, 0));  // half-way from 20 to 110
  const float morph[2] = {0.9f, 0.3f};
  std::array<float, 4> w{9, 9, 9, 9};
  ASSERT_TRUE(skin::wrinkle_weights(drivers, mesh, morph, *skel, pose, w).has_value());
  EXPECT_NEAR(w[0], 0.6f, 1e-6f);  // 2 x frown 0.3
  EXPECT_NEAR(w[1], 0.5f, 1e-4f);
  EXPECT_EQ(w[2], 0.0f);
  EXPECT_EQ(w[3], 0.0f);
  // Beyond full bend and a saturated morph: clamped to 1; a bend of -65 degrees counts as 65.
  pose[1].rotation = glm::angleAxis(glm::radians(150.0f), vec3(0, 0, 1));
  const float morph2[2] = {0.0f, 0.8f};
  ASSERT_TRUE(skin::wrinkle_weights(drivers, mesh, morph2, *skel, pose, w).has_value());
  EXPECT_EQ(w[0], 1.0f);
  EXPECT_EQ(w[1], 1.0f);
  pose[1].rotation = glm::angleAxis(glm::radians(-65.0f), vec3(1, 0, 0));
  ASSERT_TRUE(skin::wrinkle_weights(drivers, mesh, morph, *skel, pose, w).has_value());
  EXPECT_NEAR(w[1], 0.5f, 1e-4f);
  EXPECT_NEAR(skin::bend_angle_deg(quat(1, 0, 0, 0), glm::angleAxis(glm::radians(30.0f), vec3(0, 1, 0))), 30.0f, 1e-3f);
  // Errors: a missing target, a joint out of range, five drivers.
  drivers[0].morph_target = "sneer";
  auto st = skin::wrinkle_weights(drivers, mesh, morph, *skel, pose, w);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message().find("sneer"), std::string::npos);
  drivers[0].morph_target = "frown";
  drivers[1].joint = 5;
  EXPECT_FALSE(skin::wrinkle_weights(drivers, mesh, morph, *skel, pose, w));
  drivers[1].joint = 1;
  drivers.resize(5);
  EXPECT_FALSE(skin::wrinkle_weights(drivers, mesh, morph, *skel, pose, w));
}

}  // namespace
}  // namespace anima
