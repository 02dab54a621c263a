#pragma once
// Inverse kinematics on a pose: look-at / aim (spread over a chain, eyes), the analytic two-bone
// solve, and CCD and FABRIK on chains with joint limits. The book's chapter 11, and what games
// use on top of it.
//
// Every solver is a job over caller-owned spans: the pose's local transforms (the solver changes
// rotations, and translations when a two-bone solve stretches) and its model transforms, which
// it keeps consistent for every joint it changed and all their descendants. Run IK after
// blending (on the mixer's locals + skeleton::local_to_model); the `weight` of each request fades
// it in and out. Targets, poles and positions are in model space (the space of `model`, i.e.
// after `root`). No allocation; a solve touches only the joints it needs. Thread-safe for
// different poses.
//
// Model transforms may carry a uniform scale (a centimetre rig under a 0.01 root); rotations are
// composed as if every scale were uniform, which is what skeletons from the importers have.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/skeleton/skeleton.h"

namespace anima::ik {

// The pose a solver reads and writes.
struct Pose {
  const Skeleton* skeleton = nullptr;
  std::span<Transform> local;  // skeleton.joint_count() elements
  std::span<mat4> model;       // skeleton.joint_count() elements, == local_to_model(local, root)
  mat4 root{1.0f};             // the roots' parent transform
};

// ---------------------------------------------------------------------------------------------
// Joint limits, on the joint's local rotation relative to a reference (the skeleton's rest
// rotation of the joint unless `reference` is set): local = reference * relative.
struct JointLimit {
  enum class Kind : std::uint8_t {
    kNone,       // free
    kHinge,      // relative = rotation about `axis` by an angle in [min_angle, max_angle]
    kConeTwist,  // relative = swing * twist: the swing moves `axis` by at most `cone` radians,
                 // the twist about `axis` lies in [min_angle, max_angle]
  };
  Kind kind = Kind::kNone;
  vec3 axis{1.0f, 0.0f, 0.0f};  // unit, in the joint's reference frame
  float min_angle = -3.14159265f;
  float max_angle = 3.14159265f;
  float cone = 3.14159265f;
  bool has_reference = false;
  quat reference{1.0f, 0.0f, 0.0f, 0.0f};

