#pragma once
// Foot locking: a foot the animation puts down stays where it landed in the world while it is
// down, held there by two-bone IK on its leg, whatever the body does above it (a blend between
// strides, a stop blending to idle, a turn, the capsule pushed by the world). A rolling foot is
// held at the point that is down: the heel (the ankle) from touch-down, then the toe once the
// animation lifts the heel, so the toe stays put through the roll. It lets go when the animation
// lifts the toe too, blending back to the animation over `release_s`; or when holding it would
// take the foot too far from its animation (the body turned or moved on over a planted foot:
// a start from standing, a stop, a turn in place), and then the foot steps: it lifts and is
// carried along an arc to where the animation has it, so it never slides over the ground. A held
// foot keeps the heading it landed with while the body turns over it (the leg twists, up to
// max_twist, then it steps); otherwise the foot keeps its animated orientation.

#include <array>

#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/ik/ground.h"
#include "anima/ik/ik.h"

namespace anima::character {

struct FootLockLeg {
  int hip = -1, knee = -1, ankle = -1, toe = -1;
  float planted_height = 0.0f;      // the ankle above the ground when the foot is flat (rest pose)
  float toe_planted_height = 0.0f;  // the toe (ball) joint's
};

struct FootLockSettings {
  bool enabled = true;
  float engage_height = 0.01f;   // a point of the animated foot within this of its planted height is down
  float release_height = 0.015f;  // ... and above this it is up again (soon: a held toe the animation
                                  // lifts would stretch the leg)
  float max_drift = 0.45f;       // steps when the animation is this far (horizontally) away
  float max_twist_rad = 0.785398f;  // ... or the body has turned this far over the held foot (45 degrees)
  float release_s = 0.15f;       // blend back to the animation
  float step_s = 0.25f;          // a step to the animation: how long ...
  float step_height = 0.06f;     // ... and how high the ankle lifts at its middle
};

struct FootLockState {
  enum class Hold : unsigned char { kFree, kHeel, kToe };
  Hold hold = Hold::kFree;
  vec3 heel{0.0f}, toe{0.0f};  // where the held point is
  vec3 target{0.0f};           // the ankle's target (kept while the release blends)
  float weight = 0.0f;         // 1 while held, falling to 0 over release_s after (step_s in a step)
  bool stepping = false;       // released by drift: the blend back is a step (step_s long)
  float lift = 0.0f;           // how high the ankle is carried on the way back (m, at the middle)
  float yaw = 0.0f;            // the held foot's heading (world yaw of ankle to toe), kept while held
  float twist = 0.0f;          // held heading minus the animation's (radians; faded with the release)
};

// One frame on a world-space pose (pose.model == local_to_model(local, pose.root)). `forward`:
// where the knees point (the character's facing). `ground` null: the plane y = 0. Changes the
// legs' local rotations and model transforms. No allocation.
Status lock_feet(ik::Pose& pose, const std::array<FootLockLeg, 2>& legs, const ik::Ground* ground,
                 const FootLockSettings& settings, std::array<FootLockState, 2>& state, const vec3& forward, float dt);

}  // namespace anima::character
