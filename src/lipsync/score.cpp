#include "anima/lipsync/score.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace anima::lipsync {

Score score(const MouthTrack& truth, const MouthTrack& output, const ScoreOptions& o) {
  Score s;
  const double frame = o.frame_s > 0.0 ? o.frame_s : 0.01;
  const int n = static_cast<int>(std::floor(truth.duration_s / frame + 1e-9));
  const int reach = static_cast<int>(std::lround(o.tolerance_s / frame));
  std::vector<MouthShape> t(std::size_t(std::max(n, 0))), out(t.size());
  for (int i = 0; i < n; ++i) {
    const double centre = (i + 0.5) * frame;
    t[std::size_t(i)] = truth.at(centre);
    out[std::size_t(i)] = output.at(centre);
  }
  std::array<double, kMouthShapeCount> truth_count{}, out_count{};
  int right = 0, tolerant = 0;
  for (int i = 0; i < n; ++i) {
    const MouthShape want = t[std::size_t(i)], got = out[std::size_t(i)];
    if (want == MouthShape::kX) continue;
    ++s.frames;
    truth_count[std::size_t(want)] += 1;
    out_count[std::size_t(got)] += 1;
    if (got == want) ++right;
    bool near = false;
    for (int k = std::max(0, i - reach); k <= std::min(n - 1, i + reach) && !near; ++k) near = t[std::size_t(k)] == got;
    if (near) ++tolerant;
  }
  if (s.frames > 0) {
    const double f = s.frames;
    s.accuracy = right / f;
    s.tolerant_accuracy = tolerant / f;
    double chance = 0.0;
    for (int k = 0; k < kMouthShapeCount; ++k) chance += (truth_count[std::size_t(k)] / f) * (out_count[std::size_t(k)] / f);
    s.kappa = chance < 1.0 ? (s.accuracy - chance) / (1.0 - chance) : (s.accuracy == 1.0 ? 1.0 : 0.0);
  }
  // Closed lips: every true A cue, hit when the output shows A anywhere within the window.
  int hit = 0;
  for (const MouthCue& c : truth.cues) {
    if (c.shape != MouthShape::kA) continue;
    ++s.closed_lips;
    const double a = c.start_s - o.closed_window_s, b = c.end_s + o.closed_window_s;
    for (const MouthCue& d : output.cues)
      if (d.shape == MouthShape::kA && d.start_s < b && d.end_s > a) {
        ++hit;
        break;
      }
  }
  s.closed_lips_hit = s.closed_lips > 0 ? double(hit) / s.closed_lips : 1.0;
  int right_closures = 0;
  for (const MouthCue& d : output.cues) {
    if (d.shape != MouthShape::kA) continue;
    ++s.closures_shown;
    for (const MouthCue& c : truth.cues)
      if (c.shape == MouthShape::kA && c.start_s - o.closed_window_s < d.end_s && c.end_s + o.closed_window_s > d.start_s) {
        ++right_closures;
        break;
      }
  }
  s.closures_right = s.closures_shown > 0 ? double(right_closures) / s.closures_shown : 1.0;
  return s;
}

MouthTrack constant_track(const MouthTrack& truth, MouthShape shape) {
  MouthTrack out;
  out.duration_s = truth.duration_s;
  out.sound_file = truth.sound_file;
  for (const MouthCue& c : truth.cues) out.cues.push_back({c.start_s, c.end_s, c.shape == MouthShape::kX ? MouthShape::kX : shape});
  return normalized(std::move(out));
}

}  // namespace anima::lipsync
