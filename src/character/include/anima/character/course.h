#pragma once
// A stick course: the input of a test drive (stick and jump over time), run on a Character with
// what a player would notice measured from the outputs. The demo (`anima demo character`) and
// the tests drive the character with it; COURSE.json files are read by the tool.
//
// Metrics, all from outputs (world joint matrices, the mover, the yaw), none from what the code
// says it did:
//  - foot_slide_max_cm: the worst drift of a planted ankle or toe over any contact (FootSlideMeter);
//    foot_slide_steady_max_cm the same over the frames where no transition blends (contacts cut
//    where one starts), which separates steady locomotion from what stops and starts do;
//  - time_to_90pct_run_s: from the first frame the stick goes from rest to full, until the speed
//    the animation asks of the mover reaches 90% of the run's;
//  - stop_time_s: from the first frame the stick goes from full to rest, until that speed is
//    under 0.05 m/s;
//  - max_turn_rate_dps: the fastest the character's yaw changed in any frame;
//  - response_latency_ms: from the first input change (the first frame the stick leaves rest)
//    to the first frame whose pose differs (any joint by more than 1 mm in world space) from the
//    same run without that change;
//  - capsule_pose_gap_cm: the largest horizontal distance between the root joint and the mover.

#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "anima/character/character.h"
#include "anima/core/result.h"

namespace anima::character {

struct CourseSample {
  float t = 0.0f;
  vec2 stick{0.0f};
  bool jump = false;
};

// Samples in time order; the stick is linear between them, `jump` is held from a sample to the
// next.
struct Course {
  std::vector<CourseSample> samples;
  float duration_s() const { return samples.empty() ? 0.0f : samples.back().t; }
  LocomotionInput input_at(float t) const;
};
// Errors: no sample, times not increasing from >= 0, a stick not finite or outside [-1, 1].
Status validate(const Course& course);

// The built-in course: stand, a gentle push (walk), full push (run), a 180-degree turn, stop,
// and a jump from standing; about 16 s.
Course default_course();
// The tuning course: a different drive (a diagonal push, a half stick, a 120-degree swerve),
// 8 s. What the locomotion and foot-locking constants are looked at on, so that the default
// course's figures are held out.
Course tuning_course();

struct CourseMetrics {
  float foot_slide_max_cm = 0.0f;
  float foot_slide_steady_max_cm = 0.0f;
  float foot_slide_worst_t_s = 0.0f;  // when the worst contact began (of foot_slide_max_cm)
  int foot_slide_worst_point = 0;     // which point: 0 left ankle, 1 left toe, 2 right ankle, 3 right toe
  float time_to_90pct_run_s = -1.0f;  // -1: the course never goes from rest to full
  float stop_time_s = -1.0f;          // -1: never from full to rest
  float max_turn_rate_dps = 0.0f;
  float response_latency_ms = -1.0f;  // -1: the stick never leaves rest
  float capsule_pose_gap_cm = 0.0f;
  int frames = 0;
  int contacts = 0;
};

// Makes a mover standing at the origin (a capsule in its own physics world, say). Called twice
// per run: the response latency is measured against a twin, which must not meet the first.
using MoverFactory = std::function<Result<std::unique_ptr<Mover>>()>;

// What the runner needs to know of the rig and the world.
struct CourseSetup {
  const CharacterSetup* character = nullptr;
  const ik::Ground* ground = nullptr;  // what the feet are measured against; null: the plane y = 0
  MoverFactory make_mover;             // null: a GroundMover on `ground`
  int feet[4] = {-1, -1, -1, -1};      // ankle and toe joints of the left and right foot
  float fps = 60.0f;
};

// Called after every frame's update (for rendering): the frame index, its time, the character.
using CourseFrame = std::function<Status(int frame, float t, const Character& character)>;

// Runs `course` at setup.fps on a character standing at the origin facing +z (on setup.ground).
// Errors: the course or setup, and whatever the frame callback returns.
Result<CourseMetrics> run_course(const CourseSetup& setup, const Course& course, const CourseFrame& on_frame = {});

}  // namespace anima::character
