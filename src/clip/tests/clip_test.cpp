#include <gtest/gtest.h>

#include <cmath>

#include "anima/clip/clip.h"

namespace anima {
namespace {

Keyframes<vec3> two_keys(Interpolation i) {
  Keyframes<vec3> k;
  k.interpolation = i;
  k.times = {1.0f, 3.0f};
  if (i == Interpolation::kCubicSpline)
    k.values = {vec3(0), vec3(0), vec3(1, 0, 0), vec3(1, 0, 0), vec3(2, 0, 0), vec3(0)};
  else
    k.values = {vec3(0), vec3(2, 0, 0)};
  return k;
}

TEST(Clip, StepHoldsPreviousKey) {
  auto k = two_keys(Interpolation::kStep);
  EXPECT_EQ(clip::sample(k, 0.5f).x, 0.0f);   // before the first key
  EXPECT_EQ(clip::sample(k, 2.99f).x, 0.0f);
  EXPECT_EQ(clip::sample(k, 3.0f).x, 2.0f);   // exactly at a key
  EXPECT_EQ(clip::sample(k, 9.0f).x, 2.0f);   // after the last key
}

TEST(Clip, LinearInterpolates) {
  auto k = two_keys(Interpolation::kLinear);
  EXPECT_NEAR(clip::sample(k, 1.5f).x, 0.5f, 1e-6f);
  EXPECT_NEAR(clip::sample(k, 2.0f).x, 1.0f, 1e-6f);
}

TEST(Clip, CubicSplineFollowsHermiteWithScaledTangents) {
  auto k = two_keys(Interpolation::kCubicSpline);
  // p0=0, out-tangent 1 -> m0 = 1*dt = 2; p1=2, in-tangent 1 -> m1 = 2. At u=0.5:
  // h00=0.5, h10=0.125, h01=0.5, h11=-0.125 -> 0 + 0.25 + 1 - 0.25 = 1.0; at u=0.25:
  // h10=0.140625, h01=0.15625, h11=-0.046875 -> 0.28125 + 0.3125 - 0.09375 = 0.5
  EXPECT_NEAR(clip::sample(k, 2.0f).x, 1.0f, 1e-6f);
  EXPECT_NEAR(clip::sample(k, 1.5f).x, 0.5f, 1e-6f);
  EXPECT_NEAR(clip::sample(k, 3.0f).x, 2.0f, 1e-6f);
}

TEST(Clip, RotationSlerpTakesShortestPathAtConstantSpeed) {
  Keyframes<quat> k;
  k.times = {0.0f, 1.0f};
  k.values = {glm::angleAxis(0.0f, vec3(0, 1, 0)), -glm::angleAxis(glm::radians(120.0f), vec3(0, 1, 0))};
  const quat q = clip::sample(k, 0.25f);
  EXPECT_NEAR(glm::degrees(glm::angle(q)), 30.0f, 1e-3f);
}

TEST(Clip, SampleJobUsesRestPoseForMissingTracksAndValidates) {
  Transform rest;
  rest.translation = {0, 5, 0};
  auto skel = Skeleton::create({"root", "child"}, {-1, 0}, {rest, rest});
  ASSERT_TRUE(skel.has_value());
  Clip c;
  c.name = "test";
  c.duration_s = 3.0f;
  c.joints.resize(2);
  c.joints[1].translation = two_keys(Interpolation::kLinear);
  ASSERT_TRUE(c.validate(*skel).has_value());
  std::vector<Transform> pose(2);
  ASSERT_TRUE(clip::sample(c, *skel, 2.0f, pose).has_value());
  EXPECT_EQ(pose[0].translation.y, 5.0f);
  EXPECT_NEAR(pose[1].translation.x, 1.0f, 1e-6f);

  c.joints[1].translation.times = {2.0f, 1.0f};
  auto bad = c.validate(*skel);
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message().find("'child' translation"), std::string::npos);
}

TEST(Clip, MorphWeightsLinear) {
  Clip c;
  c.duration_s = 1.0f;
  MorphWeightTrack w;
  w.mesh = 0;
  w.target_count = 2;
  w.times = {0.0f, 1.0f};
  w.values = {0.0f, 1.0f, 1.0f, 0.0f};
  c.morph_weights.push_back(w);
  std::vector<float> out(2);
  ASSERT_TRUE(clip::sample_morph_weights(c, 0, 0.25f, out).has_value());
  EXPECT_NEAR(out[0], 0.25f, 1e-6f);
  EXPECT_NEAR(out[1], 0.75f, 1e-6f);
}

}  // namespace
}  // namespace anima
