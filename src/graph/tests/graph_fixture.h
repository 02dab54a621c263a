#pragma once
// Clips the graph tests play: the procedural humanoid's walk and run, a breathing idle and a
// waving upper-body clip, packed, in one ClipSet that outlives every graph compiled on it.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "anima/graph/clip_set.h"
#include "anima/graph/graph.h"
#include "anima/graph/instance.h"
#include "anima/offline/pack_clip.h"
#include "anima/procedural/humanoid.h"

namespace anima::graph::testing {

// A clip rotating one joint about x by angle_deg * sin(2 pi t / duration).
inline Clip swing_clip(const Skeleton& sk, const char* name, const char* joint, float duration, float angle_deg) {
  Clip c;
  c.name = name;
  c.duration_s = duration;
  c.joints.resize(sk.joint_count());
  const int j = sk.find(joint);
  auto& keys = c.joints[static_cast<std::size_t>(j)].rotation;
  for (int k = 0; k <= 16; ++k) {
    const float t = duration * static_cast<float>(k) / 16.0f;
    keys.times.push_back(t);
    keys.values.push_back(glm::angleAxis(glm::radians(angle_deg) * std::sin(6.2831853f * t / duration), vec3(1, 0, 0)));
  }
  return c;
}

struct Rig {
  Skeleton skeleton;
  procedural::LocomotionCycle walk, run;
  Clip idle, wave;
  PackedClip walk_p, run_p, idle_p, wave_p;
  std::vector<ClipEvent> walk_events, run_events;
  std::unique_ptr<ClipSet> clips;
  ClipId walk_id = 0, run_id = 0, idle_id = 0, wave_id = 0;
};

inline const Rig& rig() {
  static const std::unique_ptr<Rig> r = [] {
    auto r = std::make_unique<Rig>();
    r->skeleton = procedural::make_humanoid_skeleton();
    r->walk = procedural::make_locomotion_cycle(procedural::Gait::kWalk).value();
    r->run = procedural::make_locomotion_cycle(procedural::Gait::kRun).value();
    r->idle = swing_clip(r->skeleton, "idle", "chest", 2.0f, 3.0f);
    r->wave = swing_clip(r->skeleton, "wave", "upper_arm_r", 1.0f, 60.0f);
    r->walk_p = offline::pack_clip(r->walk.clip, r->skeleton).value();
    r->run_p = offline::pack_clip(r->run.clip, r->skeleton).value();
    r->idle_p = offline::pack_clip(r->idle, r->skeleton).value();
    r->wave_p = offline::pack_clip(r->wave, r->skeleton).value();
    const float wd = r->walk.clip.duration_s, rd = r->run.clip.duration_s;
    r->walk_events = {{0.0f, "step_l", ""}, {wd / 2, "step_r", ""}};
    r->run_events = {{0.0f, "step_l", ""}, {rd / 2, "step_r", ""}};
    r->clips = std::make_unique<ClipSet>(ClipSet::create(r->skeleton, 0).value());
    r->walk_id = r->clips->add("walk", r->walk_p, r->walk_events).value();
    r->run_id = r->clips->add("run", r->run_p, r->run_events).value();
    r->idle_id = r->clips->add("idle", r->idle_p).value();
    r->wave_id = r->clips->add("wave", r->wave_p).value();
    return r;
  }();
  return *r;
}

inline StateDesc clip_state(const char* name, const char* clip, bool loop = true) {
  StateDesc s;
  s.name = name;
  s.kind = MotionKind::kClip;
  s.clip = clip;
  s.loop = loop;
  return s;
}

inline TransitionDesc transition(const char* from, const char* to, float duration,
                                 std::vector<ConditionDesc> conditions = {}) {
  TransitionDesc t;
  t.from = from;
  t.to = to;
  t.duration_s = duration;
  t.conditions = std::move(conditions);
  return t;
}

inline float max_abs_diff(std::span<const runtime::SoaTransform> a, std::span<const runtime::SoaTransform> b,
                          std::size_t joints) {
  float m = 0.0f;
  for (std::size_t j = 0; j < joints; ++j) {
    const auto& x = a[j / 4];
    const auto& y = b[j / 4];
    const std::size_t l = j % 4;
    const float q = std::abs(x.qx[l] * y.qx[l] + x.qy[l] * y.qy[l] + x.qz[l] * y.qz[l] + x.qw[l] * y.qw[l]);
    m = std::max({m, std::abs(x.tx[l] - y.tx[l]), std::abs(x.ty[l] - y.ty[l]), std::abs(x.tz[l] - y.tz[l]),
                  1.0f - std::min(1.0f, q)});
  }
  return m;
}

// The largest rotation angle (radians) between two poses over all joints.
inline float max_angle(std::span<const runtime::SoaTransform> a, std::span<const runtime::SoaTransform> b,
                       std::size_t joints) {
  float m = 0.0f;
  for (std::size_t j = 0; j < joints; ++j) {
    const auto& x = a[j / 4];
    const auto& y = b[j / 4];
    const std::size_t l = j % 4;
    const float d = std::abs(x.qx[l] * y.qx[l] + x.qy[l] * y.qy[l] + x.qz[l] * y.qz[l] + x.qw[l] * y.qw[l]);
    m = std::max(m, 2.0f * std::acos(std::min(1.0f, d)));
  }
  return m;
}

}  // namespace anima::graph::testing

namespace anima::graph::testing {

// idle <-> move (a 1D blend of walk at 1.4 m/s and run at 3.5 m/s on "speed"), and a wave
// on an upper-body layer weighted by "wave".
inline GraphDesc locomotion_desc() {
  GraphDesc d;
  d.parameters = {{"speed", ParameterType::kFloat, 0.0f},
                  {"wave", ParameterType::kFloat, 0.0f},
                  {"jump", ParameterType::kTrigger, 0.0f},
                  {"grounded", ParameterType::kBool, 1.0f}};
  MachineDesc m;
  m.name = "base";
  m.states.push_back(clip_state("idle", "idle"));
  StateDesc move;
  move.name = "move";
  move.kind = MotionKind::kBlend1D;
  move.x_parameter = "speed";
  move.samples = {{"walk", 1.4f, 0.0f, 1.0f}, {"run", 3.5f, 0.0f, 1.0f}};
  m.states.push_back(move);
  m.transitions.push_back(transition("idle", "move", 0.2f, {{"speed", Compare::kGreater, 0.1f}}));
  m.transitions.push_back(transition("move", "idle", 0.3f, {{"speed", Compare::kLessEqual, 0.1f}}));
  MachineDesc upper;
  upper.name = "upper";
  upper.states.push_back(clip_state("wave", "wave"));
  d.machines = {m, upper};
  LayerDesc base;
  base.name = "base";
  base.machine = "base";
  LayerDesc top;
  top.name = "upper";
  top.machine = "upper";
  top.weight_parameter = "wave";
  top.mask_joint = "spine";
  d.layers = {base, top};
  return d;
}

}  // namespace anima::graph::testing
