// Scoring on hand-made tracks whose scores are known.
#include <gtest/gtest.h>

#include "anima/lipsync/score.h"

namespace {

using namespace anima;
using namespace anima::lipsync;
using S = MouthShape;

MouthTrack track(std::initializer_list<std::pair<S, double>> shapes, double start = 0.0) {
  MouthTrack t;
  for (const auto& [s, d] : shapes) {
    t.cues.push_back({start, start + d, s});
    start += d;
  }
  t.duration_s = start;
  return normalized(t);
}

MouthTrack shifted(const MouthTrack& t, double by) {
  MouthTrack out;
  out.duration_s = t.duration_s;
  for (MouthCue c : t.cues) {
    c.start_s = c.start_s == 0.0 ? 0.0 : c.start_s + by;
    c.end_s = c.end_s == t.duration_s ? t.duration_s : c.end_s + by;
    out.cues.push_back(c);
  }
  return normalized(out);
}

const MouthTrack kTruth = track({{S::kX, 0.2}, {S::kB, 0.2}, {S::kD, 0.2}, {S::kA, 0.1}, {S::kC, 0.2}, {S::kB, 0.3}, {S::kX, 0.2}});

TEST(Score, IdenticalTracksScoreOne) {
  const Score s = score(kTruth, kTruth);
  EXPECT_EQ(s.frames, 100);  // 1.0 s of speech
  EXPECT_DOUBLE_EQ(s.accuracy, 1.0);
  EXPECT_DOUBLE_EQ(s.kappa, 1.0);
  EXPECT_DOUBLE_EQ(s.tolerant_accuracy, 1.0);
  EXPECT_EQ(s.closed_lips, 1);
  EXPECT_DOUBLE_EQ(s.closed_lips_hit, 1.0);
  EXPECT_EQ(s.closures_shown, 1);
  EXPECT_DOUBLE_EQ(s.closures_right, 1.0);
}

TEST(Score, ClosuresWhereTheSpeechHasNoneAreCounted) {
  // The truth's one closure is at 0.6-0.7 s; the output adds one in the last B (1.1-1.15 s) and
  // one just outside the true one's 20 ms window (0.73-0.76 s).
  const MouthTrack out = track({{S::kX, 0.2}, {S::kB, 0.2}, {S::kD, 0.2}, {S::kA, 0.1}, {S::kC, 0.03}, {S::kA, 0.03}, {S::kC, 0.14},
                                {S::kB, 0.2}, {S::kA, 0.05}, {S::kB, 0.05}, {S::kX, 0.2}});
  const Score s = score(kTruth, out);
  EXPECT_EQ(s.closures_shown, 3);
  EXPECT_NEAR(s.closures_right, 1.0 / 3.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.closed_lips_hit, 1.0);  // the true one is still shown
  EXPECT_DOUBLE_EQ(score(kTruth, constant_track(kTruth, S::kB)).closures_right, 1.0);  // none shown: none wrong
}

TEST(Score, ShiftedTracksLoseExactlyTheShiftedFrames) {
  // 30 ms late: at each of the 5 changes inside speech 3 frames are wrong (the first change, from X,
  // makes 3 frames of X where the truth speaks): 15 of 100.
  const Score late = score(kTruth, shifted(kTruth, 0.03));
  EXPECT_NEAR(late.accuracy, 0.85, 1e-9);
  EXPECT_DOUBLE_EQ(late.tolerant_accuracy, 1.0);  // every late shape is the truth's 30 ms earlier
  EXPECT_DOUBLE_EQ(late.closed_lips_hit, 1.0);
  // 100 ms late: half the frames wrong and many beyond the tolerance; the closure (0.7-0.8 s
  // against the true 0.6-0.7 s) still touches the true one's 20 ms window, at 130 ms it does not.
  const Score very_late = score(kTruth, shifted(kTruth, 0.1));
  EXPECT_NEAR(very_late.accuracy, 0.5, 1e-9);
  EXPECT_LT(very_late.tolerant_accuracy, 0.75);
  EXPECT_DOUBLE_EQ(very_late.closed_lips_hit, 1.0);
  const Score missed = score(kTruth, shifted(kTruth, 0.13));
  EXPECT_DOUBLE_EQ(missed.closed_lips_hit, 0.0);
  EXPECT_DOUBLE_EQ(missed.closures_right, 0.0);
}

TEST(Score, ConstantShapesHaveNoAgreementBeyondChance) {
  const MouthTrack b = constant_track(kTruth, S::kB);
  const Score s = score(kTruth, b);
  EXPECT_NEAR(s.accuracy, 0.5, 1e-9);  // B is 0.5 s of the 1.0 s of speech
  EXPECT_NEAR(s.kappa, 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(s.closed_lips_hit, 0.0);
  // Silence is not scored: output errors where the truth rests cost nothing.
  MouthTrack noisy = kTruth;
  noisy.cues.front().shape = S::kD;
  EXPECT_DOUBLE_EQ(score(kTruth, noisy).accuracy, 1.0);
}

TEST(Score, KappaByHand) {
  // Truth half B half C; the output gets all B and half of C right (the other half said B):
  // p_o = 0.75, p_e = 0.5 * 0.75 + 0.5 * 0.25 = 0.5, kappa = 0.5.
  const MouthTrack truth = track({{S::kB, 0.5}, {S::kC, 0.5}});
  const MouthTrack out = track({{S::kB, 0.75}, {S::kC, 0.25}});
  const Score s = score(truth, out);
  EXPECT_NEAR(s.accuracy, 0.75, 1e-9);
  EXPECT_NEAR(s.kappa, 0.5, 1e-9);
}

}  // namespace
