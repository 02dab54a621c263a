// Mirroring clips: the procedural walk's left foot becomes the right one (mirrored across x), a
// clip mirrored twice is itself, and partners are found by the usual side names.
#include <gtest/gtest.h>

#include "anima/offline/mirror_clip.h"
#include "anima/procedural/humanoid.h"
#include "anima/skeleton/skeleton.h"

namespace anima::offline {
namespace {

std::vector<mat4> pose_at(const Clip& c, const Skeleton& sk, float t) {
  std::vector<Transform> local(sk.joint_count());
  std::vector<mat4> model(sk.joint_count());
  EXPECT_TRUE(clip::sample(c, sk, t, local));
  EXPECT_TRUE(skeleton::local_to_model(sk, local, model));
  return model;
}

TEST(MirrorClip, TheWalksLeftFootBecomesItsRightAndTwiceIsItself) {
  const Skeleton sk = procedural::make_humanoid_skeleton();
  const Clip walk = procedural::make_locomotion_cycle(procedural::Gait::kWalk).value().clip;
  const std::vector<int> partners = mirror_partners(sk);
  EXPECT_EQ(partners[static_cast<std::size_t>(sk.find("foot_l"))], sk.find("foot_r"));
  EXPECT_EQ(partners[static_cast<std::size_t>(sk.find("upper_arm_r"))], sk.find("upper_arm_l"));
  EXPECT_EQ(partners[static_cast<std::size_t>(sk.find("hips"))], sk.find("hips"));
  auto mirrored = mirror_clip(walk, sk, partners);
  ASSERT_TRUE(mirrored) << mirrored.error().message();
  auto twice = mirror_clip(*mirrored, sk, partners);
  ASSERT_TRUE(twice) << twice.error().message();
  float worst_side = 0.0f, worst_twice = 0.0f;
  for (float t : {0.0f, 0.13f, 0.37f, 0.61f, 0.9f}) {
    const float at = t * walk.duration_s;
    const auto a = pose_at(walk, sk, at), b = pose_at(*mirrored, sk, at), c = pose_at(*twice, sk, at);
    for (std::size_t j = 0; j < sk.joint_count(); ++j) {
      const vec3 p = vec3(a[static_cast<std::size_t>(partners[j])][3]);
      worst_side = std::max(worst_side, glm::length(vec3(b[j][3]) - vec3(-p.x, p.y, p.z)));
      worst_twice = std::max(worst_twice, glm::length(vec3(c[j][3]) - vec3(a[j][3])));
    }
  }
  EXPECT_LT(worst_side, 1e-3f);   // every joint where its partner was, mirrored (60 Hz keys: linear between)
  EXPECT_LT(worst_twice, 2e-3f);
  // Bad partners are errors.
  std::vector<int> bad = partners;
  bad[0] = 999;
  EXPECT_FALSE(mirror_clip(walk, sk, bad));
  EXPECT_FALSE(mirror_clip(walk, sk, std::span<const int>(partners.data(), 3)));
}

TEST(MirrorClip, PartnersByTheUsualSideNames) {
  const Skeleton sk = Skeleton::create({"Hips", "LeftUpLeg", "RightUpLeg", "Bip01 L Thigh", "Bip01 R Thigh", "arm.L", "arm.R", "Spine"},
                                       {-1, 0, 0, 0, 0, 0, 0, 0}, std::vector<Transform>(8))
                          .value();
  const std::vector<int> p = mirror_partners(sk);
  EXPECT_EQ(p, (std::vector<int>{0, 2, 1, 4, 3, 6, 5, 7}));
}

}  // namespace
}  // namespace anima::offline
