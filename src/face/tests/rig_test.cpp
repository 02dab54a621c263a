// Rigs from target names: ARKit's blend shapes, Oculus visemes, the procedural head's names.
#include <gtest/gtest.h>

#include "anima/face/expression.h"
#include "anima/face/rig.h"

namespace {

using namespace anima;
using namespace anima::face;

TEST(FaceRig, ArkitNamesMapToControls) {
  const std::vector<std::string> names = {"jawOpen", "mouthSmileLeft", "mouthSmileRight", "eyeBlinkLeft", "eyeBlinkRight", "mouthStretchLeft",
                                          "mouthStretchRight", "blendShape1.browInnerUp", "eyeLookInLeft", "cheekPuff"};
  const FaceRig rig = rig_from_names(names);
  EXPECT_EQ(rig.target_count, names.size());
  ASSERT_EQ(rig.unmatched.size(), 1u);
  EXPECT_EQ(rig.unmatched[0], "cheekPuff");
  EXPECT_FALSE(rig.has_visemes());
  Controls c{};
  c[std::size_t(Control::kJawOpen)] = 0.5f;
  c[std::size_t(Control::kLipsWide)] = 0.25f;
  c[std::size_t(Control::kBlinkR)] = 1.0f;
  c[std::size_t(Control::kLookRightL)] = 0.7f;  // the left eye turning right is ARKit's "in"
  std::vector<float> w(names.size());
  rig.apply(c, nullptr, w);
  EXPECT_FLOAT_EQ(w[0], 0.5f);
  EXPECT_FLOAT_EQ(w[4], 1.0f);
  EXPECT_FLOAT_EQ(w[3], 0.0f);
  EXPECT_FLOAT_EQ(w[5], 0.25f);  // lips_wide drives both stretches
  EXPECT_FLOAT_EQ(w[6], 0.25f);
  EXPECT_FLOAT_EQ(w[8], 0.7f);
  EXPECT_FLOAT_EQ(w[9], 0.0f);
}

TEST(FaceRig, OculusVisemeRigsAreDrivenByVisemes) {
  const std::vector<std::string> names = {"viseme_sil", "viseme_PP", "viseme_FF", "viseme_TH", "viseme_DD", "viseme_kk", "viseme_CH", "viseme_SS",
                                          "viseme_nn", "viseme_RR", "viseme_aa", "viseme_E", "viseme_I", "viseme_O", "viseme_U", "eyeBlinkLeft", "jawOpen"};
  const FaceRig rig = rig_from_names(names);
  // Oculus's own names for the last three are I, O, U; "ih", "oh", "ou" are Meta's current ones.
  EXPECT_TRUE(rig.has_visemes());
  EXPECT_EQ(rig.viseme_targets[1], 1);
  EXPECT_EQ(rig.viseme_targets[10], 10);
  Visemes v{};
  v[10] = 0.75f;  // aa
  Controls c{};
  c[std::size_t(Control::kJawOpen)] = 1.0f;  // ignored: the visemes carry the mouth
  c[std::size_t(Control::kBlinkL)] = 0.5f;
  std::vector<float> w(names.size());
  rig.apply(c, &v, w);
  EXPECT_FLOAT_EQ(w[10], 0.75f);
  EXPECT_FLOAT_EQ(w[16], 0.0f);
  EXPECT_FLOAT_EQ(w[15], 0.5f);
}

TEST(FaceRig, ProceduralNamesAndExpressions) {
  std::vector<std::string> names;
  for (int i = 0; i < kControlCount; ++i) names.emplace_back(control_name(Control(i)));
  const FaceRig rig = rig_from_names(names);
  EXPECT_EQ(rig.mapped_controls(), std::size_t(kControlCount));
  EXPECT_TRUE(rig.unmatched.empty());
  // The expressions ask for what they should: a smile lifts both corners, anger lowers the brows,
  // surprise opens the jaw and widens the eyes; speech shapes: A presses the lips, D opens wide.
  const Controls smile = emotion_controls(Emotion::kSmile);
  EXPECT_GT(smile[std::size_t(Control::kSmileL)], 0.9f);
  EXPECT_GT(smile[std::size_t(Control::kSmileR)], 0.9f);
  EXPECT_EQ(smile[std::size_t(Control::kFrownL)], 0.0f);
  EXPECT_GT(emotion_controls(Emotion::kAnger)[std::size_t(Control::kBrowDownL)], 0.9f);
  const Controls surprise = emotion_controls(Emotion::kSurprise, 0.5f);
  EXPECT_FLOAT_EQ(surprise[std::size_t(Control::kEyeWideL)], 0.5f);
  EXPECT_GT(surprise[std::size_t(Control::kJawOpen)], 0.2f);
  for (float v : emotion_controls(Emotion::kNeutral)) EXPECT_EQ(v, 0.0f);
  EXPECT_FLOAT_EQ(mouth_controls(lipsync::MouthShape::kA)[std::size_t(Control::kLipsPressed)], 1.0f);
  EXPECT_GT(mouth_controls(lipsync::MouthShape::kD)[std::size_t(Control::kJawOpen)], mouth_controls(lipsync::MouthShape::kC)[std::size_t(Control::kJawOpen)]);
  Visemes v{};
  v[14] = 1.0f;  // ou
  EXPECT_FLOAT_EQ(viseme_controls(v)[std::size_t(Control::kLipsRound)], 1.0f);
}

}  // namespace
