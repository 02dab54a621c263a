// Procedural eyes over ten minutes of simulated time: blinks at human rates and lengths, saccades
// with main-sequence timing, the same for the same seed, gaze angles and lids.
#include <gtest/gtest.h>

#include <cmath>

#include "anima/face/eyes.h"

namespace {

using namespace anima;
using namespace anima::face;

TEST(Eyes, BlinksAtHumanRatesOverTenMinutes) {
  const double minutes = 10.0;
  const auto blinks = schedule_blinks(minutes * 60.0, 42);
  const double rate = double(blinks.size()) / minutes;
  std::printf("%zu blinks in 10 minutes (%.1f per minute)\n", blinks.size(), rate);
  EXPECT_GT(rate, 10.0);  // people blink about 15-20 times a minute at rest
  EXPECT_LT(rate, 25.0);
  double shortest = 1e9, longest = 0.0;
  for (std::size_t i = 0; i < blinks.size(); ++i) {
    EXPECT_GE(blinks[i].duration_s, 0.1 - 1e-12);
    EXPECT_LE(blinks[i].duration_s, 0.15 + 1e-12);
    if (i > 0) {
      const double gap = blinks[i].start_s - blinks[i - 1].start_s;
      shortest = std::min(shortest, gap);
      longest = std::max(longest, gap);
    }
  }
  EXPECT_GE(shortest, 2.0 - 1e-9);
  EXPECT_LE(longest, 10.0 + 1e-9);
  EXPECT_GT(longest - shortest, 3.0);  // varied, not a metronome
  // The lids: open between blinks, shut at the end of the closing phase.
  const Blink& b = blinks[3];
  EXPECT_FLOAT_EQ(blink_amount(blinks, b.start_s - 0.5), 0.0f);
  EXPECT_NEAR(blink_amount(blinks, b.start_s + 0.4 * b.duration_s), 1.0f, 1e-5f);
  EXPECT_GT(blink_amount(blinks, b.start_s + 0.7 * b.duration_s), 0.0f);
  EXPECT_FLOAT_EQ(blink_amount(blinks, b.start_s + b.duration_s + 0.01), 0.0f);
  // Deterministic per seed, different across seeds.
  const auto again = schedule_blinks(minutes * 60.0, 42), other = schedule_blinks(minutes * 60.0, 43);
  ASSERT_EQ(again.size(), blinks.size());
  for (std::size_t i = 0; i < blinks.size(); ++i) EXPECT_EQ(again[i].start_s, blinks[i].start_s);
  EXPECT_NE(other.front().start_s, blinks.front().start_s);
}

TEST(Eyes, SaccadesFollowTheMainSequence) {
  const auto s = schedule_saccades(600.0, 7);
  const double rate = double(s.size()) / 600.0;
  EXPECT_GT(rate, 1.5);  // 2-4 a second at rest
  EXPECT_LT(rate, 5.0);
  for (std::size_t i = 0; i < s.size(); ++i) {
    const float amp = glm::length(s[i].to - s[i].from);
    EXPECT_LE(amp, 12.0f);  // 8 at most, but a jump turned back at the range edge may be clamped onto it
    EXPECT_NEAR(s[i].duration_s, 0.021 + 0.0022 * amp, 1e-9);
    EXPECT_LE(glm::length(s[i].to), 6.0f + 1e-4f);
    if (i > 0) {
      EXPECT_GE(s[i].start_s - (s[i - 1].start_s + s[i - 1].duration_s), 0.2 - 1e-9);  // fixations
    }
  }
  // Between saccades the eyes hold still; during one they move from `from` to `to`.
  const Saccade& a = s[10];
  EXPECT_EQ(saccade_offset(s, a.start_s - 0.05), a.from);
  EXPECT_EQ(saccade_offset(s, a.start_s + a.duration_s + 0.01), a.to);
}

TEST(Eyes, GazeAnglesAndLids) {
  // A head at the origin facing +z, y up: a target up and to its left.
  const vec2 a = look_angles(vec3(0.0f), vec3(0, 0, 1), vec3(0, 1, 0), vec3(1.0f, 1.0f, 2.0f));
  EXPECT_NEAR(a.x, glm::degrees(std::atan2(1.0f, 2.0f)), 1e-3f);
  EXPECT_NEAR(a.y, glm::degrees(std::atan2(1.0f, std::sqrt(5.0f))), 1e-3f);
  const vec2 far = look_angles(vec3(0.0f), vec3(0, 0, 1), vec3(0, 1, 0), vec3(10.0f, -10.0f, 0.1f));
  EXPECT_FLOAT_EQ(far.x, 35.0f);  // clamped to the eyes' range
  EXPECT_FLOAT_EQ(far.y, -30.0f);
  const Controls down = gaze_controls(vec2(0.0f, -30.0f));
  EXPECT_FLOAT_EQ(down[std::size_t(Control::kLookDownL)], 1.0f);
  EXPECT_NEAR(down[std::size_t(Control::kBlinkL)], 0.35f, 1e-6f);  // upper lids follow the eyes down
  // The eye rotation turns forward onto the target direction.
  const vec3 dir = eye_rotation(a, vec3(0, 0, 1), vec3(0, 1, 0)) * vec3(0, 0, 1);
  EXPECT_GT(glm::dot(dir, glm::normalize(vec3(1.0f, 1.0f, 2.0f))), 0.9999f);
}

}  // namespace
