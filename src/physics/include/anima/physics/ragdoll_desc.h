#pragma once
// What a ragdoll is made of, built offline from a skeleton and its skinned meshes: one body per
// humanoid part (humanoid.h), fitted to the skin it carries (the book's OBB fitting), masses from
// volume, and joints with humanoid limits. Plain data: physics_bullet turns it into Bullet
// bodies and constraints; `anima ragdoll FILE --json` prints it.
//
// Bodies: capsules for the limbs (along the bone, cap centres on the joints, the radius holding
// 95% of the vertices) and the head (inside its fitted box), boxes for pelvis, spine, chest,
// hands and feet.
// Each is fitted to the rest-pose skinned vertices whose largest weight is on a joint the body
// carries (its own joint and the descendants without a body of their own; the pelvis also
// carries its ancestors). Its first axis runs along the bone: from the body's joint to the next
// body's joint down the chain (the toes, fingers or head end for end bodies). Without skin
// (motion capture) bodies are sized from the bones alone.
// Joints: hinges for knees and elbows (bending the natural way only), cone-twist for hips,
// shoulders, spine, neck, wrists and ankles; limits are relative to the rest pose.
#include <span>
#include <vector>

#include "anima/core/result.h"
#include "anima/physics/humanoid.h"
#include "anima/physics/shapes.h"
#include "anima/skin/mesh.h"

namespace anima::physics {

struct RagdollOptions {
  float total_mass = 70.0f;  // kg, shared by volume
  PartOverrides overrides;   // see map_humanoid
  // 11 bodies instead of 16 (Bullet's classic ragdoll): no spine, hands or feet; the forearms
  // and shins carry them. Cheaper for crowds of background ragdolls.
  bool simple = false;
};

enum class BodyShape : std::uint8_t { kCapsule, kBox };

struct RagdollBody {
  BodyPart part = BodyPart::kCount;
  int joint = -1;                 // the joint it drives
  BodyShape shape = BodyShape::kBox;
  // Model space at rest. axes[0] runs along the bone (a capsule's axis).
  Obb box;
  float radius = 0.0f;            // capsule: radius, and the distance between the cap centres
  float length = 0.0f;
  float mass = 0.0f;              // kg
  std::size_t vertex_count = 0;   // skin vertices it was fitted to (0: sized from the bones)
  float volume() const;
  // The capsule's segment (model space at rest); for boxes, the box's axis segment.
  Capsule capsule() const;
};

enum class RagdollJointType : std::uint8_t { kHinge, kConeTwist };

struct RagdollJoint {
  RagdollJointType type = RagdollJointType::kConeTwist;
  int parent = -1, child = -1;  // body indices
  vec3 pivot{0.0f};             // model space at rest: the child body's joint
  // Columns: the twist axis (along the child bone), then two swing axes; for hinges the hinge
  // axis is column 2, oriented so that positive angles bend the limb the natural way.
  mat3 frame{1.0f};
  float swing1 = 0.0f, swing2 = 0.0f;  // cone-twist: half angles of the cone about columns 1, 2
  float twist = 0.0f;                  // cone-twist: +- twist about column 0
  float min_angle = 0.0f, max_angle = 0.0f;  // hinge range (radians)
};

struct RagdollDesc {
  HumanoidMap parts;
  std::vector<RagdollBody> bodies;   // pelvis first, parents before children
  std::vector<RagdollJoint> joints;  // one per body but the pelvis
  // For every skeleton joint, the body that carries it (what it follows when the ragdoll drives
  // the skeleton).
  std::vector<int> body_of_joint;
  // For every skeleton joint, the body whose shape was fitted to the skin it dominates (-1: none,
  // a simple ragdoll's hands and feet); the same as body_of_joint for full ragdolls.
  std::vector<int> fit_body_of_joint;
  float total_mass = 0.0f;
};

// Fails when the skeleton is not a humanoid (see map_humanoid), for a non-positive total mass,
// and for meshes that do not belong to the skeleton.
Result<RagdollDesc> build_ragdoll_desc(const Skeleton& skeleton, std::span<const SkinnedMesh> meshes,
                                       const RagdollOptions& options = {});

const char* shape_name(BodyShape shape);             // "capsule", "box"
const char* joint_type_name(RagdollJointType type);  // "hinge", "cone_twist"

}  // namespace anima::physics
