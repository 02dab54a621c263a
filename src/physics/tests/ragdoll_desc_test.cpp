// Ragdoll descriptions on real rigs: bodies where the skin is, masses that add up and rank like
// a body's, joints of the right kinds at the right places.
#include <gtest/gtest.h>

#include <cstdio>

#include "anima/core/test_support.h"
#include "anima/io/io.h"
#include "anima/physics/ragdoll_desc.h"
#include "anima/procedural/humanoid.h"

namespace {

using namespace anima;
using namespace anima::physics;

vec3 model_position(const Skeleton& s, int joint) {
  std::vector<mat4> model(s.joint_count());
  EXPECT_TRUE(skeleton::local_to_model(s, s.rest_pose(), model).has_value());
  return vec3(model[std::size_t(joint)][3]);
}

[[maybe_unused]] void dump(const RagdollDesc& d, const Skeleton& s) {
  for (const RagdollBody& b : d.bodies)
    std::printf("%-12s %-14s %-7s he %.3f %.3f %.3f r %.3f l %.3f m %.2f v %zu\n", body_part_name(b.part), s.name(std::size_t(b.joint)).c_str(),
                shape_name(b.shape), b.box.half_extents.x, b.box.half_extents.y, b.box.half_extents.z, b.radius, b.length, b.mass, b.vertex_count);
}

// Checks that hold for any humanoid: masses add up and rank, each skinned body holds most of its
// vertices, joints sit at the child's joint with orthonormal frames, hinges bend the natural way.
void check(const RagdollDesc& d, const Skeleton& s, std::span<const SkinnedMesh> meshes, const std::string& rig) {
  ASSERT_EQ(d.joints.size() + 1, d.bodies.size()) << rig;
  float total = 0.0f;
  for (const RagdollBody& b : d.bodies) {
    EXPECT_GT(b.mass, 0.0f) << rig << " " << body_part_name(b.part);
    total += b.mass;
  }
  EXPECT_NEAR(total, 70.0f, 1e-3f) << rig;
  auto mass = [&](BodyPart p) {
    for (const RagdollBody& b : d.bodies)
      if (b.part == p) return b.mass;
    return 0.0f;
  };
  for (const auto& [upper, lower] : {std::pair{BodyPart::kUpperLegL, BodyPart::kLowerLegL}, std::pair{BodyPart::kUpperLegR, BodyPart::kLowerLegR},
                                      std::pair{BodyPart::kUpperArmL, BodyPart::kLowerArmL}, std::pair{BodyPart::kUpperArmR, BodyPart::kLowerArmR}})
    EXPECT_GT(mass(upper), mass(lower)) << rig << " " << body_part_name(upper);
  // The torso outweighs the head and each thigh (not "half the body": CesiumMan's cartoon head
  // takes a fifth of the volume).
  const float torso = mass(BodyPart::kPelvis) + mass(BodyPart::kSpine) + mass(BodyPart::kChest);
  EXPECT_GT(torso, mass(BodyPart::kHead)) << rig;
  EXPECT_GT(torso, mass(BodyPart::kUpperLegL)) << rig;
  // Skinned bodies, each against the vertices it was fitted to (those whose largest weight is on
  // a joint it carries): boxes hold all of them, limb capsules at least 80% (95% by construction,
  // less where a vertex's dominant joint is the body's own but it lies past the joint), and the
  // head's capsule, inscribed in the head's box, at least a quarter (CesiumMan's head is boxy).
  bool skinned = false;
  for (const RagdollBody& b : d.bodies) skinned |= b.vertex_count > 0;
  if (skinned) {
    std::vector<mat4> model(s.joint_count());
    ASSERT_TRUE(skeleton::local_to_model(s, s.rest_pose(), model).has_value());
    std::vector<std::size_t> in(d.bodies.size()), all(d.bodies.size());
    const float slack = 1e-4f * glm::length(d.bodies[0].box.half_extents);
    for (const SkinnedMesh& m : meshes)
      for (std::size_t v = 0; v < m.vertex_count(); ++v) {
        vec4 p(0.0f);
        float best = -1.0f;
        int dominant = 0;
        for (std::uint32_t k = 0; k < m.influences_per_vertex; ++k) {
          const std::size_t i = v * m.influences_per_vertex + k;
          p += model[m.joints[i]] * m.inverse_bind[m.joints[i]] * vec4(m.positions[v], 1.0f) * m.weights[i];
          if (m.weights[i] > best) best = m.weights[i], dominant = m.joints[i];
        }
        if (best <= 0.0f || d.fit_body_of_joint[std::size_t(dominant)] < 0) continue;
        const auto bi = std::size_t(d.fit_body_of_joint[std::size_t(dominant)]);
        const RagdollBody& b = d.bodies[bi];
        ++all[bi];
        if (b.shape == BodyShape::kBox) {
          Obb grown = b.box;
          grown.half_extents += vec3(slack);
          in[bi] += grown.contains(vec3(p));
        } else {
          const Capsule c = b.capsule();
          in[bi] += glm::distance(vec3(p), c.a + (c.b - c.a) * closest_on_segment(c.a, c.b, vec3(p))) <= c.radius + slack;
        }
      }
    for (std::size_t bi = 0; bi < d.bodies.size(); ++bi) {
      const RagdollBody& b = d.bodies[bi];
      EXPECT_EQ(all[bi], b.vertex_count) << rig << " " << body_part_name(b.part);
      if (b.vertex_count == 0) continue;
      const float held = float(in[bi]) / float(all[bi]);
      if (b.shape == BodyShape::kBox) {
        EXPECT_EQ(in[bi], all[bi]) << rig << " " << body_part_name(b.part);
      } else if (b.part == BodyPart::kHead) {
        EXPECT_GT(held, 0.25f) << rig << " head";
      } else {
        EXPECT_GT(held, 0.8f) << rig << " " << body_part_name(b.part) << ": " << in[bi] << " of " << all[bi];
      }
    }
  }
  const vec3 forward = d.parts.forward;
  for (const RagdollJoint& j : d.joints) {
    const RagdollBody& child = d.bodies[std::size_t(j.child)];
    const RagdollBody& parent = d.bodies[std::size_t(j.parent)];
    // The parent body's joint is an ancestor of the child's.
    int a = s.parent(std::size_t(child.joint));
    while (a >= 0 && a != parent.joint) a = s.parent(std::size_t(a));
    EXPECT_EQ(a, parent.joint) << rig << " " << body_part_name(child.part);
    EXPECT_LT(glm::distance(j.pivot, vec3(model_position(s, child.joint))), 1e-4f * glm::length(d.bodies[0].box.half_extents) + 1e-6f);
    EXPECT_NEAR(glm::determinant(j.frame), 1.0f, 1e-4f);
    EXPECT_NEAR(glm::dot(j.frame[0], j.frame[1]), 0.0f, 1e-4f);
    const bool hinge = j.type == RagdollJointType::kHinge;
    const bool knee = child.part == BodyPart::kLowerLegL || child.part == BodyPart::kLowerLegR;
    const bool elbow = child.part == BodyPart::kLowerArmL || child.part == BodyPart::kLowerArmR;
    EXPECT_EQ(hinge, knee || elbow) << rig << " " << body_part_name(child.part);
    if (hinge) {
      // Bending by the positive limit's direction: shins go back, forearms forward.
      const vec3 bent = glm::angleAxis(0.5f, j.frame[2]) * j.frame[0];
      EXPECT_LT(glm::dot(bent - j.frame[0], forward) * (knee ? 1.0f : -1.0f), 0.0f) << rig << " " << body_part_name(child.part);
      EXPECT_GT(j.max_angle, 2.0f);
      EXPECT_EQ(j.min_angle, 0.0f);
    } else {
      EXPECT_GT(j.swing1, 0.0f);
      EXPECT_GT(j.twist, 0.0f);
    }
  }
}

TEST(RagdollDesc, ProceduralCharacter) {
  auto asset = procedural::make_humanoid();
  ASSERT_TRUE(asset.has_value());
  auto d = build_ragdoll_desc(asset->skeleton, asset->meshes);
  ASSERT_TRUE(d.has_value()) << d.error().message();
  ASSERT_EQ(d->bodies.size(), 16u);
  check(*d, asset->skeleton, asset->meshes, "procedural");
  // The generated body is symmetric in shape, but not in how its vertices are assigned to joints
  // (451 vs 346 on the upper arms): left and right bodies weigh the same within 10%.
  for (std::size_t i = std::size_t(BodyPart::kUpperArmL); i <= std::size_t(BodyPart::kHandL); ++i)
    EXPECT_NEAR(d->bodies[i].mass, d->bodies[i + 3].mass, 0.1f * d->bodies[i].mass) << body_part_name(d->bodies[i].part);
  for (std::size_t i = std::size_t(BodyPart::kUpperLegL); i <= std::size_t(BodyPart::kFootL); ++i)
    EXPECT_NEAR(d->bodies[i].mass, d->bodies[i + 3].mass, 0.1f * d->bodies[i].mass) << body_part_name(d->bodies[i].part);
  // Sizes a 1.8 m person has: thigh capsule radius 5-11 cm, hip to knee 35-55 cm.
  const RagdollBody& thigh = d->bodies[std::size_t(BodyPart::kUpperLegL)];
  EXPECT_GT(thigh.radius, 0.05f);
  EXPECT_LT(thigh.radius, 0.11f);
  EXPECT_GT(thigh.length, 0.35f);
  EXPECT_LT(thigh.length, 0.55f);
  // Every joint is carried by a body; the fingers by the hand.
  EXPECT_EQ(d->body_of_joint[std::size_t(asset->skeleton.find("fingers_l"))], int(BodyPart::kHandL));
  EXPECT_EQ(d->body_of_joint[std::size_t(asset->skeleton.find("root"))], 0);
  // A total mass is shared out; a bad one is an error.
  RagdollOptions heavy;
  heavy.total_mass = 140.0f;
  auto h = build_ragdoll_desc(asset->skeleton, asset->meshes, heavy);
  ASSERT_TRUE(h.has_value());
  EXPECT_NEAR(h->bodies[0].mass, 2.0f * d->bodies[0].mass, 1e-3f);
  heavy.total_mass = 0.0f;
  EXPECT_FALSE(build_ragdoll_desc(asset->skeleton, asset->meshes, heavy).has_value());
}

TEST(RagdollDesc, SimpleRagdollsHaveElevenBodiesFittedLikeTheFullOnes) {
  auto asset = procedural::make_humanoid();
  ASSERT_TRUE(asset.has_value());
  RagdollOptions o;
  o.simple = true;
  auto simple = build_ragdoll_desc(asset->skeleton, asset->meshes, o);
  auto full = build_ragdoll_desc(asset->skeleton, asset->meshes);
  ASSERT_TRUE(simple.has_value() && full.has_value());
  ASSERT_EQ(simple->bodies.size(), 11u);
  EXPECT_EQ(simple->joints.size(), 10u);
  check(*simple, asset->skeleton, asset->meshes, "simple");
  // The shins and forearms carry the feet and hands but are fitted to their own skin: the same
  // capsules as in the full ragdoll (not fattened by a foot).
  auto body = [](const RagdollDesc& d, BodyPart p) -> const RagdollBody& {
    for (const RagdollBody& b : d.bodies)
      if (b.part == p) return b;
    return d.bodies[0];
  };
  for (BodyPart p : {BodyPart::kLowerLegL, BodyPart::kLowerArmR}) {
    EXPECT_FLOAT_EQ(body(*simple, p).radius, body(*full, p).radius) << body_part_name(p);
    EXPECT_FLOAT_EQ(body(*simple, p).length, body(*full, p).length) << body_part_name(p);
  }
  // The feet's joints follow the shins; their skin fitted no body.
  EXPECT_EQ(simple->fit_body_of_joint[std::size_t(asset->skeleton.find("foot_l"))], -1);
  EXPECT_EQ(simple->bodies[std::size_t(simple->body_of_joint[std::size_t(asset->skeleton.find("foot_l"))])].part, BodyPart::kLowerLegL);
}

TEST(RagdollDesc, ImportedRigs) {
  for (const char* f : {"gltf/CesiumMan.gltf", "fbx/pab/skeleton.fbx", "bvh/01_01.bvh"}) {
    auto p = test::asset(f);
    if (!p) GTEST_SKIP() << "sample asset '" << f << "' not found (set ANIMA_ASSETS_DIR to ../shared/assets)";
    auto a = io::load(*p);
    ASSERT_TRUE(a.has_value()) << a.error().message();
    auto d = build_ragdoll_desc(a->skeleton, a->meshes);
    ASSERT_TRUE(d.has_value()) << f << ": " << d.error().message();
    EXPECT_EQ(d->bodies.size(), 16u) << f;
    check(*d, a->skeleton, a->meshes, f);
    if (a->meshes.empty()) {
      for (const RagdollBody& b : d->bodies) EXPECT_EQ(b.vertex_count, 0u);  // sized from the bones
    }
  }
}

TEST(RagdollDesc, NotAHumanoidIsAnError) {
  auto chain = Skeleton::create({"a", "b", "c"}, {-1, 0, 1}, {Transform{}, Transform{vec3(0, 1, 0)}, Transform{vec3(0, 1, 0)}});
  ASSERT_TRUE(chain.has_value());
  auto d = build_ragdoll_desc(*chain, {});
  ASSERT_FALSE(d.has_value());
  EXPECT_NE(d.error().message().find("ragdoll: not a humanoid skeleton"), std::string::npos);
}

}  // namespace
