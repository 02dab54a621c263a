// An animation graph: idle, and a walk/run blend space on the stick's speed, with a jump on a
// trigger. The stick goes from rest to a full push and back; the graph cross-fades into the
// blend space, the walk speeds up into a run in step, a jump plays once and lands, and the
// root motion carries the character forward. Prints what happened and checks it (exit 1).
#include <cmath>
#include <cstdio>
#include <vector>

#include "anima/graph/graph.h"
#include "anima/graph/instance.h"
#include "anima/offline/pack_clip.h"
#include "anima/procedural/humanoid.h"
#include "anima/runtime/pose.h"

using namespace anima;

int fail(const Error& e) { return std::fprintf(stderr, "anima: %s\n", e.message().c_str()), 1; }

int main() {
  // Offline: the clips, packed (a game loads them from .anima files).
  const Skeleton skeleton = procedural::make_humanoid_skeleton();
  const auto walk = procedural::make_locomotion_cycle(procedural::Gait::kWalk).value();
  const auto run = procedural::make_locomotion_cycle(procedural::Gait::kRun).value();
  Clip idle;  // standing in the rest pose (joints with no keys hold it)
  idle.name = "idle";
  idle.duration_s = 2.0f;
  idle.joints.resize(skeleton.joint_count());
  const PackedClip idle_p = offline::pack_clip(idle, skeleton).value();
  const PackedClip walk_p = offline::pack_clip(walk.clip, skeleton).value();
  const PackedClip run_p = offline::pack_clip(run.clip, skeleton).value();
  const std::vector<ClipEvent> walk_steps = {{0.0f, "step", "left"}, {walk.clip.duration_s / 2, "step", "right"}};
  const std::vector<ClipEvent> run_steps = {{0.0f, "step", "left"}, {run.clip.duration_s / 2, "step", "right"}};

  // The clip set and the graph, built once per character type.
  auto clips = graph::ClipSet::create(skeleton, 0).value();
  (void)clips.add("idle", idle_p);
  (void)clips.add("walk", walk_p, walk_steps);
  (void)clips.add("run", run_p, run_steps);
  graph::GraphDesc d;
  d.parameters = {{"speed", graph::ParameterType::kFloat, 0.0f}, {"jump", graph::ParameterType::kTrigger, 0.0f}};
  graph::MachineDesc m;
  m.name = "locomotion";
  graph::StateDesc s_idle{"idle", graph::MotionKind::kClip, "idle"};
  graph::StateDesc s_move{"move", graph::MotionKind::kBlend1D};
  s_move.x_parameter = "speed";
  s_move.samples = {{"walk", walk.speed_mps, 0.0f, 1.0f}, {"run", run.speed_mps, 0.0f, 1.0f}};
  graph::StateDesc s_jump{"jump", graph::MotionKind::kClip, "run"};
  s_jump.loop = false;
  m.states = {s_idle, s_move, s_jump};
  graph::TransitionDesc start{"idle", "move", {{"speed", graph::Compare::kGreater, 0.1f}}};
  graph::TransitionDesc stop{"move", "idle", {{"speed", graph::Compare::kLessEqual, 0.1f}}};
  stop.duration_s = 0.3f;
  graph::TransitionDesc jump{"*", "jump", {{"jump", graph::Compare::kTriggered, 0.0f}}};
  jump.blend = graph::TransitionBlend::kInertialize;
  graph::TransitionDesc land{"jump", "move", {}};
  land.exit_phase = 1.0f;
  m.transitions = {jump, start, stop, land};
  d.machines = {m};
  d.layers = {graph::LayerDesc{"base", "locomotion"}};
  auto compiled = graph::compile_graph(d, clips);
  if (!compiled) return fail(compiled.error());
  const graph::Graph& g = *compiled;

  // Per character: an instance; per thread: a scratch.
  auto character = graph::GraphInstance::create(g);
  auto scratch = graph::EvaluationScratch::for_graph(g);
  std::vector<runtime::SoaTransform> pose(runtime::soa_size(skeleton.joint_count()));
  std::vector<mat4> model(skeleton.joint_count());
  const std::uint16_t speed = *g.find_parameter("speed"), trigger = *g.find_parameter("jump");
  vec3 position(0.0f);
  int footsteps = 0, changes = 0;
  bool ran = false, jumped = false;
  for (int f = 0; f < 6 * 60; ++f) {
    const float t = f / 60.0f;
    const float stick = t < 0.5f ? 0.0f : t < 3.5f ? std::min(1.0f, (t - 0.5f) / 2.0f) : 0.0f;  // push, hold, let go
    (void)character.set_float(speed, stick * run.speed_mps);
    if (f == 150) (void)character.set_trigger(trigger);
    if (auto st = character.advance(1.0f / 60.0f); !st) return fail(st.error());
    if (auto st = character.evaluate(scratch, pose); !st) return fail(st.error());
    (void)runtime::local_to_model_soa(skeleton, pose, model);
    position += character.root_motion().translation;  // facing +z: no turn here
    footsteps += static_cast<int>(character.events().size());
    for (const graph::StateChange& c : character.state_changes()) {
      std::printf("t %.2f s  %s -> %s  (speed %.2f m/s)\n", t, g.states()[c.from].name.c_str(), g.states()[c.to].name.c_str(),
                  character.value(speed));
      ++changes;
      jumped = jumped || g.states()[c.to].name == "jump";
    }
    const auto& move = g.states()[*g.find_state(0, "move")];
    ran = ran || character.sample_weight(move.first_sample + 1) > 0.99f;
  }
  std::printf("moved %.2f m forward, %d footsteps, %d transitions, ended in '%s'\n", position.z, footsteps, changes,
              g.states()[character.current_state(0)].name.c_str());
  const bool ok = position.z > 4.0f && footsteps >= 4 && ran && jumped && g.states()[character.current_state(0)].name == "idle";
  if (!ok) std::fprintf(stderr, "anima: the graph did not do what the stick asked\n");
  return ok ? 0 : 1;
}
