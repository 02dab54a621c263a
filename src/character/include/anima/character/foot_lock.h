#pragma once
// Foot locking: a foot the animation puts down stays where it landed in the world while it is
// down, held there by two-bone IK on its leg, whatever the body does above it (a stop blending to
// idle, a turn, the capsule pushed by the world). It lets go when the animation lifts the foot,
// or when holding it would stretch the leg too far from its animation, blending back to the
// animation over `release_s`. The foot keeps its animated orientation.

#include <array>

#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/ik/ground.h"
#include "anima/ik/ik.h"

namespace anima::character {

struct FootLockLeg {
  int hip = -1, knee = -1, ankle = -1;
  float planted_height = 0.0f;  // the ankle above the ground when the foot is flat (rest pose)
};

// Off by default: on the procedural walk it holds a heel-struck ankle while the animation's toe
// rolls on, and the release blend then moves the planted toe (about 2 cm against 1 cm without
// it); it helps where the mover and the animation disagree (a capsule pushed 10% faster drags the
// feet 1.3 cm with it, over 3 cm without). Tracking the toe's contact too is the next step.
struct FootLockSettings {
  bool enabled = false;
  float engage_height = 0.01f;   // the animated ankle within this of its planted height locks
  float release_height = 0.03f;  // ... and above this lets go
  float max_drift = 0.3f;        // lets go when the animation is this far (horizontally) away
  float release_s = 0.15f;       // blend back to the animation
};

struct FootLockState {
  bool locked = false;
  vec3 target{0.0f};
  float weight = 0.0f;  // 1 while locked, falling to 0 over release_s after
};

// One frame on a world-space pose (pose.model == local_to_model(local, pose.root)). `forward`:
// where the knees point (the character's facing). `ground` null: the plane y = 0. Changes the
// legs' local rotations and model transforms. No allocation.
Status lock_feet(ik::Pose& pose, const std::array<FootLockLeg, 2>& legs, const ik::Ground* ground,
                 const FootLockSettings& settings, std::array<FootLockState, 2>& state, const vec3& forward, float dt);

}  // namespace anima::character
