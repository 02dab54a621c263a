#pragma once
// A face as the controller drives it: a set of controls (jaw open, lips pressed, smile left, blink
// right, ...) with weights in [0, 1], and the rig that turns them into a mesh's morph-target
// weights. Rigs are found from the targets' names: anima's procedural head, ARKit's 52 blend
// shapes (jawOpen, mouthSmileLeft, eyeBlinkRight, ...) and Oculus's 15 visemes (viseme_PP, ...).
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace anima::face {

enum class Control : std::uint8_t {
  kJawOpen, kLipsPressed, kLipsWide, kLipsRound, kLowerLipIn, kTongueUp,   // speech
  kSmileL, kSmileR, kFrownL, kFrownR, kNoseSneer,                          // mouth emotion
  kBrowInnerUp, kBrowOuterUpL, kBrowOuterUpR, kBrowDownL, kBrowDownR,      // brows
  kEyeWideL, kEyeWideR, kSquintL, kSquintR, kBlinkL, kBlinkR,              // lids
  kLookUpL, kLookUpR, kLookDownL, kLookDownR, kLookLeftL, kLookLeftR, kLookRightL, kLookRightR,  // gaze (for rigs without eye joints)
  kCount
};
inline constexpr int kControlCount = static_cast<int>(Control::kCount);
using Controls = std::array<float, kControlCount>;

std::string_view control_name(Control c);  // "jaw_open", "blink_l", ... (the procedural head's target names)

// The 15 Oculus visemes, in Oculus's order: sil PP FF TH DD kk CH SS nn RR aa E ih oh ou.
inline constexpr int kVisemeCount = 15;
using Visemes = std::array<float, kVisemeCount>;

// Controls -> morph-target weights. A control may drive several targets (ARKit's left and right
// mouthStretch for lips_wide); a rig with Oculus viseme targets is driven by visemes directly.
struct FaceRig {
  std::size_t target_count = 0;
  std::array<std::vector<std::pair<int, float>>, kControlCount> targets;  // (target, gain)
  std::array<int, kVisemeCount> viseme_targets;                           // -1: absent
  std::vector<std::string> unmatched;                                     // target names no control uses

  FaceRig() { viseme_targets.fill(-1); }
  bool has_visemes() const;
  std::size_t mapped_controls() const;

  // Morph weights for the controls (and, for viseme rigs, the visemes instead of the speech
  // controls); `out` has target_count elements, clamped to [0, 1].
  void apply(const Controls& controls, const Visemes* visemes, std::span<float> out) const;
};

// Matches target names case-insensitively, ignoring '_', '-', '.' and a "blendShape1." style
// prefix.
FaceRig rig_from_names(std::span<const std::string> target_names);

}  // namespace anima::face
