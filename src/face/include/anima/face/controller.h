#pragma once
// The face controller (the book's): channels, each its own track over time, combined by priority
// and weight into controls, then by the rig into morph weights.
//   emotion (priority 0)  keyed emotions, cross-faded; drives every control
//   speech  (priority 1)  a lip-sync mouth track (or visemes); while talking the speech controls
//                         (jaw, lips) are its own, and the emotion's mouth corners are damped (a
//                         smile while talking stays, smaller)
//   blink   (priority 2)  procedural blinks; the lids close over whatever they were
//   gaze    (priority 3)  where the eyes look (a target or angles) plus saccades; lids follow
// Each channel has a weight in [0, 1] (0 turns it off). Per-instance state is this object;
// evaluate() is const and allocates nothing.
#include <optional>
#include <vector>

#include "anima/face/expression.h"
#include "anima/face/eyes.h"
#include "anima/lipsync/mouth.h"

namespace anima::face {

struct EmotionKey {
  double time_s = 0.0;
  Emotion emotion = Emotion::kNeutral;
  float intensity = 1.0f;
  double blend_s = 0.4;  // cross-fade from the previous emotion
};

struct FaceState {
  Controls controls{};
  Visemes visemes{};      // for viseme rigs
  bool has_visemes = false;
  vec2 gaze_deg{0.0f};    // (yaw, pitch) for rigs with eye joints
};

class FaceController {
 public:
  float emotion_weight = 1.0f, speech_weight = 1.0f, blink_weight = 1.0f, gaze_weight = 1.0f;
  // How much of the emotion's smile / frown survives full speech (0: speech takes the mouth entirely).
  float emotion_under_speech = 0.4f;

  void set_emotions(std::vector<EmotionKey> keys);  // sorted by time
  // Shapes cross-fade over blend_s centred on each cue boundary (at most 30% of either cue).
  void set_speech(lipsync::MouthTrack track, double blend_s = 0.05);
  // Visemes per frame (lipsync::VisemeTrack's frames at `fps`), for viseme rigs.
  void set_visemes(std::vector<Visemes> frames, double fps);
  void set_blinks(std::vector<Blink> blinks);
  void set_saccades(std::vector<Saccade> saccades);
  // Where the eyes are aimed (degrees); saccades add to it.
  void set_gaze(const vec2& angles_deg) { gaze_ = angles_deg; }

  FaceState evaluate(double t) const;

 private:
  std::vector<EmotionKey> emotions_;
  lipsync::MouthTrack speech_;
  double speech_blend_s_ = 0.05;
  std::vector<Visemes> visemes_;
  double viseme_fps_ = 100.0;
  std::vector<Blink> blinks_;
  std::vector<Saccade> saccades_;
  vec2 gaze_{0.0f};
};

}  // namespace anima::face
