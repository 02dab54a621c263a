#pragma once
// The procedural character: a humanoid skeleton, a smooth skinned body mesh generated around it,
// and walk / run cycles with root motion. Needs no asset files; the built-in demo uses it.

#include "anima/core/result.h"
#include "anima/skin/asset.h"

namespace anima::procedural {

struct HumanoidOptions {
  float height_m = 1.8f;     // standing height, feet on y = 0, facing +z, y up, metres
  int mesh_detail = 2;       // 1 = coarse (fast tests), 2 = demo quality, 3 = fine
};

// Skeleton only (joint names: root, hips, spine, chest, neck, head, shoulder_l, upper_arm_l, ...).
Skeleton make_humanoid_skeleton(const HumanoidOptions& options = {});

// Skeleton + skinned body mesh + one material + clips "walk" and "run" (looping cycles whose
// root joint translates forward along +z: root motion).
Result<Asset> make_humanoid(const HumanoidOptions& options = {});

}  // namespace anima::procedural
