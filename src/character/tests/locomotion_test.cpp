#include <gtest/gtest.h>

#include <cmath>

#include "anima/character/locomotion.h"

namespace anima::character {
namespace {

constexpr float kDt = 1.0f / 60.0f;
constexpr float kPi = 3.14159265358979f;

TEST(Locomotion, TheDeadZoneReadsZeroAndTheRestIsRescaled) {
  LocomotionSettings s;
  LocomotionState st;
  s.stick.rise_per_s = 1e4f;  // no smoothing: see the mapping alone
  LocomotionInput in;
  in.stick = vec2(0.0f, 0.14f);
  EXPECT_EQ(step_locomotion(s, st, in, kDt).magnitude, 0.0f);
  in.stick = vec2(0.0f, 0.15f + 0.85f * 0.5f);
  EXPECT_NEAR(step_locomotion(s, st, in, kDt).magnitude, 0.5f, 1e-5f);
  in.stick = vec2(3.0f, 4.0f);  // clamped to the disc
  EXPECT_NEAR(step_locomotion(s, st, in, kDt).magnitude, 1.0f, 1e-6f);
}

TEST(Locomotion, TheMagnitudeRisesAndFallsAtItsRates) {
  LocomotionSettings s;
  LocomotionState st;
  LocomotionInput in;
  in.stick = vec2(0.0f, 1.0f);
  int frames = 0;
  while (step_locomotion(s, st, in, kDt).magnitude < 1.0f) ++frames;
  EXPECT_NEAR((frames + 1) * kDt, 1.0f / s.stick.rise_per_s, kDt);
  in.stick = vec2(0.0f);
  frames = 0;
  while (step_locomotion(s, st, in, kDt).magnitude > 0.0f) ++frames;
  EXPECT_NEAR((frames + 1) * kDt, 1.0f / s.stick.fall_per_s, kDt);
}

TEST(Locomotion, WalkAndRunSwitchWithHysteresis) {
  LocomotionSettings s;
  s.stick.rise_per_s = s.stick.fall_per_s = 1e4f;
  s.gait.accel_mps2 = s.gait.decel_mps2 = 1e4f;  // the mapping alone (the limit: below)
  LocomotionState st;
  LocomotionInput in;
  auto at = [&](float m) {  // stick giving magnitude m
    in.stick = vec2(0.0f, s.stick.dead_zone + (1.0f - s.stick.dead_zone) * m);
    return step_locomotion(s, st, in, kDt, 1.4f);
  };
  EXPECT_EQ(at(0.015f).gait, Gait::kIdle);
  auto o = at(0.3f);
  EXPECT_EQ(o.gait, Gait::kWalk);
  // The walk speeds up with the stick, linear from walk_min at the start threshold.
  const float u = (0.3f - s.gait.start_threshold) / (s.gait.run_enter - s.gait.start_threshold);
  EXPECT_NEAR(o.speed_mps, s.gait.walk_min_mps + u * (s.gait.walk_max_mps - s.gait.walk_min_mps), 1e-4f);
  EXPECT_NEAR(o.walk_rate, std::min(1.0f, o.speed_mps / 1.4f), 1e-5f);
  EXPECT_LT(o.walk_rate, 1.0f);
  EXPECT_EQ(at(0.79f).gait, Gait::kWalk);
  EXPECT_EQ(at(0.81f).gait, Gait::kRun);
  EXPECT_EQ(at(0.7f).gait, Gait::kRun);   // between exit and enter: stays
  EXPECT_EQ(at(0.66f).gait, Gait::kRun);
  EXPECT_EQ(at(0.64f).gait, Gait::kWalk);
  EXPECT_EQ(at(0.7f).gait, Gait::kWalk);  // and stays a walk until run_enter again
  EXPECT_EQ(at(0.005f).gait, Gait::kIdle);
}

TEST(Locomotion, TheSpeedChangesWithinItsAccelerationLimits) {
  LocomotionSettings s;
  LocomotionState st;
  LocomotionInput in;
  in.stick = vec2(0.0f, 1.0f);
  float prev = 0.0f, fastest = 0.0f;
  int frames = 0;
  for (; frames < 120; ++frames) {
    const auto o = step_locomotion(s, st, in, kDt);
    if (frames > 0) fastest = std::max(fastest, (o.speed_mps - prev) / kDt);
    prev = o.speed_mps;
    if (o.speed_mps >= s.gait.run_mps) break;
  }
  EXPECT_LE(fastest, s.gait.accel_mps2 + 1e-3f);
  EXPECT_EQ(prev, s.gait.run_mps);
  in.stick = vec2(0.0f);
  float slowest = 0.0f;
  for (int k = 0; k < 120 && prev > 0.0f; ++k) {
    const auto o = step_locomotion(s, st, in, kDt);
    slowest = std::min(slowest, (o.speed_mps - prev) / kDt);
    prev = o.speed_mps;
  }
  EXPECT_GE(slowest, -s.gait.decel_mps2 - 1e-3f);
  EXPECT_EQ(prev, 0.0f);
}

TEST(Locomotion, TheHeadingNeverTurnsFasterThanTheLimit) {
  LocomotionSettings s;
  LocomotionState st;
  LocomotionInput in;
  in.stick = vec2(0.0f, 1.0f);
  for (int f = 0; f < 60; ++f) step_locomotion(s, st, in, kDt);
  ASSERT_NEAR(st.heading_rad, 0.0f, 1e-6f);
  in.stick = vec2(1.0f, 0.0f);  // stick right: toward -x (the character faces +z, its left is +x), yaw -90
  float worst = 0.0f;
  int frames = 0;
  while (std::abs(yaw_difference(st.heading_rad, -kPi / 2)) > 1e-4f && frames < 600) {
    const auto o = step_locomotion(s, st, in, kDt);
    worst = std::max(worst, std::abs(o.turned_rad) / kDt * 180.0f / kPi);
    ++frames;
  }
  EXPECT_LE(worst, s.stick.turn_rate_dps + 1e-2f);
  EXPECT_NEAR(frames * kDt, 90.0f / s.stick.turn_rate_dps, 2 * kDt);
  // Relative to the view: with the camera turned 90 degrees, stick forward is the view's forward.
  in.view_yaw_rad = kPi / 2;
  in.stick = vec2(0.0f, 1.0f);
  const auto o = step_locomotion(s, st, in, kDt);
  EXPECT_NEAR(o.turn_rad, kPi, 1e-4f);  // from -90 to +90
}

TEST(Locomotion, AReversalAtSpeedIsAPivotAndAtRestATurnInPlace) {
  LocomotionSettings s;
  LocomotionState st;
  LocomotionInput in;
  in.stick = vec2(0.0f, -1.0f);  // behind, standing
  const auto standing = step_locomotion(s, st, in, kDt);
  EXPECT_TRUE(standing.turn_in_place);
  EXPECT_FALSE(standing.pivot);
  LocomotionState running;
  in.stick = vec2(0.0f, 1.0f);
  for (int f = 0; f < 60; ++f) step_locomotion(s, running, in, kDt);
  ASSERT_EQ(running.gait, Gait::kRun);
  in.stick = vec2(0.0f, -1.0f);
  const auto o = step_locomotion(s, running, in, kDt);
  EXPECT_TRUE(o.pivot);
  EXPECT_FALSE(o.turn_in_place);
}

TEST(Locomotion, AJumpLiftsOffAfterItsAnticipationOnceAPress) {
  for (float anticipation : {0.0f, 0.1f, 0.25f}) {
    LocomotionSettings s;
    s.jump.anticipation_s = anticipation;
    LocomotionState st;
    LocomotionInput in;
    in.jump = true;
    int lift = -1, presses = 0;
    for (int f = 0; f < 60; ++f) {  // held for a second: one jump
      const auto o = step_locomotion(s, st, in, kDt);
      presses += o.jump_pressed;
      if (o.lift_off) {
        EXPECT_EQ(lift, -1);
        lift = f;
      }
    }
    EXPECT_EQ(presses, 1);
    EXPECT_NEAR(lift * kDt, anticipation, kDt + 1e-6f) << anticipation;
  }
  // Airborne presses do nothing; just after landing neither (the cooldown).
  LocomotionSettings s;
  LocomotionState st;
  st.grounded = false;
  LocomotionInput in;
  in.jump = true;
  EXPECT_FALSE(step_locomotion(s, st, in, kDt).jump_pressed);
  in.jump = false;
  step_locomotion(s, st, in, kDt);
  st.grounded = true;
  in.jump = true;
  EXPECT_FALSE(step_locomotion(s, st, in, kDt).jump_pressed);  // 1 frame after landing
  in.jump = false;
  for (int f = 0; f < 15; ++f) step_locomotion(s, st, in, kDt);
  in.jump = true;
  EXPECT_TRUE(step_locomotion(s, st, in, kDt).jump_pressed);
}

TEST(Locomotion, SettingsAreCheckedByField) {
  LocomotionSettings s;
  EXPECT_TRUE(validate(s));
  s.gait.run_exit = 0.9f;  // above run_enter
  auto e = validate(s);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().what.find("gait.run_exit"), std::string::npos);
  EXPECT_EQ(e.error().where, "gait.run_exit");
  s = {};
  s.stick.turn_rate_dps = std::nanf("");
  EXPECT_FALSE(validate(s));
}

}  // namespace
}  // namespace anima::character
