#pragma once
// Retargeting: motion made for one humanoid skeleton played by another of different proportions,
// joint names and rest pose (T-pose, A-pose). Offline work: clips in, clips out.
//
//  1. Bones: each skeleton's humanoid bones (hips, spine, chest, neck, head, shoulders, arms,
//     legs, feet, toes) found by name (tables for CMU/BVH, Mixamo and its look-alikes, 3ds Max
//     Biped, the procedural humanoid; a map file's names first) and, where names fail, from the
//     hierarchy and the rest pose (the legs are the two chains ending lowest, the head the highest,
//     the arms the widest; the longest segments are the limbs' bones).
//  2. Rotations: each bone carries the source's rotation away from its rest pose in world space,
//     after the source's rest bone direction is swung onto the target's (so a T-pose source on an
//     A-pose target works, and each joint's own axes do not matter); the facings are aligned first.
//     Joints with no bone keep their rest rotation relative to their parent.
//  3. The root: the hips' path scaled by leg length (target over source); a target whose root is
//     a separate joint under the hips (the procedural humanoid's "root") gets the horizontal motion
//     and the facing's yaw on it, the hips the rest.
//  4. Feet: contacts found in the source (a foot low and slow), and during each the target's ankle
//     held by two-bone IK where it landed, on the ground at its planted height (blended in and
//     out), the hips lowered where a held foot could not reach: planted feet stay planted
//     whatever the proportions.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "anima/clip/clip.h"
#include "anima/core/result.h"
#include "anima/skeleton/skeleton.h"

namespace anima::retarget {

enum class Bone : std::uint8_t {
  kHips, kSpine, kChest, kNeck, kHead,
  kShoulderL, kUpperArmL, kLowerArmL, kHandL,
  kShoulderR, kUpperArmR, kLowerArmR, kHandR,
  kUpperLegL, kLowerLegL, kFootL, kToeL,
  kUpperLegR, kLowerLegR, kFootR, kToeR,
  kCount
};
inline constexpr std::size_t kBoneCount = static_cast<std::size_t>(Bone::kCount);
const char* to_string(Bone b);  // "hips", "upper_arm_l", ... (the map file's keys)

// Which joint plays each bone (-1: none), and how it was found.
struct BoneMap {
  std::array<int, kBoneCount> joint;
  std::array<const char*, kBoneCount> found_by;  // "map", "names (CMU)", "hierarchy", nullptr
  BoneMap() { joint.fill(-1), found_by.fill(nullptr); }
  int operator[](Bone b) const { return joint[static_cast<std::size_t>(b)]; }
};

// Bone name -> joint name, overriding the tables (the map file's "source" or "target" object).
using NameOverrides = std::vector<std::pair<std::string, std::string>>;

// Errors: an override naming an unknown bone or joint; a skeleton where the legs, the hips or
// the head cannot be found (a non-humanoid).
Result<BoneMap> map_bones(const Skeleton& skeleton, const NameOverrides& overrides = {});

struct RetargetOptions {
  float source_unit_m = 1.0f;   // metres per source unit (Asset::unit_m)
  float target_unit_m = 1.0f;
  float sample_rate_hz = 60.0f; // of the clip made (at most the source's own detail matters)
  bool keep_foot_contacts = true;
  float contact_height_m = 0.05f;   // a source foot within this of its lowest height ...
  float contact_speed_mps = 0.35f;  // ... and slower than this (horizontally) is planted
  float contact_blend_s = 0.08f;    // the IK holding a planted foot fades in and out over this
};

struct RetargetReport {
  BoneMap source, target;
  float scale = 1.0f;        // target leg length over source leg length (metres over metres)
  int frames = 0;
  int contacts = 0;          // foot contacts found in the source and held on the target
  float max_contact_drift_m = 0.0f;  // measured on the clip made: the worst planted ankle's drift
  float max_contact_float_m = 0.0f;  // ... and how far above its planted height a held ankle is at most
  float max_pelvis_drop_m = 0.0f;    // the most the hips were lowered so a held foot could reach
  float max_knee_violation_deg = 0.0f;  // knees outside a 0..160 degree forward hinge
  bool finite = true;        // no NaN or infinity in the clip made
};

// The source clip on the target skeleton (its root joint `target_root`, usually 0, carries the
// root motion). Errors: the bone maps (see map_bones), clips that do not fit their skeleton.
Result<Clip> retarget_clip(const Clip& source, const Skeleton& source_skeleton, const Skeleton& target_skeleton,
                           const RetargetOptions& options = {}, const NameOverrides& source_names = {},
                           const NameOverrides& target_names = {}, RetargetReport* report = nullptr);

}  // namespace anima::retarget
