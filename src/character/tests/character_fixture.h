#pragma once
// The character the tests drive: the procedural humanoid with an idle (its rest pose), its walk
// and run, and a graph of idle and a walk/run blend space on "speed" played at "walk_rate".
#include <array>
#include <memory>

#include "anima/character/character.h"
#include "anima/offline/pack_clip.h"
#include "anima/procedural/humanoid.h"

namespace anima::character::testing {

struct Fixture {
  Skeleton skeleton;
  procedural::LocomotionCycle walk, run;
  Clip idle;
  PackedClip walk_p, run_p, idle_p;
  std::unique_ptr<graph::ClipSet> clips;
  std::unique_ptr<graph::Graph> graph;
  CharacterSetup setup;
  std::array<int, 4> foot_points{};  // ankles and toes: foot_l, toe_l, foot_r, toe_r
  std::array<float, 4> planted{};    // their heights in the rest pose (feet flat)
};

inline const Fixture& fixture() {
  static const std::unique_ptr<Fixture> s = [] {
    auto s = std::make_unique<Fixture>();
    s->skeleton = procedural::make_humanoid_skeleton();
    s->walk = procedural::make_locomotion_cycle(procedural::Gait::kWalk).value();
    s->run = procedural::make_locomotion_cycle(procedural::Gait::kRun).value();
    s->idle.name = "idle";
    s->idle.duration_s = 2.0f;
    s->idle.joints.resize(s->skeleton.joint_count());  // the rest pose
    s->walk_p = offline::pack_clip(s->walk.clip, s->skeleton).value();
    s->run_p = offline::pack_clip(s->run.clip, s->skeleton).value();
    s->idle_p = offline::pack_clip(s->idle, s->skeleton).value();
    s->clips = std::make_unique<graph::ClipSet>(graph::ClipSet::create(s->skeleton, 0).value());
    (void)s->clips->add("idle", s->idle_p);
    (void)s->clips->add("walk", s->walk_p);
    (void)s->clips->add("run", s->run_p);
    graph::GraphDesc d;
    d.parameters = {{"speed", graph::ParameterType::kFloat, 0.0f}, {"walk_rate", graph::ParameterType::kFloat, 1.0f}};
    graph::MachineDesc m;
    m.name = "locomotion";
    graph::StateDesc idle{"idle", graph::MotionKind::kClip, "idle"};
    graph::StateDesc move{"move", graph::MotionKind::kBlend1D};
    move.x_parameter = "speed";
    move.speed_parameter = "walk_rate";
    move.samples = {{"walk", s->walk.speed_mps, 0.0f, 1.0f}, {"run", s->run.speed_mps, 0.0f, 1.0f}};
    m.states = {idle, move};
    graph::TransitionDesc go{"idle", "move", {{"speed", graph::Compare::kGreater, 0.05f}}};
    go.duration_s = 0.2f;
    graph::TransitionDesc stop{"move", "idle", {{"speed", graph::Compare::kLess, 0.05f}}};
    stop.duration_s = 0.25f;
    m.transitions = {go, stop};
    d.machines = {m};
    d.layers = {graph::LayerDesc{"base", "locomotion"}};
    s->graph = std::make_unique<graph::Graph>(graph::compile_graph(d, *s->clips).value());
    s->setup.graph = s->graph.get();
    s->setup.walk_clip_mps = s->walk.speed_mps;
    s->setup.locomotion.gait.run_mps = s->run.speed_mps;
    s->setup.locomotion.gait.walk_max_mps = s->walk.speed_mps;
    s->setup.legs = legs_by_name(s->skeleton, {"upper_leg_l", "lower_leg_l", "foot_l", "toe_l"},
                                 {"upper_leg_r", "lower_leg_r", "foot_r", "toe_r"})
                        .value();
    const char* names[] = {"foot_l", "toe_l", "foot_r", "toe_r"};
    std::vector<mat4> model(s->skeleton.joint_count());
    (void)skeleton::local_to_model(s->skeleton, s->skeleton.rest_pose(), model);
    for (std::size_t i = 0; i < 4; ++i) {
      s->foot_points[i] = s->skeleton.find(names[i]);
      s->planted[i] = model[static_cast<std::size_t>(s->foot_points[i])][3].y;
    }
    return s;
  }();
  return *s;
}

}  // namespace anima::character::testing
