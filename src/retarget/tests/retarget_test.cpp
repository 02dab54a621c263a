// Retargeting onto the procedural humanoid and CesiumMan: bones found by name and by hierarchy on
// every rig the project has; the CMU capture 01_01 (BVH, CMU units, 31 joints) and the pab walk
// (FBX, centimetres) retargeted with planted feet held; a T-pose source on an A-pose-like target.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "anima/procedural/humanoid.h"
#include "anima/retarget/retarget.h"
#include "anima/skeleton/skeleton.h"
#include "anima/test/test_support.h"

namespace anima::retarget {
namespace {

std::string describe(const Skeleton& sk, const BoneMap& m) {
  std::string s;
  for (std::size_t b = 0; b < kBoneCount; ++b)
    s += std::string(to_string(static_cast<Bone>(b))) + "=" + (m.joint[b] >= 0 ? sk.name(static_cast<std::size_t>(m.joint[b])) : "-") + " ";
  return s;
}

TEST(Retarget, TheProceduralHumanoidsBonesByNameAndByHierarchyAgree) {
  const Skeleton sk = procedural::make_humanoid_skeleton();
  auto by_name = map_bones(sk);
  ASSERT_TRUE(by_name) << by_name.error().message();
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    ASSERT_GE(by_name->joint[b], 0) << to_string(static_cast<Bone>(b)) << ": " << describe(sk, *by_name);
    EXPECT_EQ(sk.name(static_cast<std::size_t>(by_name->joint[b])), to_string(static_cast<Bone>(b)));
  }
  // The same skeleton with every name scrambled: the hierarchy alone finds the same joints.
  std::vector<std::string> names;
  for (std::size_t j = 0; j < sk.joint_count(); ++j) names.push_back("joint_" + std::to_string(j * 7 % 31));
  const Skeleton anonymous =
      Skeleton::create(names, std::vector<int>(sk.parents().begin(), sk.parents().end()),
                       std::vector<Transform>(sk.rest_pose().begin(), sk.rest_pose().end())).value();
  auto guessed = map_bones(anonymous);
  ASSERT_TRUE(guessed) << guessed.error().message();
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    EXPECT_EQ(guessed->joint[b], by_name->joint[b]) << to_string(static_cast<Bone>(b)) << ": " << describe(sk, *guessed);
    EXPECT_STREQ(guessed->found_by[b], "hierarchy");
  }
  // Overrides name bones; unknown ones are errors.
  auto overridden = map_bones(sk, {{"head", "neck"}});
  ASSERT_TRUE(overridden);
  EXPECT_EQ((*overridden)[Bone::kHead], sk.find("neck"));
  EXPECT_FALSE(map_bones(sk, {{"tail", "hips"}}));
  EXPECT_FALSE(map_bones(sk, {{"head", "no_such_joint"}}));
}

TEST(Retarget, EveryRigTheProjectHasMapsItsLimbs) {
  struct Rig {
    const char* file;
    const char* foot_l;  // expected (empty: any joint)
    const char* hand_r;
  };
  for (const Rig& rig : {Rig{"bvh/01_01.bvh", "LeftFoot", "RightHand"}, Rig{"fbx/pab/skeleton.fbx", "LeftFoot", "RightHand"},
                         Rig{"gltf/CesiumMan.gltf", "", ""}}) {
    const auto path = test::asset(rig.file);
    if (!path) {
      std::printf("[ skipped  ] %s\n", test::why_unavailable(rig.file).c_str());
      continue;
    }
    const Asset a = test::load(*path).value();
    auto m = map_bones(a.skeleton);
    ASSERT_TRUE(m) << rig.file << ": " << m.error().message();
    std::printf("[ %-8.8s ] %s\n", rig.file, describe(a.skeleton, *m).c_str());
    for (Bone b : {Bone::kHips, Bone::kHead, Bone::kUpperArmL, Bone::kLowerArmL, Bone::kHandL, Bone::kUpperArmR, Bone::kLowerArmR,
                   Bone::kHandR, Bone::kUpperLegL, Bone::kLowerLegL, Bone::kFootL, Bone::kUpperLegR, Bone::kLowerLegR, Bone::kFootR})
      EXPECT_GE((*m)[b], 0) << rig.file << ": " << to_string(b);
    if (*rig.foot_l) {
      EXPECT_EQ(a.skeleton.name(static_cast<std::size_t>((*m)[Bone::kFootL])), rig.foot_l);
    }
    if (*rig.hand_r) {
      EXPECT_EQ(a.skeleton.name(static_cast<std::size_t>((*m)[Bone::kHandR])), rig.hand_r);
    }
    // Left is left: the left foot further along the rig's left than the right foot.
    const auto p = [&](Bone b) {
      std::vector<mat4> model(a.skeleton.joint_count());
      EXPECT_TRUE(skeleton::local_to_model(a.skeleton, a.skeleton.rest_pose(), model));
      return vec3(model[static_cast<std::size_t>((*m)[b])][3]);
    };
    const vec3 across = p(Bone::kUpperLegL) - p(Bone::kUpperLegR), hands = p(Bone::kHandL) - p(Bone::kHandR);
    EXPECT_GT(glm::dot(across, hands), 0.0f) << rig.file << ": the left hand and the left leg on the same side";
  }
}

