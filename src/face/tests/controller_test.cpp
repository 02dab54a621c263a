// The controller's channels combined: emotions cross-fade, speech takes the mouth and keeps a
// little of a smile, blinks shut the lids over anything, gaze adds saccades.
#include <gtest/gtest.h>

#include "anima/face/controller.h"

namespace {

using namespace anima;
using namespace anima::face;
using S = lipsync::MouthShape;

float get(const FaceState& s, Control c) { return s.controls[std::size_t(c)]; }

TEST(FaceController, ChannelsCombineByPriority) {
  FaceController f;
  f.set_emotions({{0.0, Emotion::kSmile, 1.0f, 0.01}, {2.0, Emotion::kSurprise, 1.0f, 0.5}});
  lipsync::MouthTrack speech;
  speech.duration_s = 3.0;
  speech.cues = {{0.0, 1.0, S::kX}, {1.0, 1.2, S::kA}, {1.2, 1.5, S::kD}, {1.5, 3.0, S::kX}};
  f.set_speech(speech);
  f.set_blinks({{2.6, 0.12}});
  // A smile, not talking.
  const FaceState calm = f.evaluate(0.5);
  EXPECT_NEAR(get(calm, Control::kSmileL), 1.0f, 1e-6f);
  EXPECT_EQ(get(calm, Control::kLipsPressed), 0.0f);
  // Closed lips for the A, the smile kept at 40%.
  const FaceState a = f.evaluate(1.1);
  EXPECT_NEAR(get(a, Control::kLipsPressed), 1.0f, 1e-6f);
  EXPECT_NEAR(get(a, Control::kSmileL), 0.4f, 1e-6f);
  // D: the jaw wide open, after the 50 ms blend from A.
  const FaceState d = f.evaluate(1.35);
  EXPECT_NEAR(get(d, Control::kJawOpen), 0.8f, 1e-5f);  // the speech's own: the smile's jaw does not add
  EXPECT_NEAR(get(d, Control::kLipsPressed), 0.0f, 1e-6f);
  // The 50 ms cross-fade from A to D is centred on the boundary at 1.2 s.
  EXPECT_NEAR(get(f.evaluate(1.2), Control::kLipsPressed), 0.5f, 1e-4f);
  EXPECT_NEAR(get(f.evaluate(1.19), Control::kLipsPressed), 0.7f, 1e-4f);
  EXPECT_NEAR(get(f.evaluate(1.22), Control::kLipsPressed), 0.1f, 1e-4f);
  EXPECT_NEAR(get(f.evaluate(1.17), Control::kLipsPressed), 1.0f, 1e-6f);
  // Surprise fades in over 0.5 s from 2.0: halfway at 2.25.
  EXPECT_NEAR(get(f.evaluate(2.25), Control::kEyeWideL), 0.5f, 1e-5f);
  EXPECT_NEAR(get(f.evaluate(2.25), Control::kSmileL), 0.5f, 1e-5f);
  // The blink shuts wide eyes.
  const FaceState shut = f.evaluate(2.6 + 0.4 * 0.12);
  EXPECT_NEAR(get(shut, Control::kBlinkL), 1.0f, 1e-5f);
  EXPECT_NEAR(get(shut, Control::kEyeWideL), 0.0f, 1e-5f);
  // Weights turn channels off.
  f.speech_weight = 0.0f;
  EXPECT_EQ(get(f.evaluate(1.1), Control::kLipsPressed), 0.0f);
  f.blink_weight = 0.0f;
  EXPECT_EQ(get(f.evaluate(2.6 + 0.05), Control::kBlinkL), 0.0f);
  for (float v : f.evaluate(1.35).controls) {
    EXPECT_GE(v, 0.0f);
    EXPECT_LE(v, 1.0f);
  }
}

// A surprised face opens the jaw; a P, B or M said in surprise still shuts the lips, and the
// jaw comes back to the emotion when the talking stops.
TEST(FaceController, SpeechOwnsTheJawWhileTalking) {
  FaceController f;
  f.set_emotions({{0.0, Emotion::kSurprise, 1.0f, 0.01}});
  lipsync::MouthTrack speech;
  speech.duration_s = 2.0;
  speech.cues = {{0.0, 0.5, S::kX}, {0.5, 0.7, S::kA}, {0.7, 2.0, S::kX}};
  f.set_speech(speech);
  const float surprised_jaw = get(f.evaluate(0.3), Control::kJawOpen);
  EXPECT_GT(surprised_jaw, 0.2f);
  const FaceState a = f.evaluate(0.65);
  EXPECT_EQ(get(a, Control::kJawOpen), 0.0f);
  EXPECT_NEAR(get(a, Control::kLipsPressed), 1.0f, 1e-6f);
  EXPECT_NEAR(get(f.evaluate(1.0), Control::kJawOpen), surprised_jaw, 1e-6f);
}

TEST(FaceController, GazeWithSaccadesAndVisemes) {
  FaceController f;
  f.set_gaze(vec2(10.0f, -5.0f));
  f.set_saccades({{1.0, 0.03, vec2(0.0f), vec2(2.0f, 1.0f)}});
  EXPECT_EQ(f.evaluate(0.5).gaze_deg, vec2(10.0f, -5.0f));
  EXPECT_EQ(f.evaluate(1.5).gaze_deg, vec2(12.0f, -4.0f));
  EXPECT_NEAR(get(f.evaluate(0.5), Control::kLookLeftL), 10.0f / 35.0f, 1e-6f);
  std::vector<Visemes> frames(3);
  frames[1][10] = 1.0f;  // aa at frame 1
  f.set_visemes(frames, 100.0);
  const FaceState s = f.evaluate(0.015);
  ASSERT_TRUE(s.has_visemes);
  EXPECT_NEAR(s.visemes[10], 0.5f, 1e-5f);  // halfway between frames 1 and 2
}

}  // namespace
