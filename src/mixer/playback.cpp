#include "anima/mixer/playback.h"

#include <complex>

namespace anima::mixer {

const char* to_string(PlaybackMode m) {
  switch (m) {
    case PlaybackMode::kLoop: return "loop";
    case PlaybackMode::kClamp: return "clamp";
    case PlaybackMode::kPingPong: return "ping-pong";
  }
  return "?";
}

MappedTime map_time(double t, double d, PlaybackMode mode) {
  if (!(d > 0.0)) return {0.0, 0.0, false};
  switch (mode) {
    case PlaybackMode::kClamp: return {std::clamp(t, 0.0, d), 0.0, false};
    case PlaybackMode::kLoop: {
      const double c = std::floor(t / d);
      return {std::clamp(t - c * d, 0.0, d), c, false};
    }
    case PlaybackMode::kPingPong: {
      const double c = std::floor(t / (2.0 * d));
      const double u = std::clamp(t - c * 2.0 * d, 0.0, 2.0 * d);
      return u <= d ? MappedTime{u, c, false} : MappedTime{2.0 * d - u, c, true};
    }
  }
  return {0.0, 0.0, false};
}

RootMotion root_motion_between(const Transform& a, const Transform& b, double t0, double t1, double d,
                               PlaybackMode mode, const Transform& clip_begin, const Transform& clip_end) {
  // Horizontal motion as complex numbers w = z + i x, so that a yaw psi about +y is a product
  // with e^(i psi). A motion (delta, psi) is expressed in the root's heading frame where it
  // starts; motions compose as (d1, p1) then (d2, p2) = (d1 + e^(i p1) d2, p1 + p2).
  RootMotion r;
  if (t0 == t1 || !(d > 0.0)) return r;
  using C = std::complex<double>;
  const MappedTime m0 = map_time(t0, d, mode), m1 = map_time(t1, d, mode);
  auto w_of = [](const Transform& x) { return C(x.translation.z, x.translation.x); };
  // The root's heading as a unit complex number e^(i yaw), from its twist about +y (yaw =
  // 2 atan2(y, w): e^(i yaw) = (w + i y)^2 / |w + i y|^2), so headings need no trigonometry.
  auto heading = [](const Transform& x) {
    const double w = x.rotation.w, y = x.rotation.y, n = w * w + y * y;
    return n > 1e-24 ? C((w * w - y * y) / n, 2.0 * w * y / n) : C(1.0, 0.0);
  };
  struct Motion {
    C delta;
    double yaw;
  };
  // Motion between two clip times: path independent inside the clip (it telescopes).
  auto segment = [&](const Transform& from, const Transform& to) {
    const C ha = heading(from), hb = heading(to);
    const C turn = hb * std::conj(ha);  // e^(i (yaw_b - yaw_a)): its angle is already in (-pi, pi]
    return Motion{std::conj(ha) * (w_of(to) - w_of(from)), std::arg(turn)};
  };
  auto then = [](const Motion& x, const Motion& y) { return Motion{x.delta + std::polar(1.0, x.yaw) * y.delta, x.yaw + y.yaw}; };
  Motion total{};
  if (mode != PlaybackMode::kLoop || m0.cycle == m1.cycle) {
    // Clamp and ping-pong (and a loop inside one cycle) only move along the clip.
    total = segment(a, b);
  } else {
    const bool forward = m1.cycle > m0.cycle;
    const double whole = std::abs(m1.cycle - m0.cycle) - 1.0;  // complete cycles in between
    const Motion cycle = forward ? segment(clip_begin, clip_end) : segment(clip_end, clip_begin);
    // n cycles: delta * sum_k e^(i k psi) = delta * (1 - e^(i n psi)) / (1 - e^(i psi)).
    Motion cycles{C(0.0), whole * cycle.yaw};
    if (whole > 0.0) {
      const C q = std::polar(1.0, cycle.yaw);
      cycles.delta = std::abs(1.0 - q) < 1e-9 ? whole * cycle.delta
                                              : cycle.delta * (1.0 - std::polar(1.0, whole * cycle.yaw)) / (1.0 - q);
    }
    total = then(then(segment(a, forward ? clip_end : clip_begin), cycles),
                 segment(forward ? clip_begin : clip_end, b));
  }
  r.translation = vec3(static_cast<float>(total.delta.imag()), 0.0f, static_cast<float>(total.delta.real()));
  r.yaw_rad = static_cast<float>(total.yaw);
  return r;
}

}  // namespace anima::mixer
