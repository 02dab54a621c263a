// Retargeting: the procedural 1.8 m humanoid's run, with its joints renamed the way a CMU capture
// names them, onto a 1.4 m humanoid with the procedural names. The bones are found by name on
// both (different tables), the rotations carried over, the hips' path scaled by leg length and the
// planted feet held. Prints what was measured on the clip made; exits 1 when a foot drifts more
// than 2 cm or anything is not finite.
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include "anima/procedural/humanoid.h"
#include "anima/retarget/retarget.h"

using namespace anima;

int main() {
  // The source: the procedural run on a skeleton renamed as CMU's (LeftUpLeg, LeftLeg, ...).
  const Skeleton procedural_rig = procedural::make_humanoid_skeleton();
  const std::map<std::string, std::string> cmu = {
      {"hips", "Hips"},         {"spine", "LowerBack"},   {"chest", "Spine1"},       {"neck", "Neck"},
      {"head", "Head"},         {"shoulder_l", "LeftShoulder"}, {"upper_arm_l", "LeftArm"}, {"lower_arm_l", "LeftForeArm"},
      {"hand_l", "LeftHand"},   {"shoulder_r", "RightShoulder"}, {"upper_arm_r", "RightArm"}, {"lower_arm_r", "RightForeArm"},
      {"hand_r", "RightHand"},  {"upper_leg_l", "LeftUpLeg"}, {"lower_leg_l", "LeftLeg"}, {"foot_l", "LeftFoot"},
      {"toe_l", "LeftToeBase"}, {"upper_leg_r", "RightUpLeg"}, {"lower_leg_r", "RightLeg"}, {"foot_r", "RightFoot"},
      {"toe_r", "RightToeBase"}};
  std::vector<std::string> names;
  for (const std::string& n : procedural_rig.names()) names.push_back(cmu.count(n) ? cmu.at(n) : n);
  auto source = Skeleton::create(names, {procedural_rig.parents().begin(), procedural_rig.parents().end()},
                                 {procedural_rig.rest_pose().begin(), procedural_rig.rest_pose().end()});
  auto run = procedural::make_locomotion_cycle(procedural::Gait::kRun);
  if (!source || !run) return std::fprintf(stderr, "anima: the source could not be made\n"), 1;

  // The target: a smaller humanoid, procedural names.
  procedural::HumanoidOptions small;
  small.height_m = 1.4f;
  const Skeleton target = procedural::make_humanoid_skeleton(small);

  retarget::RetargetReport report;
  auto clip = retarget::retarget_clip(run->clip, *source, target, {}, {}, {}, &report);
  if (!clip) return std::fprintf(stderr, "anima: %s\n", clip.error().message().c_str()), 1;
  std::printf("bones: source foot_l = %s, target foot_l = %s\n", source->name(static_cast<std::size_t>(report.source[retarget::Bone::kFootL])).c_str(),
              target.name(static_cast<std::size_t>(report.target[retarget::Bone::kFootL])).c_str());
  std::printf("%d frames, legs x%.3f, %d foot contacts held, drift up to %.2f cm, knees %.1f deg past their hinge\n", report.frames,
              report.scale, report.contacts, 100.0f * report.max_contact_drift_m, report.max_knee_violation_deg);
  const bool good = report.finite && report.contacts >= 2 && report.max_contact_drift_m <= 0.02f && report.scale < 0.85f;
  return good ? 0 : 1;
}
