// A Character driven by a stick: the procedural humanoid's walk and run in an animation graph,
// locomotion from the stick (smoothing, walk/run, limited turns), root motion moving it over the
// ground, planted feet held by foot locking. Runs the built-in stick course and prints what a
// player would notice; exits 1 when a timing target is missed.
#include <cstdio>
#include <vector>

#include "anima/character/course.h"
#include "anima/character_procedural/procedural_character.h"

using namespace anima;

int main() {
  // Once per character type: the procedural humanoid's clips, clip set, locomotion graph and legs.
  auto type = character::ProceduralCharacter::create();
  if (!type) return std::fprintf(stderr, "anima: %s\n", type.error().message().c_str()), 1;
  const character::CharacterSetup& setup = (*type)->setup();

  // The built-in course: stand, full push, let go, a slow walk, a run, a 180-degree turn, a stop, a jump.
  character::CourseSetup course;
  course.character = &setup;
  for (int i = 0; i < 4; ++i) course.feet[i] = (*type)->foot_points()[static_cast<std::size_t>(i)];
  float distance = 0.0f;
  vec3 last(0.0f);
  auto metrics = character::run_course(course, character::default_course(), [&](int, float, const character::Character& c) {
    distance += glm::length(c.position() - last);
    last = c.position();
    return ok();
  });
  if (!metrics) return std::fprintf(stderr, "anima: %s\n", metrics.error().message().c_str()), 1;
  const auto& r = *metrics;
  std::printf("%d frames, %.1f m travelled\n", r.frames, distance);
  std::printf("to 90%% of the run %.3f s, stop %.3f s, response %.1f ms, fastest turn %.0f deg/s\n", r.time_to_90pct_run_s,
              r.stop_time_s, r.response_latency_ms, r.max_turn_rate_dps);
  std::printf("foot slide %.1f cm (steady %.1f cm), root on the capsule to %.4f cm\n", r.foot_slide_max_cm,
              r.foot_slide_steady_max_cm, r.capsule_pose_gap_cm);
  const bool ok = r.time_to_90pct_run_s > 0.0f && r.time_to_90pct_run_s <= 0.35f && r.stop_time_s > 0.0f &&
                  r.stop_time_s <= 0.6f && r.response_latency_ms > 0.0f && r.response_latency_ms <= 34.0f &&
                  r.max_turn_rate_dps <= setup.locomotion.stick.turn_rate_dps + 0.1f && distance > 20.0f;
  return ok ? 0 : 1;
}
