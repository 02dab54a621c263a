// Weighted visemes: the right viseme inside a phone, even cross-fades at boundaries, silence
// outside speech, every frame summing to 1.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "anima/lipsync/visemes.h"

namespace {

using namespace anima;
using namespace anima::lipsync;

TEST(Visemes, CrossFadeBetweenPhones) {
  // sil 0-0.2, M 0.2-0.3, AA 0.3-0.5, sil after.
  const std::vector<TimedPhone> phones = {{Phone::kM, 0.2, 0.3}, {Phone::kAA, 0.3, 0.5}};
  const VisemeTrack v = visemes(phones, 0.8);
  ASSERT_EQ(v.frames.size(), 81u);
  for (const auto& f : v.frames) {
    float sum = 0.0f;
    for (float w : f) {
      EXPECT_GE(w, 0.0f);
      sum += w;
    }
    EXPECT_NEAR(sum, 1.0f, 1e-5f);
  }
  auto at = [&](double t, Viseme x) { return v.frames[std::size_t(std::lround(t * 100.0))][std::size_t(x)]; };
  EXPECT_FLOAT_EQ(at(0.1, Viseme::kSil), 1.0f);
  EXPECT_FLOAT_EQ(at(0.25, Viseme::kPP), 1.0f);
  EXPECT_NEAR(at(0.3, Viseme::kPP), 0.5f, 1e-5f);  // the boundary: half each
  EXPECT_NEAR(at(0.3, Viseme::kAA), 0.5f, 1e-5f);
  EXPECT_FLOAT_EQ(at(0.4, Viseme::kAA), 1.0f);
  EXPECT_NEAR(at(0.5, Viseme::kSil), 0.5f, 1e-5f);
  EXPECT_FLOAT_EQ(at(0.7, Viseme::kSil), 1.0f);
  EXPECT_EQ(viseme_of(Phone::kF), Viseme::kFF);
  EXPECT_EQ(viseme_of(Phone::kUW), Viseme::kOU);
  EXPECT_EQ(viseme_name(Viseme::kKK), "kk");
  const auto j = nlohmann::json::parse(to_json(v));
  EXPECT_EQ(j["visemes"].size(), 15u);
  EXPECT_EQ(j["frames"].size(), 81u);
  EXPECT_DOUBLE_EQ(j["frames"][25][1].get<double>(), 1.0);
  // From shapes: D is aa, X silence.
  MouthTrack shapes;
  shapes.duration_s = 0.5;
  shapes.cues = {{0.0, 0.2, MouthShape::kX}, {0.2, 0.4, MouthShape::kD}, {0.4, 0.5, MouthShape::kX}};
  const VisemeTrack s = visemes(shapes);
  EXPECT_FLOAT_EQ(s.frames[30][std::size_t(Viseme::kAA)], 1.0f);
  EXPECT_FLOAT_EQ(s.frames[5][std::size_t(Viseme::kSil)], 1.0f);
}

}  // namespace
