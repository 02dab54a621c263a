// The procedural head is a face the rig finds by itself: every control maps to one of its
// targets, by name, and the controller's channels drive them.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "anima/face/controller.h"
#include "anima/procedural/head.h"

namespace {

using namespace anima;
using namespace anima::face;

TEST(ProceduralHead, EveryControlFindsItsTarget) {
  auto head = procedural::make_head({1});
  ASSERT_TRUE(head.has_value()) << head.error().what;
  std::vector<std::string> names;
  for (const MorphTarget& t : head->meshes[0].morph_targets) names.push_back(t.name);
  const FaceRig rig = rig_from_names(names);
  EXPECT_TRUE(rig.unmatched.empty()) << rig.unmatched.front();
  EXPECT_FALSE(rig.has_visemes());
  EXPECT_EQ(rig.mapped_controls(), std::size_t(kControlCount));
  for (int c = 0; c < kControlCount; ++c) {
    ASSERT_EQ(rig.targets[std::size_t(c)].size(), 1u) << control_name(Control(c));
    EXPECT_EQ(names[std::size_t(rig.targets[std::size_t(c)][0].first)], control_name(Control(c)));
  }

  // A surprised face saying "m" while blinking: lips pressed, jaw shut, both lids down, brows up.
  FaceController f;
  f.set_emotions({{0.0, Emotion::kSurprise, 1.0f, 0.01}});
  lipsync::MouthTrack speech;
  speech.duration_s = 1.0;
  speech.cues = {{0.0, 0.4, lipsync::MouthShape::kX}, {0.4, 0.6, lipsync::MouthShape::kA}, {0.6, 1.0, lipsync::MouthShape::kX}};
  f.set_speech(speech);
  f.set_blinks({{0.45, 0.12}});
  std::vector<float> w(rig.target_count);
  rig.apply(f.evaluate(0.45 + 0.4 * 0.12).controls, nullptr, w);
  auto weight = [&](const char* name) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return w[i];
    return -1.0f;
  };
  EXPECT_NEAR(weight("lips_pressed"), 1.0f, 1e-5f);
  EXPECT_EQ(weight("jaw_open"), 0.0f);
  EXPECT_NEAR(weight("blink_l"), 1.0f, 1e-5f);
  EXPECT_NEAR(weight("blink_r"), 1.0f, 1e-5f);
  EXPECT_EQ(weight("eye_wide_l"), 0.0f);
  EXPECT_NEAR(weight("brow_inner_up"), 1.0f, 1e-5f);
}

}  // namespace
