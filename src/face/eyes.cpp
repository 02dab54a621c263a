#include "anima/face/eyes.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <glm/gtc/quaternion.hpp>

namespace anima::face {

namespace {
float smooth(double x) {
  const double t = std::clamp(x, 0.0, 1.0);
  return float(t * t * (3.0 - 2.0 * t));
}
}  // namespace

std::vector<Blink> schedule_blinks(double duration_s, std::uint64_t seed, const BlinkOptions& o) {
  std::mt19937_64 rng(seed);
  std::lognormal_distribution<double> interval(std::log(o.median_interval_s), o.interval_log_sd);
  std::uniform_real_distribution<double> length(o.min_duration_s, o.max_duration_s);
  std::vector<Blink> out;
  // The first blink comes a uniformly random share of an interval in, so that faces started
  // together do not blink together.
  double t = std::uniform_real_distribution<double>(0.2, 1.0)(rng) * o.median_interval_s;
  while (t < duration_s) {
    const Blink b{t, length(rng)};
    out.push_back(b);
    double gap = interval(rng);
    for (int tries = 0; (gap < o.min_interval_s || gap > o.max_interval_s) && tries < 16; ++tries) gap = interval(rng);  // resample: truncated
    gap = std::clamp(gap, o.min_interval_s, o.max_interval_s);
    t += gap;
  }
  return out;
}

float blink_amount(std::span<const Blink> blinks, double t, double closing_share) {
  // The last blink starting at or before t.
  const auto it = std::upper_bound(blinks.begin(), blinks.end(), t, [](double v, const Blink& b) { return v < b.start_s; });
  if (it == blinks.begin()) return 0.0f;
  const Blink& b = *(it - 1);
  const double u = (t - b.start_s) / b.duration_s;
  if (u >= 1.0) return 0.0f;
  return u < closing_share ? smooth(u / closing_share) : 1.0f - smooth((u - closing_share) / (1.0 - closing_share));
}

std::vector<Saccade> schedule_saccades(double duration_s, std::uint64_t seed, const SaccadeOptions& o) {
  std::mt19937_64 rng(seed);
  std::exponential_distribution<double> extra(1.0 / std::max(1e-3, o.mean_fixation_s - o.min_fixation_s));
  std::exponential_distribution<double> size(1.0 / o.mean_amplitude_deg);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * 3.14159265358979);
  std::vector<Saccade> out;
  vec2 at(0.0f);
  double t = 0.0;
  for (;;) {
    t += std::min(o.max_fixation_s, o.min_fixation_s + extra(rng));
    if (t >= duration_s) break;
    const double amp = std::min(o.max_amplitude_deg, size(rng));
    const double dir = angle(rng);
    vec2 to = at + vec2(float(amp * std::cos(dir)), float(amp * std::sin(dir)));
    // Stay near where the eyes are aimed: a jump that would leave the range goes back toward it.
    if (glm::length(to) > o.max_offset_deg) to = at - (to - at);
    if (glm::length(to) > o.max_offset_deg) to *= float(o.max_offset_deg / glm::length(to));
    const double d = 0.021 + 0.0022 * glm::length(to - at);
    out.push_back({t, d, at, to});
    at = to;
    t += d;
  }
  return out;
}

vec2 saccade_offset(std::span<const Saccade> saccades, double t) {
  const auto it = std::upper_bound(saccades.begin(), saccades.end(), t, [](double v, const Saccade& s) { return v < s.start_s; });
  if (it == saccades.begin()) return saccades.empty() ? vec2(0.0f) : saccades.front().from;
  const Saccade& s = *(it - 1);
  return glm::mix(s.from, s.to, smooth((t - s.start_s) / s.duration_s));
}

vec2 look_angles(const vec3& eye, const vec3& forward, const vec3& up, const vec3& target) {
  const vec3 f = glm::normalize(forward);
  const vec3 side = glm::normalize(glm::cross(up, f));  // the head's left
  const vec3 u = glm::cross(f, side);
  const vec3 d = target - eye;
  const float x = glm::dot(d, side), y = glm::dot(d, u), z = glm::dot(d, f);
  // Yaw positive toward the head's left, pitch positive up.
  const float yaw = glm::degrees(std::atan2(x, std::max(z, 1e-4f)));
  const float pitch = glm::degrees(std::atan2(y, std::sqrt(x * x + std::max(z, 1e-4f) * std::max(z, 1e-4f))));
  return {std::clamp(yaw, -35.0f, 35.0f), std::clamp(pitch, -30.0f, 25.0f)};
}

Controls gaze_controls(const vec2& a) {
  Controls c{};
  const float left = std::clamp(a.x / 35.0f, 0.0f, 1.0f), right = std::clamp(-a.x / 35.0f, 0.0f, 1.0f);
  const float up = std::clamp(a.y / 25.0f, 0.0f, 1.0f), down = std::clamp(-a.y / 30.0f, 0.0f, 1.0f);
  c[std::size_t(Control::kLookLeftL)] = c[std::size_t(Control::kLookLeftR)] = left;
  c[std::size_t(Control::kLookRightL)] = c[std::size_t(Control::kLookRightR)] = right;
  c[std::size_t(Control::kLookUpL)] = c[std::size_t(Control::kLookUpR)] = up;
  c[std::size_t(Control::kLookDownL)] = c[std::size_t(Control::kLookDownR)] = down;
  c[std::size_t(Control::kBlinkL)] = c[std::size_t(Control::kBlinkR)] = 0.35f * down;  // the upper lids follow the eyes down
  c[std::size_t(Control::kEyeWideL)] = c[std::size_t(Control::kEyeWideR)] = 0.3f * up;
  return c;
}

quat eye_rotation(const vec2& a, const vec3& forward, const vec3& up) {
  const vec3 f = glm::normalize(forward);
  const vec3 side = glm::normalize(glm::cross(up, f));
  const vec3 u = glm::cross(f, side);
  return glm::angleAxis(glm::radians(a.x), u) * glm::angleAxis(-glm::radians(a.y), side);
}

}  // namespace anima::face
