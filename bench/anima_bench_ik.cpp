// IK benchmarks (issue 5), names starting ik_:
//   ik_two_bone            one analytic two-bone solve (the procedural humanoid's left leg, a new
//                          target each iteration, the pose reset outside the timing)
//   ik_aim/joints:N        a look-at spread over N joints (head; neck + head; chest, neck, head;
//                          spine .. head)
//   ik_foot                full foot placement of one character (two rays into a height field,
//                          pelvis drop, two two-bone legs, ankle alignment) on a 20-degree ramp,
//                          from a knees-bent stance (the pose copied back each iteration: 27
//                          locals + 27 matrices, included)
//   ik_chain/solver:S/joints:N/limits:L
//                          CCD (0) or FABRIK (1) to 0.1 mm on a synthetic chain of N joints,
//                          with (1) or without (0) joint limits (alternating hinges and
//                          cone-twists), from the rest pose to the tips of random poses (within
//                          the limits): every target is reachable. Counters: iterations (mean),
//                          reached (fraction within the cap of 1000)
// Run: build/bench/anima_bench --benchmark_filter='ik_' --benchmark_repetitions=5
//          --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "anima/ik/foot_placement.h"
#include "anima/ik/ik.h"
#include "anima/procedural/humanoid.h"

namespace {

using namespace anima;

struct Rig {
  Skeleton skeleton;
  std::vector<Transform> rest_local;
  std::vector<mat4> rest_model;
  explicit Rig(Skeleton s) : skeleton(std::move(s)), rest_local(skeleton.rest_pose().begin(), skeleton.rest_pose().end()),
                             rest_model(skeleton.joint_count()) {
    (void)skeleton::local_to_model(skeleton, rest_local, rest_model);
  }
};

const Rig& humanoid() {
  static const Rig r(procedural::make_humanoid_skeleton({.height_m = 1.8f}));
  return r;
}

// 64 targets around the left leg within its reach.
std::vector<vec3> leg_targets(const Rig& r, int hip) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const vec3 a = vec3(r.rest_model[std::size_t(hip)][3]);
  std::vector<vec3> t;
  while (t.size() < 64) {
    const vec3 d(0.3f * u(rng), -0.6f + 0.25f * u(rng), 0.3f * u(rng));
    t.push_back(a + d);
  }
  return t;
}

void ik_two_bone(benchmark::State& state) {
  const Rig& r = humanoid();
  std::vector<Transform> local = r.rest_local;
  std::vector<mat4> model = r.rest_model;
  ik::Pose pose{&r.skeleton, local, model, mat4(1.0f)};
  ik::TwoBoneRequest req;
  req.root = r.skeleton.find("upper_leg_l"), req.mid = r.skeleton.find("lower_leg_l"), req.tip = r.skeleton.find("foot_l");
  const std::vector<vec3> targets = leg_targets(r, req.root);
  req.pole = vec3(r.rest_model[std::size_t(req.mid)][3]) + vec3(0.0f, 0.0f, 1.0f);
  std::size_t i = 0;
  for (auto _ : state) {
    // Solving from the last solve's pose: what a game does frame after frame.
    req.target = targets[i++ & 63];
    benchmark::DoNotOptimize(ik::solve_two_bone(pose, req));
    benchmark::ClobberMemory();
  }
  state.SetLabel("procedural humanoid, left leg (solve + the leg's model transforms)");
}

void ik_aim(benchmark::State& state) {
  const Rig& r = humanoid();
  std::vector<Transform> local = r.rest_local;
  std::vector<mat4> model = r.rest_model;
  ik::Pose pose{&r.skeleton, local, model, mat4(1.0f)};
  const char* names[] = {"spine", "chest", "neck", "head"};
  const std::size_t n = static_cast<std::size_t>(state.range(0));
  std::vector<ik::AimJoint> chain;
  for (std::size_t k = 4 - n; k < 4; ++k) chain.push_back({r.skeleton.find(names[k]), 1.0f});
  ik::AimRequest req;
  req.chain = chain;
  req.offset = vec3(0.0f, 0.08f, 0.09f);
  req.min_yaw = -1.4f, req.max_yaw = 1.4f, req.min_pitch = -0.8f, req.max_pitch = 0.8f;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<vec3> targets;
  for (int k = 0; k < 64; ++k) targets.push_back(vec3(1.5f * u(rng), 1.6f + 0.5f * u(rng), 2.0f + u(rng)));
  std::size_t i = 0;
  for (auto _ : state) {
    req.target = targets[i++ & 63];
    std::copy(r.rest_local.begin(), r.rest_local.end(), local.begin());  // from the animated pose each frame
    benchmark::DoNotOptimize(ik::solve_aim(pose, req));
    benchmark::ClobberMemory();
  }
  state.SetLabel("look-at over " + std::to_string(n) + " joints (+ copying the 27 locals back)");
}

// A synthetic chain: n joints, bones 0.1-0.3 m along +y with small random bends.
Rig make_chain(std::size_t n) {
  std::mt19937 rng{static_cast<unsigned>(n)};
  std::uniform_real_distribution<float> len(0.1f, 0.3f), bend(-0.3f, 0.3f);
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<Transform> rest;
  for (std::size_t i = 0; i < n; ++i) {
    names.push_back("j" + std::to_string(i));
    parents.push_back(int(i) - 1);
    Transform t;
    t.translation = i == 0 ? vec3(0.0f) : vec3(0.0f, len(rng), 0.0f);
    t.rotation = glm::normalize(glm::angleAxis(bend(rng), vec3(1, 0, 0)) * glm::angleAxis(bend(rng), vec3(0, 0, 1)));
    rest.push_back(t);
  }
  return Rig(Skeleton::create(names, parents, rest).value());
}

