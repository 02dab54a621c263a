#include "anima/lipsync/burst.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace anima::lipsync {

double burst_centroid_hz(const Audio& a, double start_s, double end_s) {
  const int rate = a.sample_rate, n = static_cast<int>(a.samples.size());
  if (rate <= 0 || n == 0 || !std::isfinite(start_s) || !std::isfinite(end_s) || end_s < start_s) return 0.0;
  start_s = std::max(start_s, 0.0);
  end_s = std::min(end_s, a.duration_s());
  if (start_s >= a.duration_s()) return 0.0;
  // Level in dB over 5 ms from t.
  const int level_window = std::max(1, rate / 200);
  auto level = [&](double t) {
    const int from = static_cast<int>(std::floor(t * rate));
    double e = 0.0;
    for (int k = std::max(0, from); k < std::min(n, from + level_window); ++k) e += double(a.samples[std::size_t(k)]) * a.samples[std::size_t(k)];
    return 10.0 * std::log10(e / level_window + 1e-12);
  };
  double sharpest = -1e9, release = start_s;
  for (double t = start_s; t < end_s + 0.01; t += 0.0025)
    if (const double rise = level(t) - level(t - 0.005); rise > sharpest) sharpest = rise, release = t;
  // A Hann-windowed 15 ms DFT at 256 frequencies (the burst is short: no FFT needed).
  constexpr int kBins = 256;
  const int window = std::max(2, static_cast<int>(0.015 * rate)), from = static_cast<int>(std::floor(release * rate));
  double moment = 0.0, power = 0.0;
  for (int f = 1; f < kBins / 2; ++f) {
    const double hz = double(f) * rate / kBins;
    if (hz < 500.0 || hz > 8000.0) continue;
    double re = 0.0, im = 0.0;
    for (int k = 0; k < window; ++k) {
      const int i = from + k;
      if (i < 0 || i >= n) continue;
      const double v = a.samples[std::size_t(i)] * (0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * k / (window - 1)));
      const double phase = 2.0 * std::numbers::pi * f * k / kBins;
      re += v * std::cos(phase);
      im -= v * std::sin(phase);
    }
    moment += hz * (re * re + im * im);
    power += re * re + im * im;
  }
  return power > 1e-12 ? moment / power : 0.0;
}

}  // namespace anima::lipsync