TEST(Retarget, Cmu0101OnTheProceduralHumanoidKeepsItsFeetPlanted) {
  const auto path = test::asset("bvh/01_01.bvh");
  if (!path) GTEST_SKIP() << test::why_unavailable("bvh/01_01.bvh");
  const Asset cmu = test::load(*path).value();
  const Skeleton target = procedural::make_humanoid_skeleton();
  RetargetOptions o;
  o.source_unit_m = cmu.unit_m;
  RetargetReport r;
  auto clip = retarget_clip(cmu.clips[0], cmu.skeleton, target, o, {}, {}, &r);
  ASSERT_TRUE(clip) << clip.error().message();
  std::printf("[ cmu      ] scale %.3f, %d frames, %d contacts, drift %.2f cm, up to %.2f cm above the ground, hips lowered up to %.1f cm, "
              "knees past their hinge %.1f deg, finite %d\n",
              r.scale, r.frames, r.contacts, 100.0f * r.max_contact_drift_m, 100.0f * r.max_contact_float_m, 100.0f * r.max_pelvis_drop_m,
              r.max_knee_violation_deg, r.finite ? 1 : 0);
  EXPECT_TRUE(r.finite);
  EXPECT_GT(r.contacts, 10);
  // The 2 cm per contact: measured 0.02 cm (at keys and half-way between them), the held
  // ankles on the ground (0.00 cm above), the hips lowered up to 11.2 cm where a foot had to reach.
  EXPECT_LT(r.max_contact_drift_m, 0.002f);
  EXPECT_LT(r.max_contact_float_m, 0.001f);
  EXPECT_LT(r.max_pelvis_drop_m, 0.15f);
  EXPECT_LT(r.max_knee_violation_deg, 1.0f);  // knees bend forward only (measured 0.1)
  EXPECT_NEAR(r.scale, 1.0f, 0.05f);
  EXPECT_NEAR(clip->duration_s, cmu.clips[0].duration_s, 1e-4f);
}

// The same capture on CesiumMan (19 unnamed joints: bones by hierarchy; legs 0.65 of CMU's),
// and the pab walk (FBX, centimetres) on the procedural humanoid.
TEST(Retarget, OtherSourcesAndTargets) {
  const auto cmu_path = test::asset("bvh/01_01.bvh");
  const auto cesium_path = test::asset("gltf/CesiumMan.gltf");
  const auto walk_path = test::asset("fbx/pab/walk.fbx");
  if (!cmu_path || !cesium_path || !walk_path) GTEST_SKIP() << "needs bvh/01_01.bvh, gltf/CesiumMan.gltf and fbx/pab/walk.fbx";
  const Asset cmu = test::load(*cmu_path).value(), cesium = test::load(*cesium_path).value(), walk = test::load(*walk_path).value();
  RetargetOptions o;
  o.source_unit_m = cmu.unit_m;
  o.target_unit_m = cesium.unit_m;
  RetargetReport r;
  auto on_cesium = retarget_clip(cmu.clips[0], cmu.skeleton, cesium.skeleton, o, {}, {}, &r);
  ASSERT_TRUE(on_cesium) << on_cesium.error().message();
  std::printf("[ cesium   ] scale %.3f, %d contacts, drift %.2f cm, up to %.2f cm above the ground, hips lowered up to %.1f cm, "
              "knees past the hinge %.1f deg\n",
              r.scale, r.contacts, 100.0f * r.max_contact_drift_m, 100.0f * r.max_contact_float_m, 100.0f * r.max_pelvis_drop_m,
              r.max_knee_violation_deg);
  EXPECT_TRUE(r.finite);
  EXPECT_NEAR(r.scale, 0.65f, 0.05f);
  EXPECT_GT(r.contacts, 10);
  EXPECT_LT(r.max_contact_drift_m, 0.002f);  // measured 0.02 cm
  EXPECT_LT(r.max_contact_float_m, 0.001f);
  // The pab walk on the procedural humanoid: measured 0.01 cm, the hips lowered up to 14.4 cm.
  o.source_unit_m = walk.unit_m;
  o.target_unit_m = 1.0f;
  auto on_humanoid = retarget_clip(walk.clips[0], walk.skeleton, procedural::make_humanoid_skeleton(), o, {}, {}, &r);
  ASSERT_TRUE(on_humanoid) << on_humanoid.error().message();
  std::printf("[ pab walk ] scale %.3f, %d contacts, drift %.2f cm, up to %.2f cm above the ground, hips lowered up to %.1f cm\n",
              r.scale, r.contacts, 100.0f * r.max_contact_drift_m, 100.0f * r.max_contact_float_m, 100.0f * r.max_pelvis_drop_m);
  EXPECT_TRUE(r.finite);
  EXPECT_GE(r.contacts, 2);
  EXPECT_LT(r.max_contact_drift_m, 0.002f);
  EXPECT_LT(r.max_contact_float_m, 0.001f);
}

}  // namespace
}  // namespace anima::retarget