void ik_chain(benchmark::State& state) {
  const bool fabrik = state.range(0) == 1;
  const std::size_t n = static_cast<std::size_t>(state.range(1));
  const bool limited = state.range(2) == 1;
  const Rig r = make_chain(n);
  std::vector<Transform> local = r.rest_local;
  std::vector<mat4> model = r.rest_model;
  ik::Pose pose{&r.skeleton, local, model, mat4(1.0f)};
  std::vector<int> joints(n);
  for (std::size_t k = 0; k < n; ++k) joints[k] = int(k);
  std::vector<ik::JointLimit> limits(n);
  for (std::size_t k = 0; k < n; ++k)
    limits[k] = k % 2 ? ik::JointLimit::hinge(vec3(1, 0, 0), -1.2f, 0.5f) : ik::JointLimit::cone_twist(vec3(0, 1, 0), 0.8f, -0.3f, 0.3f);
  // Targets reachable by construction: the tip of random poses (random local rotations, within
  // the limits when they apply), solved from the rest pose.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<vec3> targets;
  {
    std::vector<Transform> l = r.rest_local;
    std::vector<mat4> m(n);
    while (targets.size() < 64) {
      for (std::size_t k = 0; k < n; ++k) {
        const quat q = glm::normalize(r.rest_local[k].rotation * glm::angleAxis(1.2f * u(rng), glm::normalize(vec3(u(rng), u(rng), u(rng)) + vec3(0.0f, 0.0f, 1e-3f))));
        l[k].rotation = limited ? ik::apply_limit(limits[k], q, r.rest_local[k].rotation) : q;
      }
      (void)skeleton::local_to_model(r.skeleton, l, m);
      targets.push_back(vec3(m[n - 1][3]));
    }
  }
  ik::ChainRequest req;
  req.joints = joints;
  if (limited) req.limits = limits;
  req.tolerance = 1e-4f;  // 0.1 mm
  req.max_iterations = 1000;
  std::size_t i = 0;
  double iterations = 0.0, reached = 0.0, solves = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    std::copy(r.rest_local.begin(), r.rest_local.end(), local.begin());
    std::copy(r.rest_model.begin(), r.rest_model.end(), model.begin());
    req.target = targets[i++ & 63];
    state.ResumeTiming();
    auto res = fabrik ? ik::solve_fabrik(pose, req) : ik::solve_ccd(pose, req);
    benchmark::DoNotOptimize(res);
    iterations += res->iterations;
    reached += res->reached;
    solves += 1.0;
  }
  state.counters["iterations"] = iterations / solves;
  state.counters["reached"] = reached / solves;
  state.SetLabel(std::string(fabrik ? "FABRIK" : "CCD") + ", " + std::to_string(n) + " joints" + (limited ? ", limits" : ""));
}

void ik_foot(benchmark::State& state) {
  const Rig& r = humanoid();
  // The stance: pelvis 6 cm down, knees bent forward, feet back on their rest positions.
  std::vector<Transform> stance = r.rest_local;
  std::vector<mat4> stance_model = r.rest_model;
  ik::Pose sp{&r.skeleton, stance, stance_model, mat4(1.0f)};
  ik::FootPlacementRequest req;
  req.pelvis = r.skeleton.find("hips");
  req.legs[0] = {r.skeleton.find("upper_leg_l"), r.skeleton.find("lower_leg_l"), r.skeleton.find("foot_l")};
  req.legs[1] = {r.skeleton.find("upper_leg_r"), r.skeleton.find("lower_leg_r"), r.skeleton.find("foot_r")};
  stance[std::size_t(req.pelvis)].translation.y -= 0.06f;
  (void)skeleton::local_to_model(r.skeleton, stance, stance_model);
  for (const ik::Leg& leg : req.legs) {
    ik::TwoBoneRequest t;
    t.root = leg.hip, t.mid = leg.knee, t.tip = leg.ankle;
    t.target = vec3(r.rest_model[std::size_t(leg.ankle)][3]);
    t.pole = vec3(stance_model[std::size_t(leg.knee)][3]) + vec3(0, 0, 1);
    (void)ik::solve_two_bone(sp, t);
  }
  const std::size_t n = 41;
  std::vector<float> heights(n * n);
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t i = 0; i < n; ++i) heights[k * n + i] = 0.364f * (-2.0f + 0.1f * float(i));  // tan 20 degrees
  const ik::HeightfieldGround ramp = ik::HeightfieldGround::create(n, n, vec2(-2.0f), 0.1f, heights).value();
  req.ground = &ramp;
  std::vector<Transform> local = stance;
  std::vector<mat4> model = stance_model;
  ik::Pose pose{&r.skeleton, local, model, mat4(1.0f)};
  for (auto _ : state) {
    std::copy(stance.begin(), stance.end(), local.begin());
    std::copy(stance_model.begin(), stance_model.end(), model.begin());
    benchmark::DoNotOptimize(ik::place_feet(pose, req));
    benchmark::ClobberMemory();
  }
  state.SetLabel("procedural humanoid on a 20-degree ramp (height field)");
}

BENCHMARK(ik_two_bone);
BENCHMARK(ik_foot);
BENCHMARK(ik_aim)->ArgName("joints")->DenseRange(1, 4);
BENCHMARK(ik_chain)->ArgNames({"solver", "joints", "limits"})->ArgsProduct({{0, 1}, {5, 10, 20}, {0, 1}})->Unit(benchmark::kMicrosecond);

}  // namespace
