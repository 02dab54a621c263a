#include "anima/face/rig.h"

#include <algorithm>
#include <cctype>
#include <map>

namespace anima::face {

namespace {

constexpr std::array<std::string_view, kControlCount> kNames = {
    "jaw_open", "lips_pressed", "lips_wide", "lips_round", "lower_lip_in", "tongue_up",
    "smile_l", "smile_r", "frown_l", "frown_r", "nose_sneer",
    "brow_inner_up", "brow_outer_up_l", "brow_outer_up_r", "brow_down_l", "brow_down_r",
    "eye_wide_l", "eye_wide_r", "squint_l", "squint_r", "blink_l", "blink_r",
    "look_up_l", "look_up_r", "look_down_l", "look_down_r", "look_left_l", "look_left_r", "look_right_l", "look_right_r"};

constexpr std::array<std::string_view, kVisemeCount> kVisemes = {"sil", "pp", "ff", "th", "dd", "kk", "ch", "ss", "nn", "rr", "aa", "e", "ih", "oh", "ou"};

std::string key(std::string_view name) {
  if (const auto dot = name.rfind('.'); dot != std::string_view::npos) name = name.substr(dot + 1);  // "blendShape1.jawOpen"
  std::string k;
  for (char c : name)
    if (c != '_' && c != '-' && c != ' ') k += char(std::tolower(static_cast<unsigned char>(c)));
  return k;
}

// ARKit's names (and the procedural head's) -> controls with gains. ARKit's eye-look targets
// are per eye and per direction: "In" for the left eye looks right (toward the nose).
const std::multimap<std::string, std::pair<Control, float>>& table() {
  static const std::multimap<std::string, std::pair<Control, float>> t = [] {
    std::multimap<std::string, std::pair<Control, float>> m;
    for (int i = 0; i < kControlCount; ++i) m.insert({key(kNames[std::size_t(i)]), {Control(i), 1.0f}});
    auto add = [&](const char* name, Control c, float gain = 1.0f) { m.insert({key(name), {c, gain}}); };
    add("jawOpen", Control::kJawOpen);
    add("mouthClose", Control::kLipsPressed);
    add("mouthPressLeft", Control::kLipsPressed, 0.5f);
    add("mouthPressRight", Control::kLipsPressed, 0.5f);
    add("mouthStretchLeft", Control::kLipsWide);
    add("mouthStretchRight", Control::kLipsWide);
    add("mouthPucker", Control::kLipsRound);
    add("mouthFunnel", Control::kLipsRound, 0.6f);
    add("mouthRollLower", Control::kLowerLipIn);
    add("tongueOut", Control::kTongueUp, 0.3f);
    add("mouthSmileLeft", Control::kSmileL);
    add("mouthSmileRight", Control::kSmileR);
    add("mouthFrownLeft", Control::kFrownL);
    add("mouthFrownRight", Control::kFrownR);
    add("noseSneerLeft", Control::kNoseSneer);
    add("noseSneerRight", Control::kNoseSneer);
    add("browInnerUp", Control::kBrowInnerUp);
    add("browOuterUpLeft", Control::kBrowOuterUpL);
    add("browOuterUpRight", Control::kBrowOuterUpR);
    add("browDownLeft", Control::kBrowDownL);
    add("browDownRight", Control::kBrowDownR);
    add("eyeWideLeft", Control::kEyeWideL);
    add("eyeWideRight", Control::kEyeWideR);
    add("eyeSquintLeft", Control::kSquintL);
    add("eyeSquintRight", Control::kSquintR);
    add("eyeBlinkLeft", Control::kBlinkL);
    add("eyeBlinkRight", Control::kBlinkR);
    add("eyeLookUpLeft", Control::kLookUpL);
    add("eyeLookUpRight", Control::kLookUpR);
    add("eyeLookDownLeft", Control::kLookDownL);
    add("eyeLookDownRight", Control::kLookDownR);
    add("eyeLookInLeft", Control::kLookRightL);   // the left eye turning in looks to the right
    add("eyeLookOutLeft", Control::kLookLeftL);
    add("eyeLookInRight", Control::kLookLeftR);
    add("eyeLookOutRight", Control::kLookRightR);
    return m;
  }();
  return t;
}

}  // namespace

std::string_view control_name(Control c) { return kNames[static_cast<std::size_t>(c)]; }

bool FaceRig::has_visemes() const {
  int n = 0;
  for (int v : viseme_targets) n += v >= 0;
  return n >= 10;  // most of the set: a rig built for visemes
}

std::size_t FaceRig::mapped_controls() const {
  std::size_t n = 0;
  for (const auto& t : targets) n += !t.empty();
  return n;
}

FaceRig rig_from_names(std::span<const std::string> names) {
  FaceRig rig;
  rig.target_count = names.size();
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string k = key(names[i]);
    bool used = false;
    const auto [a, b] = table().equal_range(k);
    for (auto it = a; it != b; ++it) {
      auto& list = rig.targets[std::size_t(it->second.first)];
      // The procedural and ARKit names can coincide ("jaw_open", "jawOpen"): once per target.
      if (std::none_of(list.begin(), list.end(), [&](const auto& e) { return e.first == int(i); })) list.push_back({int(i), it->second.second});
      used = true;
    }
    for (int v = 0; v < kVisemeCount; ++v)
      if (k == "viseme" + std::string(kVisemes[std::size_t(v)]) || k == "v" + std::string(kVisemes[std::size_t(v)])) {
        rig.viseme_targets[std::size_t(v)] = int(i);
        used = true;
      }
    if (!used) rig.unmatched.push_back(names[i]);
  }
  return rig;
}

void FaceRig::apply(const Controls& controls, const Visemes* visemes, std::span<float> out) const {
  std::fill(out.begin(), out.end(), 0.0f);
  const bool by_visemes = visemes && has_visemes();
  for (int c = 0; c < kControlCount; ++c) {
    // A viseme rig's mouth comes from its visemes; the speech controls would double it.
    if (by_visemes && c <= static_cast<int>(Control::kTongueUp)) continue;
    for (const auto& [target, gain] : targets[std::size_t(c)])
      if (std::size_t(target) < out.size()) out[std::size_t(target)] += gain * controls[std::size_t(c)];
  }
  if (by_visemes)
    for (int v = 0; v < kVisemeCount; ++v)
      if (const int t = viseme_targets[std::size_t(v)]; t >= 0 && std::size_t(t) < out.size()) out[std::size_t(t)] += (*visemes)[std::size_t(v)];
  for (float& w : out) w = std::clamp(w, 0.0f, 1.0f);
}

}  // namespace anima::face
