#include "anima/face/expression.h"

#include <algorithm>

namespace anima::face {

namespace {
using C = Control;
Controls make(std::initializer_list<std::pair<Control, float>> values) {
  Controls c{};
  for (const auto& [k, v] : values) c[std::size_t(k)] = v;
  return c;
}
}  // namespace

const char* emotion_name(Emotion e) {
  constexpr const char* kNames[] = {"neutral", "smile", "frown", "anger", "surprise", "fear"};
  return e < Emotion::kCount ? kNames[static_cast<int>(e)] : "?";
}

Controls emotion_controls(Emotion e, float intensity) {
  Controls c{};
  switch (e) {
    case Emotion::kSmile:  // AU6 + AU12: cheeks raised (a slight squint), lip corners up
      c = make({{C::kSmileL, 1.0f}, {C::kSmileR, 1.0f}, {C::kSquintL, 0.35f}, {C::kSquintR, 0.35f}, {C::kJawOpen, 0.05f}});
      break;
    case Emotion::kFrown:  // sadness, AU1 + AU4 + AU15: inner brows up, corners down
      c = make({{C::kFrownL, 1.0f}, {C::kFrownR, 1.0f}, {C::kBrowInnerUp, 0.8f}, {C::kBrowDownL, 0.2f}, {C::kBrowDownR, 0.2f}});
      break;
    case Emotion::kAnger:  // AU4 + AU5 + AU7 + AU23: brows down and together, lids tight, lips pressed
      c = make({{C::kBrowDownL, 1.0f}, {C::kBrowDownR, 1.0f}, {C::kSquintL, 0.6f}, {C::kSquintR, 0.6f}, {C::kLipsPressed, 0.5f},
                {C::kNoseSneer, 0.4f}, {C::kFrownL, 0.3f}, {C::kFrownR, 0.3f}});
      break;
    case Emotion::kSurprise:  // AU1 + AU2 + AU5 + AU26: brows up, eyes wide, jaw dropped
      c = make({{C::kBrowInnerUp, 1.0f}, {C::kBrowOuterUpL, 1.0f}, {C::kBrowOuterUpR, 1.0f}, {C::kEyeWideL, 1.0f}, {C::kEyeWideR, 1.0f},
                {C::kJawOpen, 0.5f}});
      break;
    case Emotion::kFear:  // AU1 + AU2 + AU4 + AU5 + AU20: brows up and drawn, eyes wide, lips stretched
      c = make({{C::kBrowInnerUp, 1.0f}, {C::kBrowDownL, 0.3f}, {C::kBrowDownR, 0.3f}, {C::kEyeWideL, 0.9f}, {C::kEyeWideR, 0.9f},
                {C::kLipsWide, 0.7f}, {C::kJawOpen, 0.2f}});
      break;
    default: break;
  }
  for (float& v : c) v *= std::clamp(intensity, 0.0f, 1.0f);
  return c;
}

Controls mouth_controls(lipsync::MouthShape shape) {
  using S = lipsync::MouthShape;
  switch (shape) {
    case S::kA: return make({{C::kLipsPressed, 1.0f}});
    case S::kB: return make({{C::kJawOpen, 0.08f}, {C::kLipsWide, 0.35f}});
    case S::kC: return make({{C::kJawOpen, 0.35f}, {C::kLipsWide, 0.25f}});
    case S::kD: return make({{C::kJawOpen, 0.8f}});
    case S::kE: return make({{C::kJawOpen, 0.3f}, {C::kLipsRound, 0.5f}});
    case S::kF: return make({{C::kJawOpen, 0.1f}, {C::kLipsRound, 1.0f}});
    case S::kG: return make({{C::kJawOpen, 0.1f}, {C::kLowerLipIn, 1.0f}});
    case S::kH: return make({{C::kJawOpen, 0.3f}, {C::kTongueUp, 1.0f}});
    default: return Controls{};
  }
}

Controls viseme_controls(const Visemes& v) {
  using S = lipsync::MouthShape;
  // Each viseme as the mouth shape nearest to it.
  constexpr S kShape[kVisemeCount] = {S::kX, S::kA, S::kG, S::kB, S::kB, S::kC, S::kB, S::kB, S::kH, S::kE, S::kD, S::kC, S::kB, S::kE, S::kF};
  Controls c{};
  for (int i = 0; i < kVisemeCount; ++i) {
    const Controls m = mouth_controls(kShape[i]);
    for (int k = 0; k < kControlCount; ++k) c[std::size_t(k)] += v[std::size_t(i)] * m[std::size_t(k)];
  }
  return c;
}

bool is_speech_control(Control c) { return c <= Control::kTongueUp; }
bool is_blink_control(Control c) { return c == Control::kBlinkL || c == Control::kBlinkR; }
bool is_gaze_control(Control c) { return c >= Control::kLookUpL && c <= Control::kLookRightR; }

}  // namespace anima::face
