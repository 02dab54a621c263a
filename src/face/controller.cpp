#include "anima/face/controller.h"

#include <algorithm>
#include <cmath>

namespace anima::face {

void FaceController::set_emotions(std::vector<EmotionKey> keys) {
  std::stable_sort(keys.begin(), keys.end(), [](const EmotionKey& a, const EmotionKey& b) { return a.time_s < b.time_s; });
  emotions_ = std::move(keys);
}
void FaceController::set_speech(lipsync::MouthTrack track, double blend_s) {
  speech_ = std::move(track);
  speech_blend_s_ = std::max(1e-4, blend_s);
}
void FaceController::set_visemes(std::vector<Visemes> frames, double fps) {
  visemes_ = std::move(frames);
  viseme_fps_ = fps > 0.0 ? fps : 100.0;
}
void FaceController::set_blinks(std::vector<Blink> blinks) { blinks_ = std::move(blinks); }
void FaceController::set_saccades(std::vector<Saccade> saccades) { saccades_ = std::move(saccades); }

FaceState FaceController::evaluate(double t) const {
  FaceState s;
  Controls& c = s.controls;
  // Emotion: the last key's emotion, faded in over its blend from the one before.
  Controls emotion{};
  if (!emotions_.empty()) {
    const auto it = std::upper_bound(emotions_.begin(), emotions_.end(), t, [](double v, const EmotionKey& k) { return v < k.time_s; });
    if (it != emotions_.begin()) {
      const EmotionKey& now = *(it - 1);
      const Controls to = emotion_controls(now.emotion, now.intensity);
      const Controls from = it - 1 == emotions_.begin() ? Controls{} : emotion_controls((it - 2)->emotion, (it - 2)->intensity);
      const double u = std::clamp((t - now.time_s) / std::max(1e-4, now.blend_s), 0.0, 1.0);
      const float w = float(u * u * (3.0 - 2.0 * u));
      for (int k = 0; k < kControlCount; ++k) emotion[std::size_t(k)] = from[std::size_t(k)] + w * (to[std::size_t(k)] - from[std::size_t(k)]);
    }
  }
  for (int k = 0; k < kControlCount; ++k) c[std::size_t(k)] = emotion_weight * emotion[std::size_t(k)];

  // Speech: the mouth track's shapes.
  if (speech_weight > 0.0f && !speech_.cues.empty()) {
    const lipsync::MouthShape now = speech_.at(t);
    // Shapes cross-fade over each cue boundary, centred on it (half before, half after), the
    // fade at most 30% of either cue: the shortest closure (50 ms) is still fully shut for 35 ms,
    // so every P, B and M shows at 30 frames a second. The cue holding t by binary search (evaluate runs
    // every frame).
    const auto& cues = speech_.cues;
    auto fade = [&](std::size_t boundary) {  // between cues boundary - 1 and boundary
      const double a = cues[boundary - 1].end_s - cues[boundary - 1].start_s, b = cues[boundary].end_s - cues[boundary].start_s;
      return std::max(1e-4, std::min({speech_blend_s_, 0.3 * a, 0.3 * b}));
    };
    auto blend = [&](std::size_t boundary) {  // how far into cue `boundary` the mouth is at t
      const double w = fade(boundary);
      return std::clamp((t - (cues[boundary].start_s - 0.5 * w)) / w, 0.0, 1.0);
    };
    Controls mouth = mouth_controls(now);
    const auto it = std::upper_bound(cues.begin(), cues.end(), t, [](double v, const lipsync::MouthCue& c) { return v < c.start_s; });
    if (it != cues.begin() && t < (it - 1)->end_s) {
      const auto i = static_cast<std::size_t>(it - cues.begin()) - 1;
      double u = 1.0;
      std::size_t from = i, to = i;
      if (i > 0 && (u = blend(i)) < 1.0) from = i - 1;                      // still fading in
      else if (i + 1 < cues.size() && (u = blend(i + 1)) > 0.0) to = i + 1;  // already fading out
      else u = 1.0;
      if (from != to) {
        const Controls a = mouth_controls(cues[from].shape), b = mouth_controls(cues[to].shape);
        const float w = float(u);
        for (int k = 0; k < kControlCount; ++k) mouth[std::size_t(k)] = a[std::size_t(k)] + w * (b[std::size_t(k)] - a[std::size_t(k)]);
      }
    }
    // While talking, the speech controls (jaw, lips) are the speech's alone, or a surprised
    // jaw would hold the lips apart on P, B and M; the emotion keeps a share of the mouth's
    // corners (a smile while talking stays, smaller).
    const bool talking = now != lipsync::MouthShape::kX;
    const float keep_corners = talking ? 1.0f - speech_weight * (1.0f - emotion_under_speech) : 1.0f;
    const float keep_speech = talking ? 1.0f - speech_weight : 1.0f;
    for (int k = 0; k < kControlCount; ++k) {
      const Control ctl = Control(k);
      const bool corners = ctl == Control::kSmileL || ctl == Control::kSmileR || ctl == Control::kFrownL || ctl == Control::kFrownR;
      if (!corners && !is_speech_control(ctl)) continue;
      c[std::size_t(k)] = c[std::size_t(k)] * (corners ? keep_corners : keep_speech) + speech_weight * mouth[std::size_t(k)];
    }
  }
  if (speech_weight > 0.0f && !visemes_.empty()) {
    const double f = std::clamp(t * viseme_fps_, 0.0, double(visemes_.size() - 1));
    const std::size_t i = std::size_t(f);
    const double u = f - double(i);
    const Visemes& a = visemes_[i];
    const Visemes& b = visemes_[std::min(i + 1, visemes_.size() - 1)];
    for (int v = 0; v < kVisemeCount; ++v) s.visemes[std::size_t(v)] = speech_weight * float(a[std::size_t(v)] + u * (b[std::size_t(v)] - a[std::size_t(v)]));
    s.has_visemes = true;
  }

  // Gaze: aim plus saccades; lids follow.
  s.gaze_deg = gaze_weight * (gaze_ + saccade_offset(saccades_, t));
  const Controls gaze = gaze_controls(s.gaze_deg);
  for (int k = 0; k < kControlCount; ++k) {
    const Control ctl = Control(k);
    if (is_gaze_control(ctl)) c[std::size_t(k)] = gaze[std::size_t(k)];
    else if (is_blink_control(ctl) || ctl == Control::kEyeWideL || ctl == Control::kEyeWideR)
      c[std::size_t(k)] = std::max(c[std::size_t(k)], gaze[std::size_t(k)]);
  }

  // Blink: the lids close over whatever they were doing (a wide-eyed blink still shuts).
  const float b = blink_weight * blink_amount(blinks_, t);
  if (b > 0.0f)
    for (Control ctl : {Control::kBlinkL, Control::kBlinkR}) {
      float& v = c[std::size_t(ctl)];
      v = v + b * (1.0f - v);
    }
  // Widened or squinting lids make way for the blink: their offsets would add to the closed
  // lids' and push them past each other.
  if (b > 0.0f)
    for (Control ctl : {Control::kEyeWideL, Control::kEyeWideR, Control::kSquintL, Control::kSquintR}) c[std::size_t(ctl)] *= 1.0f - b;

  for (float& v : c) v = std::clamp(v, 0.0f, 1.0f);
  return s;
}

}  // namespace anima::face
