#pragma once
// Playback arithmetic shared by everything that plays clips on an unwrapped timeline (the
// controller's tracks, the animation graph's states): where a playback time lands inside the
// clip, which events a stretch of playback crosses, and the root motion between two times.
// Playback times are unwrapped seconds (double); the mode maps them into [0, duration].

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "anima/clip/clip.h"
#include "anima/core/math.h"

namespace anima::mixer {

enum class PlaybackMode : std::uint8_t { kLoop = 0, kClamp = 1, kPingPong = 2 };
const char* to_string(PlaybackMode m);

// A playback time inside the clip. `cycle` is the index of the loop (or ping-pong period) it
// falls in, so that callers accumulating per cycle (root motion) split time as the mapping does.
struct MappedTime {
  double position = 0.0;
  double cycle = 0.0;
  bool mirrored = false;  // second half of a ping-pong period: the clip plays backwards there
};
MappedTime map_time(double t, double duration, PlaybackMode mode);

// Root motion: the root joint's horizontal (x, z) translation and its yaw (radians about +y),
// expressed in the root's heading frame where the motion starts (the frame rotated by the
// root's yaw). Apply as position += R_y(character_yaw) * translation; character_yaw += yaw_rad.
struct RootMotion {
  vec3 translation{0.0f};  // y is always 0
  float yaw_rad = 0.0f;
};

// The root's motion playing from t0 to t1 (unwrapped) in a clip of `duration`, given the root
// joint's local transform sampled at both times (root_t0, root_t1) and at the clip's ends.
// Loops compose one cycle's motion per wrap (exactly, for any span and direction: four loops of
// a quarter turn come back to the start); clamp stops at the ends; ping-pong goes back and forth.
RootMotion root_motion_between(const Transform& root_t0, const Transform& root_t1, double t0, double t1, double duration,
                               PlaybackMode mode, const Transform& clip_begin, const Transform& clip_end);

// Calls emit(event_index, backwards) once for every instant playback crosses an event going
// from playback time a to b: forward playback (b > a) fires the instants in (a, b], backward
// playback those in [b, a), in playback order; loops and ping-pong turns repeat the events per
// cycle (an event exactly at a turn fires once). `events` are sorted by time inside
// [0, duration]. At most `budget` calls; the crossings beyond it are counted, whole cycles
// without walking them, and the count is returned. No allocation.
template <class Emit>
std::size_t for_each_crossed_event(std::span<const ClipEvent> events, double duration, PlaybackMode mode, double a,
                                   double b, std::size_t budget, Emit&& emit) {
  const double d = duration;
  if (events.empty() || !(d > 0.0) || a == b) return 0;
  const bool forward = b > a;
  if (mode == PlaybackMode::kClamp) {
    a = std::clamp(a, 0.0, d);
    b = std::clamp(b, 0.0, d);
  }
  std::size_t emitted = 0, dropped = 0;
  auto out = [&](std::size_t index, bool backwards) {
    if (emitted >= budget) {
      ++dropped;
      return;
    }
    ++emitted;
    emit(index, backwards);
  };
  // Instants of one cycle, in increasing time: k < n: events[k] at base + e; ping-pong also
  // k >= n: events[2n-1-k] mirrored at base + 2d - e (skipped at the turns 0 and d, which the
  // first half already has).
  const std::size_t n = events.size();
  const bool pp = mode == PlaybackMode::kPingPong;
  const double period = mode == PlaybackMode::kClamp ? 0.0 : (pp ? 2.0 * d : d);
  const std::size_t per_cycle = pp ? 2 * n : n;
  auto instant = [&](std::size_t k, double base, std::size_t* index, bool* mirrored) -> double {
    if (k < n) {
      *index = k;
      *mirrored = false;
      return base + events[k].time_s;
    }
    const std::size_t i = 2 * n - 1 - k;
    *index = i;
    *mirrored = true;
    const double e = events[i].time_s;
    if (e <= 0.0 || e >= d) return std::numeric_limits<double>::quiet_NaN();
    return base + 2.0 * d - e;
  };
  const double lo = std::min(a, b), hi = std::max(a, b);
  const double c_first = period > 0.0 ? std::floor(lo / period) : 0.0;
  const double c_last = period > 0.0 ? std::floor(hi / period) : 0.0;
  auto in_range = [&](double x) { return forward ? (x > a && x <= b) : (x >= b && x < a); };
  auto count_valid = [&]() {
    std::size_t c = 0;
    for (std::size_t k = 0; k < per_cycle; ++k) {
      std::size_t idx;
      bool m;
      if (!std::isnan(instant(k, 0.0, &idx, &m))) ++c;
    }
    return c;
  };
  const double cycles = c_last - c_first + 1.0;
  for (double step = 0.0; step < cycles; step += 1.0) {
    const double c = forward ? c_first + step : c_last - step;
    // Normally the budget is what stops the walk; the step limit covers times so large that
    // the instants of a cycle round onto its boundaries and nothing fires.
    const bool capped = emitted >= budget || step > static_cast<double>(budget);
    if (capped && step >= 1.0 && cycles - step > 2.0) {
      // Cycles strictly between the first and the last are whole: count them as dropped and
      // skip to the last one (saturating: absurd steps must not overflow the counter).
      const double skipped = std::min(cycles - step - 1.0, 1e15);
      dropped += static_cast<std::size_t>(skipped) * count_valid();
      step = cycles - 1.0 - 1.0;  // the loop increment lands on the last cycle
      continue;
    }
    const double base = c * period;
    for (std::size_t kk = 0; kk < per_cycle; ++kk) {
      const std::size_t k = forward ? kk : per_cycle - 1 - kk;
      std::size_t idx;
      bool mirrored;
      const double x = instant(k, base, &idx, &mirrored);
      if (std::isnan(x) || !in_range(x)) continue;
      out(idx, mirrored == forward);
    }
  }
  return dropped;
}

}  // namespace anima::mixer
