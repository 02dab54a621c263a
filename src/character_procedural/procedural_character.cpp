#include "anima/character_procedural/procedural_character.h"

#include <vector>

#include "anima/offline/mirror_clip.h"
#include "anima/offline/pack_clip.h"

namespace anima::character {

graph::GraphDesc locomotion_graph_desc(float walk_mps, float run_mps) {
  graph::GraphDesc d;
  d.parameters = {{"speed", graph::ParameterType::kFloat, 0.0f}, {"walk_rate", graph::ParameterType::kFloat, 1.0f}};
  graph::MachineDesc m;
  m.name = "locomotion";
  graph::StateDesc idle{"idle", graph::MotionKind::kClip, "idle"};
  graph::StateDesc move{"move", graph::MotionKind::kBlend1D};
  move.x_parameter = "speed";          // walk at its speed, run at its speed, blended between
  move.speed_parameter = "walk_rate";  // slower walks play slower
  move.samples = {{"walk", walk_mps, 0.0f, 1.0f}, {"run", run_mps, 0.0f, 1.0f}};
  m.states = {idle, move};
  graph::TransitionDesc go{"idle", "move", {{"speed", graph::Compare::kGreater, 0.05f}}};
  go.duration_s = 0.2f;
  graph::TransitionDesc stop{"move", "idle", {{"speed", graph::Compare::kLess, 0.05f}}};
  stop.duration_s = 0.25f;
  m.transitions = {go, stop};
  d.machines = {m};
  d.layers = {graph::LayerDesc{"base", "locomotion"}};
  return d;
}

Result<std::unique_ptr<ProceduralCharacter>> ProceduralCharacter::create(const procedural::HumanoidOptions& options) {
  ANIMA_CHECK(procedural::validate(options));
  std::unique_ptr<ProceduralCharacter> c(new ProceduralCharacter());
  c->skeleton_ = procedural::make_humanoid_skeleton(options);
  ANIMA_TRY(c->walk_, procedural::make_locomotion_cycle(procedural::Gait::kWalk, options));
  ANIMA_TRY(c->run_, procedural::make_locomotion_cycle(procedural::Gait::kRun, options));
  ANIMA_TRY(const Clip start, procedural::make_locomotion_start(options));
  ANIMA_TRY(const Clip stop, procedural::make_locomotion_stop(options));
  // Idle: standing as the start begins (the rest pose with the legs fitted by the gait's IK:
  // knees a hair short of straight, so held feet stay within the legs' reach), held.
  const Skeleton& sk = c->skeleton_;
  std::vector<Transform> standing(sk.joint_count());
  ANIMA_CHECK(clip::sample(start, sk, 0.0f, standing));
  Clip idle;
  idle.name = "idle";
  idle.duration_s = 2.0f;
  idle.joints.resize(sk.joint_count());
  for (std::size_t j = 0; j < sk.joint_count(); ++j) {
    JointTrack& t = idle.joints[j];
    t.translation.times = t.rotation.times = {0.0f, idle.duration_s};
    t.translation.values = {standing[j].translation, standing[j].translation};
    t.rotation.values = {standing[j].rotation, standing[j].rotation};
  }
  ANIMA_TRY(c->idle_p_, offline::pack_clip(idle, sk));
  ANIMA_TRY(c->walk_p_, offline::pack_clip(c->walk_.clip, sk));
  ANIMA_TRY(c->run_p_, offline::pack_clip(c->run_.clip, sk));
  ANIMA_TRY(c->start_p_, offline::pack_clip(start, sk));
  ANIMA_TRY(c->stop_p_, offline::pack_clip(stop, sk));
  // The stop on the other foot (the left heel planted), mirrored from the right one.
  ANIMA_TRY(Clip stop_l, offline::mirror_clip(stop, sk, offline::mirror_partners(sk)));
  ANIMA_TRY(c->stop_l_p_, offline::pack_clip(stop_l, sk));
  ANIMA_TRY(graph::ClipSet set, graph::ClipSet::create(sk, 0));
  c->clips_ = std::make_unique<graph::ClipSet>(std::move(set));
  ANIMA_CHECK(c->clips_->add("idle", c->idle_p_));
  ANIMA_CHECK(c->clips_->add("walk", c->walk_p_));
  ANIMA_CHECK(c->clips_->add("run", c->run_p_));
  ANIMA_CHECK(c->clips_->add("walk_start", c->start_p_));
  ANIMA_CHECK(c->clips_->add("walk_stop", c->stop_p_));
  ANIMA_CHECK(c->clips_->add("walk_stop_l", c->stop_l_p_));
  ANIMA_TRY(graph::Graph g, graph::compile_graph(locomotion_graph_desc(c->walk_.speed_mps, c->run_.speed_mps), *c->clips_));
  c->graph_ = std::make_unique<graph::Graph>(std::move(g));
  CharacterSetup& s = c->setup_;
  s.graph = c->graph_.get();
  s.walk_clip_mps = c->walk_.speed_mps;
  s.locomotion.gait.run_mps = c->run_.speed_mps;
  s.locomotion.gait.walk_max_mps = c->walk_.speed_mps;
  // Look-at spread over the spine as the IK demo does (the head finishes the turn), from between
  // the eyes.
  {
    const char* names[] = {"spine", "chest", "neck", "head"};
    const float shares[] = {0.1f, 0.15f, 0.3f, 0.45f};
    for (std::size_t k = 0; k < 4; ++k) s.look_at.chain[k] = ik::AimJoint{sk.find(names[k]), shares[k]};
    s.look_at.chain_size = 4;
    std::vector<mat4> rest(sk.joint_count());
    ANIMA_CHECK(skeleton::local_to_model(sk, sk.rest_pose(), rest));
    const float head_length = glm::length(vec3(rest[static_cast<std::size_t>(sk.find("head_end"))][3]) -
                                          vec3(rest[static_cast<std::size_t>(sk.find("head"))][3]));
    s.look_at.offset = vec3(0.0f, 0.5f * head_length, 0.45f * head_length);
  }
  ANIMA_TRY(s.legs, legs_by_name(sk, {"upper_leg_l", "lower_leg_l", "foot_l", "toe_l"},
                                 {"upper_leg_r", "lower_leg_r", "foot_r", "toe_r"}));
  const char* names[] = {"foot_l", "toe_l", "foot_r", "toe_r"};
  std::vector<mat4> rest(sk.joint_count());
  ANIMA_CHECK(skeleton::local_to_model(sk, sk.rest_pose(), rest));
  for (std::size_t i = 0; i < 4; ++i) {
    c->foot_points_[i] = sk.find(names[i]);
    c->planted_[i] = rest[static_cast<std::size_t>(c->foot_points_[i])][3].y;
  }
  return c;
}

}  // namespace anima::character
