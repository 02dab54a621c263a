#pragma once
// Wrinkle-map region weights from the animation (the book's wrinkle map chapter): the renderer
// blends a material's wrinkle normal map over its base normal map by region (up to 4 regions
// per mesh, SceneRenderer::set_wrinkle_weights); these helpers compute the 4 weights per frame
// from what the animation already drives:
//  - a morph target, by name: weight = clamp(scale * morph weight, 0, 1) (a frown blend shape
//    wrinkles the forehead);
//  - a joint's bend: the angle between the joint's local rotation and its rest local rotation,
//    mapped linearly from start_deg (weight 0) to full_deg (weight 1) and clamped (an elbow bent
//    by 90 degrees wrinkles the inside of the elbow fully).
// Nothing allocates; a driver naming a missing target or joint is an Error.

#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/skeleton/skeleton.h"
#include "anima/skin/mesh.h"

namespace anima::skin {

constexpr std::size_t kWrinkleRegions = 4;

struct WrinkleDriver {
  enum class Kind : std::uint8_t { kNone = 0, kMorphTarget, kJointBend };
  Kind kind = Kind::kNone;  // kNone: the region's weight is 0
  std::string morph_target;  // kMorphTarget: the target's name in the mesh
  float scale = 1.0f;        // kMorphTarget: weight = clamp(scale * morph weight)
  int joint = -1;            // kJointBend: the joint (skeleton index)
  float start_deg = 0.0f;    // kJointBend: bend at which the weight starts rising from 0
  float full_deg = 90.0f;    // kJointBend: bend at which it reaches 1
};

// Angle in degrees (0..180) of the rotation that takes rest to current.
float bend_angle_deg(const quat& rest, const quat& current);

// Region r's weight from drivers[r] (at most 4 drivers; missing ones count as kNone). morph_weights
// has one weight per mesh morph target, local_pose one transform per skeleton joint (either may
// be empty when no driver of that kind is used).
Status wrinkle_weights(std::span<const WrinkleDriver> drivers, const SkinnedMesh& mesh, std::span<const float> morph_weights,
                       const Skeleton& skeleton, std::span<const Transform> local_pose, std::span<float, 4> out);

}  // namespace anima::skin