  static JointLimit hinge(vec3 axis, float min_angle, float max_angle);
  static JointLimit cone_twist(vec3 axis, float cone, float min_twist, float max_twist);
};

// The limited local rotation (a no-op for kNone). `rest` is the reference when the limit has none.
quat apply_limit(const JointLimit& limit, const quat& local, const quat& rest);

// How far `local` is outside the limit, in radians (0 inside): the largest of the hinge's swing
// off its axis and its angle past the range, or the cone's excess and the twist's.
float limit_violation(const JointLimit& limit, const quat& local, const quat& rest);

// ---------------------------------------------------------------------------------------------
// Two-bone IK (arm: shoulder, elbow, wrist; leg: hip, knee, ankle), exact and analytic. `mid` is
// a descendant of `root` and `tip` of `mid` (twist joints in between are carried along).
struct TwoBoneRequest {
  int root = -1, mid = -1, tip = -1;
  vec3 target{0.0f};
  // The knee / elbow bends toward this model-space point (the limb's plane is root, target, pole).
  vec3 pole{0.0f, 0.0f, 1.0f};
  // Hinge of the mid joint in its own local frame; zero: the current bend plane's normal (the
  // pole's plane when the limb is straight).
  vec3 mid_axis{0.0f};
  // Soft extension: from (1 - soften) x full reach on, the reach approaches full extension
  // exponentially instead of snapping straight (0 = off; 0.02-0.1 typical).
  float soften = 0.0f;
  // Stretch: the bones may lengthen by up to this factor so that the tip reaches (1 = off).
  float max_stretch = 1.0f;
  float weight = 1.0f;
};
struct TwoBoneResult {
  bool reached = false;   // the tip is within 1e-4 x the limb's length of the target
  float distance = 0.0f;  // tip to target after the solve (model units)
  float stretch = 1.0f;   // the bone scale applied
};
Result<TwoBoneResult> solve_two_bone(Pose& pose, const TwoBoneRequest& request);

// ---------------------------------------------------------------------------------------------
// Look-at / aim: the last joint of `chain` turns its `aim_axis` toward the target; earlier joints
// (spine -> neck -> head) take `share`s of the turn (shares are normalized; the last joint
// finishes it, so the aim is exact whatever the shares). Yaw and pitch are measured in the last
// joint's input frame (aim axis = forward, up axis = up) and clamped to the limits: outside them
// the aim lands exactly on the limit.
inline constexpr std::size_t kMaxAimJoints = 8;
struct AimJoint {
  int joint = -1;
  float share = 1.0f;
};
struct AimRequest {
  std::span<const AimJoint> chain;  // ancestors first, the aiming joint last (1..kMaxAimJoints)
  vec3 target{0.0f};
  vec3 aim_axis{0.0f, 0.0f, 1.0f};  // in the aiming joint's local frame
  vec3 up_axis{0.0f, 1.0f, 0.0f};   // in the aiming joint's local frame (not parallel to aim_axis)
  // Aim origin in the aiming joint's local frame (eyes, muzzle). Turning the joint moves it, so
  // the solve iterates (up to 16 steps); a target closer than about the offset's length may not
  // be reachable by any turn: check the result's error.
  vec3 offset{0.0f};
  float min_yaw = -3.14159265f, max_yaw = 3.14159265f;  // radians; + turns toward cross(up, aim)
  float min_pitch = -1.57079633f, max_pitch = 1.57079633f;  // radians; + turns toward up
  float weight = 1.0f;
};
struct AimResult {
  bool clamped = false;   // the target was outside the limits
  float yaw = 0.0f;       // the applied yaw and pitch (radians, in the input frame)
  float pitch = 0.0f;
  float error = 0.0f;     // angle between the final aim and the (clamped) goal, radians
};
Result<AimResult> solve_aim(Pose& pose, const AimRequest& request);

// Both eyes converge on the target: each eye joint aims its own axis from its own position (with
// the request's axes, offset and limits; its chain is ignored).
struct EyesResult {
  AimResult left, right;
};
Result<EyesResult> solve_eyes(Pose& pose, int left_eye, int right_eye, const AimRequest& request);

// ---------------------------------------------------------------------------------------------
// Chains of any length for CCD and FABRIK: `joints` root first, each the parent of the next.
inline constexpr std::size_t kMaxChainJoints = 64;
struct ChainRequest {
  std::span<const int> joints;
  vec3 target{0.0f};
  vec3 tip_offset{0.0f};  // end effector in the tip joint's local frame (zero: the tip itself)
  std::span<const JointLimit> limits;  // empty, or one per chain joint
  // CCD needs 50-600 iterations for 0.1 mm on nearly stretched long chains; warm-started from
  // the last frame far fewer (see docs/IK.md).
  int max_iterations = 64;
  float tolerance = 1e-4f;  // model units
  float weight = 1.0f;
};
struct ChainResult {
  bool reached = false;  // within tolerance
  float distance = 0.0f;
  int iterations = 0;
};
// Cyclic coordinate descent: tip to root, each joint turns the effector toward the target.
Result<ChainResult> solve_ccd(Pose& pose, const ChainRequest& request);
// Forward and backward reaching on positions, then back to rotations joint by joint (limits
// applied there).
Result<ChainResult> solve_fabrik(Pose& pose, const ChainRequest& request);

// ---------------------------------------------------------------------------------------------
// Helpers the solvers share, public for tools and tests.
// The shortest rotation taking unit vector a to unit vector b (any half turn for opposites).
quat rotation_between(const vec3& a, const vec3& b);
// Rotation part of a model matrix with uniform scale.
quat rotation_of(const mat4& m);
// Recomputes model[j] for `first` and every descendant of it.
void update_subtree(Pose& pose, int first);

}  // namespace anima::ik
