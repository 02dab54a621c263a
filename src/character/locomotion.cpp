// Stick to locomotion: dead zone, smoothing, gait with hysteresis, limited turns, jumps.
#include "anima/character/locomotion.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace anima::character {

namespace {

constexpr float kPi = 3.14159265358979f;

Status check(float v, float lo, float hi, const char* field) {
  if (!std::isfinite(v) || v < lo || v > hi)
    return make_error(std::string(field) + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (it is " +
                          std::to_string(v) + ")",
                      field);
  return ok();
}

}  // namespace

const char* to_string(Gait g) {
  switch (g) {
    case Gait::kIdle: return "idle";
    case Gait::kWalk: return "walk";
    case Gait::kRun: return "run";
  }
  return "?";
}

Status validate(const LocomotionSettings& s) {
  ANIMA_CHECK(check(s.stick.dead_zone, 0.0f, 0.9f, "stick.dead_zone"));
  ANIMA_CHECK(check(s.stick.rise_per_s, 0.01f, 1e4f, "stick.rise_per_s"));
  ANIMA_CHECK(check(s.stick.fall_per_s, 0.01f, 1e4f, "stick.fall_per_s"));
  ANIMA_CHECK(check(s.stick.turn_rate_dps, 1.0f, 1e5f, "stick.turn_rate_dps"));
  ANIMA_CHECK(check(s.stick.turn_in_place_deg, 0.0f, 180.0f, "stick.turn_in_place_deg"));
  ANIMA_CHECK(check(s.stick.pivot_deg, 0.0f, 180.0f, "stick.pivot_deg"));
  ANIMA_CHECK(check(s.stick.pivot_min_magnitude, 0.0f, 1.0f, "stick.pivot_min_magnitude"));
  ANIMA_CHECK(check(s.gait.start_threshold, 0.0f, 1.0f, "gait.start_threshold"));
  ANIMA_CHECK(check(s.gait.stop_threshold, 0.0f, s.gait.start_threshold, "gait.stop_threshold"));
  ANIMA_CHECK(check(s.gait.run_enter, s.gait.start_threshold, 1.0f, "gait.run_enter"));
  ANIMA_CHECK(check(s.gait.run_exit, s.gait.start_threshold, s.gait.run_enter, "gait.run_exit"));
  ANIMA_CHECK(check(s.gait.walk_min_mps, 0.0f, 100.0f, "gait.walk_min_mps"));
  ANIMA_CHECK(check(s.gait.walk_max_mps, s.gait.walk_min_mps, 100.0f, "gait.walk_max_mps"));
  ANIMA_CHECK(check(s.gait.run_mps, s.gait.walk_max_mps, 100.0f, "gait.run_mps"));
  ANIMA_CHECK(check(s.gait.accel_mps2, 0.1f, 1e4f, "gait.accel_mps2"));
  ANIMA_CHECK(check(s.gait.decel_mps2, 0.1f, 1e4f, "gait.decel_mps2"));
  ANIMA_CHECK(check(s.jump.anticipation_s, 0.0f, 5.0f, "jump.anticipation_s"));
  ANIMA_CHECK(check(s.jump.cooldown_s, 0.0f, 5.0f, "jump.cooldown_s"));
  return ok();
}

float yaw_difference(float from, float to) {
  float d = std::fmod(to - from, 2.0f * kPi);
  if (d <= -kPi) d += 2.0f * kPi;
  if (d > kPi) d -= 2.0f * kPi;
  return d;
}

LocomotionOutput step_locomotion(const LocomotionSettings& s, LocomotionState& st, const LocomotionInput& in, float dt,
                                 float walk_clip_mps) {
  LocomotionOutput out;
  if (!std::isfinite(dt) || dt < 0.0f) dt = 0.0f;
  // The stick: inside the unit disc, the dead zone cut out and the rest rescaled.
  vec2 stick = std::isfinite(in.stick.x) && std::isfinite(in.stick.y) ? in.stick : vec2(0.0f);
  const float raw = std::min(1.0f, glm::length(stick));
  const float dz = s.stick.dead_zone;
  const bool active = raw > dz;
  const float target = active ? (raw - dz) / (1.0f - dz) : 0.0f;
  // Smoothed magnitude: rate-limited toward the stick.
  if (target > st.magnitude)
    st.magnitude = std::min(target, st.magnitude + s.stick.rise_per_s * dt);
  else
    st.magnitude = std::max(target, st.magnitude - s.stick.fall_per_s * dt);
  const float m = st.magnitude;
  // Gait, with hysteresis.
  const GaitSettings& g = s.gait;
  const Gait before = st.gait;
  switch (st.gait) {
    case Gait::kIdle:
      if (m > g.start_threshold) st.gait = m > g.run_enter ? Gait::kRun : Gait::kWalk;
      break;
    case Gait::kWalk:
      if (m < g.stop_threshold) st.gait = Gait::kIdle;
      else if (m > g.run_enter) st.gait = Gait::kRun;
      break;
    case Gait::kRun:
      if (m < g.stop_threshold) st.gait = Gait::kIdle;
      else if (m < g.run_exit) st.gait = Gait::kWalk;
      break;
  }
  // Direction: the stick in the view's frame (x right, y forward; the character's right is -x
  // in world space, as it faces +z with its left at +x).
  const float view = std::isfinite(in.view_yaw_rad) ? in.view_yaw_rad : 0.0f;
  if (active) out.turn_rad = yaw_difference(st.heading_rad, view + std::atan2(-stick.x, stick.y));
  const float turn_deg = std::abs(out.turn_rad) * 180.0f / kPi;
  // Standing with the stick far from the facing: turn in place first (stay idle), then go.
  out.turn_in_place = active && before == Gait::kIdle && turn_deg > s.stick.turn_in_place_deg;
  if (out.turn_in_place) st.gait = Gait::kIdle;
  out.pivot = active && st.gait != Gait::kIdle && m >= s.stick.pivot_min_magnitude && turn_deg > s.stick.pivot_deg;
  // The heading follows the stick at the limited rate (moving, or turning in place).
  if (active && (st.gait != Gait::kIdle || out.turn_in_place)) {
    const float limit = s.stick.turn_rate_dps * kPi / 180.0f * dt;
    out.turned_rad = std::clamp(out.turn_rad, -limit, limit);
    st.heading_rad = yaw_difference(0.0f, st.heading_rad + out.turned_rad);
  }
  out.heading_rad = st.heading_rad;
  out.gait = st.gait;
  out.magnitude = m;
  float target_speed = 0.0f;
  switch (st.gait) {
    case Gait::kIdle: target_speed = 0.0f; break;
    case Gait::kWalk: {
      const float u = std::clamp((m - g.start_threshold) / std::max(1e-6f, g.run_enter - g.start_threshold), 0.0f, 1.0f);
      target_speed = g.walk_min_mps + (g.walk_max_mps - g.walk_min_mps) * u;
      break;
    }
    case Gait::kRun: target_speed = g.run_mps; break;
  }
  // Starting from rest, the walk's slowest speed at once (so the first frame already moves);
  // otherwise within the acceleration limits.
  if (st.speed_mps == 0.0f && target_speed > 0.0f) st.speed_mps = std::min(target_speed, g.walk_min_mps);
  if (target_speed > st.speed_mps)
    st.speed_mps = std::min(target_speed, st.speed_mps + g.accel_mps2 * dt);
  else
    st.speed_mps = std::max(target_speed, st.speed_mps - g.decel_mps2 * dt);
  out.speed_mps = st.speed_mps;
  // Slower than the walk clip: the walk plays slower; faster walks blend toward the run instead.
  out.walk_rate = walk_clip_mps > 0.0f ? std::min(1.0f, out.speed_mps / walk_clip_mps) : 1.0f;
  // Jump: a press on the ground (not just after a landing) starts the anticipation; lift-off
  // when it runs out (at once with no anticipation).
  st.since_landing_s = st.grounded ? st.since_landing_s + dt : 0.0f;
  const bool pressed = in.jump && !st.jump_was_held;
  st.jump_was_held = in.jump;
  if (pressed && st.grounded && !st.jump_pending && st.since_landing_s >= s.jump.cooldown_s) {
    st.jump_pending = true;
    st.jump_timer_s = s.jump.anticipation_s;
    out.jump_pressed = true;
  } else if (st.jump_pending) {
    st.jump_timer_s -= dt;
  }
  if (st.jump_pending && st.jump_timer_s <= 1e-6f) {
    out.lift_off = true;
    st.jump_pending = false;
  }
  return out;
}

}  // namespace anima::character
