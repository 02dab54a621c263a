// The release burst's centre of gravity, on made-up bursts whose answer is known.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "anima/lipsync/burst.h"

namespace {

using namespace anima::lipsync;

// 80 ms of silence (the closure), 15 ms of a tone at `burst_hz`, then 100 ms of a 200 Hz
// "vowel" (below the band the centroid looks at).
Audio stop(double burst_hz, int rate = 16000) {
  Audio a;
  a.sample_rate = rate;
  const int closure = rate * 80 / 1000, burst = rate * 15 / 1000, vowel = rate / 10;
  a.samples.assign(std::size_t(closure), 0.0f);
  for (int k = 0; k < burst; ++k) a.samples.push_back(0.5f * float(std::sin(2.0 * std::numbers::pi * burst_hz * k / rate)));
  for (int k = 0; k < vowel; ++k) a.samples.push_back(0.3f * float(std::sin(2.0 * std::numbers::pi * 200.0 * k / rate)));
  return a;
}

TEST(Burst, CentroidIsTheBurstsFrequency) {
  for (const double hz : {1000.0, 2500.0, 5000.0})
    for (const int rate : {16000, 22050}) {
      // The stop as an aligner would give it: from the closure's start to the release.
      EXPECT_NEAR(burst_centroid_hz(stop(hz, rate), 0.02, 0.08), hz, 0.05 * hz) << hz << " Hz at " << rate;
    }
}

TEST(Burst, SilenceAndBadInputGiveZero) {
  Audio quiet;
  quiet.sample_rate = 16000;
  quiet.samples.assign(4000, 0.0f);
  EXPECT_EQ(burst_centroid_hz(quiet, 0.05, 0.1), 0.0);
  EXPECT_EQ(burst_centroid_hz(Audio{}, 0.0, 0.1), 0.0);
  EXPECT_EQ(burst_centroid_hz(stop(1000.0), 0.1, 0.05), 0.0);  // ends before it starts
  // Past the end of the sound: nothing to read, no crash; spans without an end stay bounded.
  EXPECT_EQ(burst_centroid_hz(stop(1000.0), 5.0, 5.1), 0.0);
  EXPECT_EQ(burst_centroid_hz(stop(1000.0), std::nan(""), 0.1), 0.0);
  EXPECT_EQ(burst_centroid_hz(stop(1000.0), 0.0, INFINITY), 0.0);
  EXPECT_NEAR(burst_centroid_hz(stop(1000.0), -1.0, 0.08), 1000.0, 50.0);
}

}  // namespace
