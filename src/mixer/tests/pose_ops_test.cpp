#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "anima/mixer/pose_ops.h"
#include "anima/procedural/humanoid.h"

namespace anima {
namespace {

constexpr float kPi = std::numbers::pi_v<float>;

quat axis_angle(float deg, vec3 axis) { return glm::angleAxis(glm::radians(deg), glm::normalize(axis)); }

Transform tr(vec3 t, quat r, vec3 s = vec3(1.0f)) {
  Transform x;
  x.translation = t;
  x.rotation = r;
  x.scale = s;
  return x;
}

float quat_angle_deg(const quat& a, const quat& b) {
  const float d = std::min(1.0f, std::abs(glm::dot(glm::normalize(a), glm::normalize(b))));
  return glm::degrees(2.0f * std::acos(d));
}

TEST(PoseOps, BlendTakesShortestArcAndWeightsTranslationAndScale) {
  std::vector<Transform> a = {tr(vec3(0, 0, 0), quat(1, 0, 0, 0), vec3(1.0f))};
  // 90 degrees about y, stored as the negated quaternion: a naive sum would cancel towards 0.
  std::vector<Transform> b = {tr(vec3(4, 0, 0), -axis_angle(90, vec3(0, 1, 0)), vec3(3.0f))};
  std::vector<Transform> rest = {Transform{}};
  std::vector<Transform> out(1);
  std::vector<mixer::BlendInput> in = {{a, 0.25f, {}}, {b, 0.75f, {}}};
  ASSERT_TRUE(mixer::blend(in, rest, out).has_value());
  EXPECT_NEAR(out[0].translation.x, 3.0f, 1e-6f);
  EXPECT_NEAR(out[0].scale.y, 2.5f, 1e-6f);
  // normalize(0.25 * id + 0.75 * q90): angle 2 * atan2(0.75 sin45, 0.25 + 0.75 cos45).
  const float s45 = std::sin(kPi / 4), c45 = std::cos(kPi / 4);
  const float expected = glm::degrees(2.0f * std::atan2(0.75f * s45, 0.25f + 0.75f * c45));
  EXPECT_NEAR(quat_angle_deg(out[0].rotation, quat(1, 0, 0, 0)), expected, 1e-3f);
  EXPECT_NEAR(glm::length(glm::vec4(out[0].rotation.x, out[0].rotation.y, out[0].rotation.z, out[0].rotation.w)),
              1.0f, 1e-6f);
}

TEST(PoseOps, MissingWeightIsFilledByTheFillPoseAndUnanimatedJointsHoldIt) {
  std::vector<Transform> p = {tr(vec3(10, 0, 0), quat(1, 0, 0, 0)), tr(vec3(5, 5, 5), axis_angle(40, vec3(1, 0, 0)))};
  std::vector<Transform> rest = {tr(vec3(0, 2, 0), quat(1, 0, 0, 0)), tr(vec3(0.1f, 0.2f, 0.3f), axis_angle(7, vec3(0, 0, 1)))};
  std::vector<float> mask = {1.0f, 0.0f};
  std::vector<Transform> out(2);
  std::vector<mixer::BlendInput> in = {{p, 0.4f, mask}};
  ASSERT_TRUE(mixer::blend(in, rest, out).has_value());
  EXPECT_NEAR(out[0].translation.x, 4.0f, 1e-6f);  // 0.4 * 10 + 0.6 * 0
  EXPECT_NEAR(out[0].translation.y, 1.2f, 1e-6f);  // 0.4 * 0 + 0.6 * 2
  EXPECT_TRUE(out[1] == rest[1]);                  // weight 0 there: the rest pose, bit for bit
}

TEST(PoseOps, BlendRejectsMismatchedSpansAndNonFiniteWeights) {
  std::vector<Transform> a(3), rest(2), out(2);
  std::vector<mixer::BlendInput> in = {{a, 1.0f, {}}};
  EXPECT_FALSE(mixer::blend(in, rest, out).has_value());
  std::vector<Transform> b(2);
  in = {{b, std::nanf(""), {}}};
  const Status s = mixer::blend(in, rest, out);
  ASSERT_FALSE(s.has_value());
  EXPECT_NE(s.error().message().find("non-finite"), std::string::npos);
}

TEST(PoseOps, MaskedLayerCopiesBaseWhereMaskIsZero) {
  std::vector<Transform> base = {tr(vec3(1, 2, 3), axis_angle(33, vec3(1, 1, 0))), tr(vec3(0.3f), axis_angle(-12, vec3(0, 1, 1)))};
  std::vector<Transform> layer = {tr(vec3(-1), axis_angle(80, vec3(0, 0, 1))), tr(vec3(9), axis_angle(50, vec3(1, 0, 0)))};
  std::vector<float> mask = {0.0f, 0.5f};
  std::vector<Transform> out(2);
  ASSERT_TRUE(mixer::blend_layer(base, layer, 1.0f, mask, out).has_value());
  EXPECT_TRUE(out[0] == base[0]);
  EXPECT_NEAR(out[1].translation.x, 0.5f * (0.3f + 9.0f), 1e-6f);
  ASSERT_TRUE(mixer::blend_layer(base, layer, 2.0f, mask, out).has_value());  // clamped to 1
  EXPECT_TRUE(out[1] == layer[1]);
}

TEST(PoseOps, AdditiveOfTheReferencePoseIsTheIdentity) {
  std::vector<Transform> ref, base;
  for (int j = 0; j < 8; ++j) {
    ref.push_back(tr(vec3(0.1f * j, -0.3f, 0.7f), axis_angle(11.0f * j + 5, vec3(1, 0.3f * j, -0.5f)), vec3(1.0f + 0.1f * j)));
    base.push_back(tr(vec3(-0.2f, 0.05f * j, 1.0f), axis_angle(-17.0f * j, vec3(0.2f, 1, 0.1f * j)), vec3(0.9f)));
  }
  std::vector<Transform> delta(8), out(8);
  ASSERT_TRUE(mixer::additive_delta(ref, ref, delta).has_value());
  for (float w : {0.3f, 1.0f, 2.5f}) {
    ASSERT_TRUE(mixer::apply_additive(base, delta, w, {}, out).has_value());
    for (int j = 0; j < 8; ++j) {
      EXPECT_LT(glm::length(out[j].translation - base[j].translation), 1e-6f);
      EXPECT_LT(glm::length(out[j].scale - base[j].scale), 1e-6f);
      EXPECT_LT(quat_angle_deg(out[j].rotation, base[j].rotation), 1e-3f) << "joint " << j << " w " << w;
    }
  }
}

TEST(PoseOps, AdditiveAppliesTheDeltaScaledByWeight) {
  const quat r0 = axis_angle(20, vec3(0, 1, 0));
  std::vector<Transform> ref = {tr(vec3(1, 0, 0), r0, vec3(2.0f))};
  std::vector<Transform> pose = {tr(vec3(1, 0.5f, 0), r0 * axis_angle(30, vec3(1, 0, 0)), vec3(3.0f))};
  std::vector<Transform> base = {tr(vec3(0, 1, 0), axis_angle(45, vec3(0, 0, 1)), vec3(1.0f))};
  std::vector<Transform> delta(1), out(1);
  ASSERT_TRUE(mixer::additive_delta(pose, ref, delta).has_value());
  ASSERT_TRUE(mixer::apply_additive(base, delta, 0.5f, {}, out).has_value());
  EXPECT_NEAR(out[0].translation.y, 1.25f, 1e-6f);
  EXPECT_NEAR(out[0].scale.x, 1.25f, 1e-6f);  // mix(1, 1.5, 0.5)
  // Half of a 30-degree rotation, nlerp'd: angle 2 atan(0.5 sin15 / (0.5 + 0.5 cos15)) = 15 deg.
  const quat expected = base[0].rotation * axis_angle(15, vec3(1, 0, 0));
  EXPECT_LT(quat_angle_deg(out[0].rotation, expected), 1e-3f);
  ASSERT_TRUE(mixer::apply_additive(base, delta, 2.0f, {}, out).has_value());
  EXPECT_LT(quat_angle_deg(out[0].rotation, base[0].rotation * axis_angle(60, vec3(1, 0, 0))), 1e-3f);
}

TEST(PoseOps, SubtreeMaskSelectsTheUpperBodyOfTheHumanoid) {
  const Skeleton sk = procedural::make_humanoid_skeleton();
  auto mask = mixer::joint_subtree_mask(sk, "spine");
  ASSERT_TRUE(mask.has_value()) << mask.error().message();
  for (const char* in : {"spine", "chest", "neck", "head", "hand_l", "fingers_r", "upper_arm_l"})
    EXPECT_EQ((*mask)[static_cast<std::size_t>(sk.find(in))], 1.0f) << in;
  for (const char* out : {"root", "hips", "upper_leg_l", "lower_leg_r", "foot_l", "toe_r"})
    EXPECT_EQ((*mask)[static_cast<std::size_t>(sk.find(out))], 0.0f) << out;
  auto bad = mixer::joint_subtree_mask(sk, "tail");
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message().find("tail"), std::string::npos);
}

TEST(PoseOps, YawDecomposition) {
  const quat swing = axis_angle(20, vec3(1, 0, 0));
  const quat q = axis_angle(40, vec3(0, 1, 0)) * swing;
  EXPECT_NEAR(glm::degrees(mixer::yaw_of(q)), 40.0f, 1e-3f);
  EXPECT_LT(quat_angle_deg(mixer::remove_yaw(q), swing), 1e-3f);
  EXPECT_NEAR(glm::degrees(mixer::yaw_of(axis_angle(-170, vec3(0, 1, 0)))), -170.0f, 1e-3f);
}

}  // namespace
}  // namespace anima
