#pragma once
// Foot placement on uneven ground: each animated ankle is carried from the flat ground the clip
// was authored on to the real ground under it (a raycast), the pelvis drops by what the lower
// foot needs, two-bone IK bends the legs (softened: no hyperextension snap), and planted feet
// turn to the surface normal. Alignment fades out as a foot lifts, so swinging feet keep their
// animation. Model space is y up (the ground's space). The job itself is stateless; a
// FootPlacementContext (optional) smooths the pelvis drop and the foot offsets over frames.
#include <array>

#include "anima/ik/ground.h"
#include "anima/ik/ik.h"

namespace anima::ik {

struct Leg {
  int hip = -1, knee = -1, ankle = -1;  // hip -> knee -> ankle, each an ancestor of the next
  // Where the knee points when the animated leg is straight (then the pose has no bend plane),
  // in the pelvis's local frame.
  vec3 knee_forward{0.0f, 0.0f, 1.0f};
};

struct FootPlacementRequest {
  int pelvis = -1;  // moved down by the pelvis drop (the hips: an ancestor of both legs)
  std::array<Leg, 2> legs;
  const Ground* ground = nullptr;
  float authored_ground = 0.0f;  // height (model y) of the flat ground the animation was made on
  // Planted ankle heights above the authored ground; NaN: the rest pose's (feet flat at y = 0).
  std::array<float, 2> planted_height{{NAN, NAN}};
  float ray_above = 0.6f;   // the rays start this far above the animated ankle
  float ray_below = 1.0f;   // ... and reach this far below it
  float max_slope = 0.785398f;   // radians: steeper ground aligns feet only this far (too_steep)
  float max_drop = 0.5f;         // the pelvis never drops more than this
  float max_raise = 0.3f;        // a foot is never lifted more than this above its animation
  float lift_start = 0.04f;      // alignment is full below this lift (ankle above its planted height)
  float lift_end = 0.15f;        // ... and gone above this one
  // Two-bone soft extension. Small: a walk's stance leg is nearly straight, and the soft zone
  // leaves it short of the ground (0.04 left the procedural walk's feet 11 mm up, 0.01 7 mm).
  float soften = 0.01f;
  float weight = 1.0f;
};

struct FootResult {
  bool hit = false;        // ground under the foot within the ray
  bool reached = false;    // the ankle is on its target (within 1e-4 x the leg length)
  bool too_steep = false;  // the ground is steeper than max_slope
  vec3 ground_point{0.0f}, ground_normal{0.0f, 1.0f, 0.0f};
  vec3 target{0.0f};       // where the ankle was sent
  float offset = 0.0f;     // vertical move of the ankle from its animated position
  float alignment = 0.0f;  // 1 planted .. 0 lifted (times the weight)
};

struct FootPlacementResult {
  std::array<FootResult, 2> feet;
  float pelvis_drop = 0.0f;  // <= 0, model units along y
};

// Per character, optional: exponential smoothing of the pelvis drop and the foot offsets
// (time constant in seconds; the first frame starts at the unsmoothed values).
struct FootPlacementContext {
  float time_constant = 0.08f;
  bool started = false;
  float pelvis_drop = 0.0f;
  std::array<float, 2> offsets{{0.0f, 0.0f}};
};

Result<FootPlacementResult> place_feet(Pose& pose, const FootPlacementRequest& request,
                                       FootPlacementContext* context = nullptr, float dt = 0.0f);

}  // namespace anima::ik
