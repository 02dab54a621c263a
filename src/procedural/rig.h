#pragma once
// Internal to the procedural module: the humanoid's joint layout and body measurements, shared
// by the skeleton, body-mesh and gait generators. Everything is derived from one height.

#include <array>
#include <cstddef>

#include "anima/core/math.h"

namespace anima::procedural::detail {

enum Joint : int {
  kRoot, kHips, kSpine, kChest, kNeck, kHead, kHeadEnd,
  kShoulderL, kUpperArmL, kLowerArmL, kHandL, kFingersL, kThumbL,
  kShoulderR, kUpperArmR, kLowerArmR, kHandR, kFingersR, kThumbR,
  kUpperLegL, kLowerLegL, kFootL, kToeL,
  kUpperLegR, kLowerLegR, kFootR, kToeR,
  kJointCount
};

inline constexpr std::array<const char*, kJointCount> kJointNames = {
    "root", "hips", "spine", "chest", "neck", "head", "head_end",
    "shoulder_l", "upper_arm_l", "lower_arm_l", "hand_l", "fingers_l", "thumb_l",
    "shoulder_r", "upper_arm_r", "lower_arm_r", "hand_r", "fingers_r", "thumb_r",
    "upper_leg_l", "lower_leg_l", "foot_l", "toe_l",
    "upper_leg_r", "lower_leg_r", "foot_r", "toe_r"};

inline constexpr std::array<int, kJointCount> kJointParents = {
    -1, kRoot, kHips, kSpine, kChest, kNeck, kHead,
    kChest, kShoulderL, kUpperArmL, kLowerArmL, kHandL, kHandL,
    kChest, kShoulderR, kUpperArmR, kLowerArmR, kHandR, kHandR,
    kHips, kUpperLegL, kLowerLegL, kFootL,
    kHips, kUpperLegR, kLowerLegR, kFootR};

// One side's joints, so code for both sides is written once.
struct Limb {
  int shoulder, upper_arm, lower_arm, hand, fingers, thumb;
  int upper_leg, lower_leg, foot, toe;
  float side;  // +1 left (+x), -1 right
};
inline constexpr std::array<Limb, 2> kLimbs = {
    Limb{kShoulderL, kUpperArmL, kLowerArmL, kHandL, kFingersL, kThumbL, kUpperLegL, kLowerLegL, kFootL, kToeL, 1.0f},
    Limb{kShoulderR, kUpperArmR, kLowerArmR, kHandR, kFingersR, kThumbR, kUpperLegR, kLowerLegR, kFootR, kToeR, -1.0f}};

// Rest pose (A-pose: arms 45 degrees below horizontal, legs straight, feet flat, facing +z) in
// model space. All rest rotations are identity, so a joint's local rest translation is just
// the difference to its parent and model-space design maps directly onto joint rotations.
struct Rig {
  float height_m = 1.8f;
  float scale = 1.0f;                      // height_m / 1.8: the reference measurements are for 1.8 m
  float arm_angle_rad = 0.0f;              // A-pose angle below horizontal
  std::array<vec3, kJointCount> model{};   // rest positions
  vec3 heel_offset{0.0f};                  // sole point under the heel, relative to the ankle (foot joint)
  float thigh_m = 0.0f, shin_m = 0.0f;

  vec3 arm_dir(float side) const;          // rest direction of the arm, shoulder to wrist
};

Rig make_rig(float height_m);

}  // namespace anima::procedural::detail
