// A Character driven by a stick: the procedural humanoid's walk and run in an animation graph,
// locomotion from the stick (smoothing, walk/run, limited turns), root motion moving it over the
// ground, planted feet held by foot locking. Runs the built-in stick course and prints what a
// player would notice; exits 1 when a timing target is missed.
#include <cstdio>
#include <vector>

#include "anima/character/course.h"
#include "anima/offline/pack_clip.h"
#include "anima/procedural/humanoid.h"

using namespace anima;

int main() {
  // Offline, once per character type: the clips and the graph.
  const Skeleton skeleton = procedural::make_humanoid_skeleton();
  const auto walk = procedural::make_locomotion_cycle(procedural::Gait::kWalk).value();
  const auto run = procedural::make_locomotion_cycle(procedural::Gait::kRun).value();
  Clip stand;  // standing still: the rest pose (joints with no keys hold it)
  stand.name = "idle";
  stand.duration_s = 2.0f;
  stand.joints.resize(skeleton.joint_count());
  const PackedClip stand_p = offline::pack_clip(stand, skeleton).value();
  const PackedClip walk_p = offline::pack_clip(walk.clip, skeleton).value();
  const PackedClip run_p = offline::pack_clip(run.clip, skeleton).value();
  auto clips = graph::ClipSet::create(skeleton, 0).value();
  (void)clips.add("idle", stand_p);
  (void)clips.add("walk", walk_p);
  (void)clips.add("run", run_p);

  graph::GraphDesc d;
  d.parameters = {{"speed", graph::ParameterType::kFloat, 0.0f}, {"walk_rate", graph::ParameterType::kFloat, 1.0f}};
  graph::MachineDesc m;
  m.name = "locomotion";
  graph::StateDesc idle{"idle", graph::MotionKind::kClip, "idle"};
  graph::StateDesc move{"move", graph::MotionKind::kBlend1D};
  move.x_parameter = "speed";       // walk at its speed, run at its speed, blended between
  move.speed_parameter = "walk_rate";  // slower walks play slower
  move.samples = {{"walk", walk.speed_mps, 0.0f, 1.0f}, {"run", run.speed_mps, 0.0f, 1.0f}};
  m.states = {idle, move};
  graph::TransitionDesc go{"idle", "move", {{"speed", graph::Compare::kGreater, 0.05f}}};
  go.duration_s = 0.2f;
  graph::TransitionDesc stop{"move", "idle", {{"speed", graph::Compare::kLess, 0.05f}}};
  stop.duration_s = 0.25f;
  m.transitions = {go, stop};
  d.machines = {m};
  d.layers = {graph::LayerDesc{"base", "locomotion"}};
  auto g = graph::compile_graph(d, clips);
  if (!g) return std::fprintf(stderr, "anima: %s\n", g.error().message().c_str()), 1;

  character::CharacterSetup setup;
  setup.graph = &*g;
  setup.walk_clip_mps = walk.speed_mps;
  setup.locomotion.gait.walk_max_mps = walk.speed_mps;
  setup.locomotion.gait.run_mps = run.speed_mps;
  setup.legs = character::legs_by_name(skeleton, {"upper_leg_l", "lower_leg_l", "foot_l", "toe_l"},
                                       {"upper_leg_r", "lower_leg_r", "foot_r", "toe_r"})
                   .value();

  // The built-in course: stand, full push, let go, a slow walk, a run, a 180-degree turn, a stop, a jump.
  character::CourseSetup course;
  course.character = &setup;
  const char* feet[] = {"foot_l", "toe_l", "foot_r", "toe_r"};
  for (int i = 0; i < 4; ++i) course.feet[i] = skeleton.find(feet[i]);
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
