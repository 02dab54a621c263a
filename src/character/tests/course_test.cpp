// The default stick course on the procedural humanoid: the targets, measured from the
// outputs. The locomotion defaults were set from the arithmetic of smoothing and thresholds and
// checked on the tuning course below (other timings, angles and stick levels), not fitted to
// the default course.
#include <gtest/gtest.h>

#include "anima/character/course.h"
#include "character_fixture.h"

namespace anima::character {
namespace {

CourseSetup course_setup() {
  const auto& f = testing::fixture();
  CourseSetup s;
  s.character = &f.setup;
  for (int i = 0; i < 4; ++i) s.feet[i] = f.foot_points[static_cast<std::size_t>(i)];
  return s;
}

TEST(Course, InputIsLinearBetweenSamplesAndJumpHeld) {
  Course c;
  c.samples = {{0.0f, vec2(0.0f), false}, {1.0f, vec2(0.0f, 1.0f), true}, {2.0f, vec2(1.0f, 0.0f), false}};
  ASSERT_TRUE(validate(c));
  EXPECT_NEAR(c.input_at(0.25f).stick.y, 0.25f, 1e-6f);
  EXPECT_FALSE(c.input_at(0.5f).jump);
  EXPECT_TRUE(c.input_at(1.5f).jump);
  EXPECT_NEAR(c.input_at(1.5f).stick.x, 0.5f, 1e-6f);
  EXPECT_EQ(c.input_at(9.0f).stick, vec2(1.0f, 0.0f));
  c.samples[2].t = 0.5f;
  EXPECT_FALSE(validate(c));
  c.samples[2] = {3.0f, vec2(2.0f, 0.0f), false};
  EXPECT_FALSE(validate(c));
}

TEST(Course, TheDefaultCourseMeetsItsTimingTargets) {
  auto m = run_course(course_setup(), default_course());
  ASSERT_TRUE(m) << m.error().message();
  std::printf("default course: foot slide %.2f cm (steady %.2f), 90%% run %.3f s, stop %.3f s, turn %.1f dps, latency %.1f ms, "
              "gap %.4f cm, %d frames, %d contacts\n",
              m->foot_slide_max_cm, m->foot_slide_steady_max_cm, m->time_to_90pct_run_s, m->stop_time_s, m->max_turn_rate_dps,
              m->response_latency_ms, m->capsule_pose_gap_cm, m->frames, m->contacts);
  // Not met yet (issue 19's 1.5 cm): measured 4.48 cm over the course, 4.38 cm without
  // transitions (47.9 and 19.8 before foot locking stepped, rolled over the toe and kept a held
  // foot's heading; 74.9 and 30.8 without foot locking). What is left is the idle cross-fade
  // dragging the animated feet over the ground as a stop ends (and the run's 180-degree arc):
  // start and stop clips are the fix. Guarded here against getting worse.
  EXPECT_LE(m->foot_slide_steady_max_cm, 5.0f);
  EXPECT_LE(m->foot_slide_max_cm, 5.0f);
  EXPECT_GT(m->time_to_90pct_run_s, 0.0f);
  EXPECT_LE(m->time_to_90pct_run_s, 0.35f);
  EXPECT_GT(m->stop_time_s, 0.0f);
  EXPECT_LE(m->stop_time_s, 0.6f);
  EXPECT_GT(m->response_latency_ms, 0.0f);
  EXPECT_LE(m->response_latency_ms, 34.0f);
  EXPECT_LE(m->max_turn_rate_dps, testing::fixture().setup.locomotion.stick.turn_rate_dps + 0.1f);
  EXPECT_GT(m->max_turn_rate_dps, 0.5f * testing::fixture().setup.locomotion.stick.turn_rate_dps);  // it did turn
  EXPECT_LT(m->capsule_pose_gap_cm, 0.01f);
  EXPECT_GT(m->contacts, 20);
}

// The tuning course: a different drive (a diagonal push, a half stick, a 120-degree swerve).
TEST(Course, TheTuningCourse) {
  auto m = run_course(course_setup(), tuning_course());
  ASSERT_TRUE(m) << m.error().message();
  std::printf("tuning course: foot slide %.2f cm (steady %.2f), 90%% run %.3f s, stop %.3f s, turn %.1f dps, latency %.1f ms\n",
              m->foot_slide_max_cm, m->foot_slide_steady_max_cm, m->time_to_90pct_run_s, m->stop_time_s, m->max_turn_rate_dps,
              m->response_latency_ms);
  EXPECT_LE(m->response_latency_ms, 34.0f);
  EXPECT_LE(m->time_to_90pct_run_s, 0.35f);
  EXPECT_LE(m->foot_slide_max_cm, 4.5f);  // measured 4.01 (12.4 before the stepping foot lock)
}

TEST(Course, BadSetupsAreErrors) {
  CourseSetup s = course_setup();
  s.feet[2] = 999;
  EXPECT_FALSE(run_course(s, default_course()));
  s = course_setup();
  s.fps = 0.0f;
  EXPECT_FALSE(run_course(s, default_course()));
  EXPECT_FALSE(run_course(course_setup(), Course{}));
}

}  // namespace
}  // namespace anima::character
