// The animation rules on phone sequences whose right answer is known: closures shown, tweens,
// anticipation, pauses, minimum durations; and on random sequences, the invariants.
#include <gtest/gtest.h>

#include <random>

#include "anima/lipsync/phones.h"

namespace {

using namespace anima;
using namespace anima::lipsync;
using S = MouthShape;

std::vector<TimedPhone> timed(std::initializer_list<std::pair<Phone, double>> phones, double start = 0.0) {
  std::vector<TimedPhone> out;
  for (const auto& [p, d] : phones) {
    out.push_back({p, start, start + d});
    start += d;
  }
  return out;
}

TEST(Phones, NamesAndTargets) {
  EXPECT_EQ(phone_from_name("ah0"), Phone::kAH);
  EXPECT_EQ(phone_from_name("AY1"), Phone::kAY);
  EXPECT_EQ(phone_from_name("zh"), Phone::kZH);
  EXPECT_EQ(phone_from_name("SIL"), Phone::kSilence);
  EXPECT_EQ(phone_from_name("+NSN+"), Phone::kSilence);
  EXPECT_FALSE(phone_from_name("XX").has_value());
  for (int i = 0; i < int(Phone::kCount); ++i) EXPECT_EQ(phone_from_name(phone_name(Phone(i))), Phone(i));
  EXPECT_EQ(target_shape(Phone::kM), S::kA);
  EXPECT_EQ(target_shape(Phone::kV), S::kG);
  EXPECT_EQ(target_shape(Phone::kAA), S::kD);
  EXPECT_EQ(target_shape(Phone::kUW), S::kF);
  EXPECT_EQ(glide_shape(Phone::kOW), S::kF);
  EXPECT_TRUE(is_vowel(Phone::kUW));
  EXPECT_FALSE(is_vowel(Phone::kW));
}

TEST(Phones, BobShowsBothClosuresWithTweensAroundTheOpenVowel) {
  // sil B AA B sil: closed, (C) wide open (C), closed.
  const auto phones = timed({{Phone::kSilence, 0.2}, {Phone::kB, 0.03}, {Phone::kAA, 0.25}, {Phone::kB, 0.03}, {Phone::kSilence, 0.3}});
  const MouthTrack t = animate(phones, 0.81);
  ASSERT_TRUE(t.validate().has_value());
  std::string shapes;
  for (const MouthCue& c : t.cues) shapes += shape_letter(c.shape);
  EXPECT_EQ(shapes, "XACDCAX");
  for (const MouthCue& c : t.cues)
    if (c.shape == S::kA) {
      EXPECT_GE(c.end_s - c.start_s, 0.05 - 1e-9);  // 30 ms phones shown for 50 ms
    }
  // The first closure is centred on its phone.
  EXPECT_NEAR(0.5 * (t.cues[1].start_s + t.cues[1].end_s), 0.215, 1e-6);
}

TEST(Phones, VowelsAreAnticipatedAndShortPausesStayOpen) {
  // S (B) then AE (C): C starts 40 ms before the vowel sounds.
  const auto phones = timed({{Phone::kS, 0.2}, {Phone::kAE, 0.2}, {Phone::kSilence, 0.1}, {Phone::kT, 0.2}, {Phone::kSilence, 0.4}, {Phone::kT, 0.2}});
  const MouthTrack t = animate(phones, 1.3);
  EXPECT_EQ(t.at(0.15), S::kB);
  EXPECT_EQ(t.at(0.17), S::kC);  // anticipated
  EXPECT_EQ(t.at(0.45), S::kB);  // a 0.1 s pause inside speech: not a full close
  EXPECT_EQ(t.at(0.85), S::kX);  // a 0.4 s pause: rest
}

TEST(Phones, BackConsonantsTakeTheirVowelsColour) {
  // HH before AA opens wide already; K between two open vowels keeps the jaw open (C).
  const MouthTrack hh = animate(timed({{Phone::kHH, 0.1}, {Phone::kAA, 0.2}}), 0.3);
  EXPECT_EQ(hh.at(0.03), S::kD);
  const MouthTrack k = animate(timed({{Phone::kAA, 0.2}, {Phone::kK, 0.08}, {Phone::kAE, 0.2}}), 0.48);
  EXPECT_EQ(k.at(0.24), S::kC);
  const MouthTrack k2 = animate(timed({{Phone::kIY, 0.2}, {Phone::kK, 0.08}, {Phone::kUW, 0.2}}), 0.48);
  EXPECT_EQ(k2.at(0.2), S::kB);
}

TEST(Phones, RandomSequencesKeepTheInvariants) {
  std::mt19937 rng(11);
  AnimationOptions o;
  for (int run = 0; run < 300; ++run) {
    std::vector<TimedPhone> phones;
    double t = std::uniform_real_distribution<double>(0.0, 0.3)(rng);
    const int n = std::uniform_int_distribution<int>(1, 40)(rng);
    for (int i = 0; i < n; ++i) {
      const Phone p = Phone(std::uniform_int_distribution<int>(0, int(Phone::kCount) - 1)(rng));
      const double d = std::uniform_real_distribution<double>(0.01, 0.25)(rng);
      phones.push_back({p, t, t + d});
      t += d + (rng() % 4 == 0 ? std::uniform_real_distribution<double>(0.0, 0.3)(rng) : 0.0);
    }
    const double duration = t + 0.2;
    const MouthTrack track = animate(phones, duration, o);
    ASSERT_TRUE(track.validate().has_value()) << track.validate().error().message();
    ASSERT_FALSE(track.cues.empty());
    EXPECT_DOUBLE_EQ(track.cues.front().start_s, 0.0);
    EXPECT_NEAR(track.cues.back().end_s, duration, 1e-9);
    for (std::size_t i = 0; i < track.cues.size(); ++i) {
      const MouthCue& c = track.cues[i];
      if (i > 0) {
        EXPECT_NE(c.shape, track.cues[i - 1].shape);  // merged
      }
      // Nothing flickers: every shape lasts a tween at least (closures are at least 25 ms even
      // when squeezed between two short neighbours).
      EXPECT_GE(c.end_s - c.start_s, std::min(o.tween_s, 0.025) - 1e-9) << run << " cue " << i;
    }
    // Every P/B/M shows closed lips somewhere on it.
    for (const TimedPhone& p : phones) {
      if (target_shape(p.phone) != S::kA) continue;
      bool shown = false;
      for (const MouthCue& c : track.cues) shown |= c.shape == S::kA && c.start_s < p.end_s + 0.025 && c.end_s > p.start_s - 0.025;
      EXPECT_TRUE(shown) << run << " " << phone_name(p.phone) << " at " << p.start_s;
    }
  }
}

}  // namespace
