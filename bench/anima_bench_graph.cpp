// The animation graph's benchmark (issue 19): 1,000 characters per iteration, each running an
// 8-state graph whose locomotion state is a 2D blend space of 5 clips, on the procedural
// humanoid (27 joints): parameters set from a per-character stick pattern, advance, evaluate
// into SoA, local-to-model. Against it, the same work without the graph (BM_character_bare):
// three packed clips sampled, blended by weights and put to model space per character, which
// is what the blend space samples inside its triangle. The graph's own overhead is the ratio of
// the two, measured in the same run.
#include <benchmark/benchmark.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <memory>
#include <vector>

#include "anima/graph/graph.h"
#include "anima/graph/instance.h"
#include "anima/offline/pack_clip.h"
#include "anima/procedural/humanoid.h"
#include "anima/runtime/pose.h"

namespace {

using namespace anima;

constexpr std::size_t kCharacters = 1000;
constexpr float kDt = 1.0f / 60.0f;

struct GraphRig {
  Skeleton skeleton;
  std::vector<PackedClip> packed;  // idle, walk, run, strafe (a walk), turn
  std::unique_ptr<graph::ClipSet> clips;
  std::unique_ptr<graph::Graph> graph;
  std::uint16_t vx = 0, vz = 0, jump = 0;
};

Clip sway(const Skeleton& sk, const char* name, const char* joint, float duration, float deg) {
  Clip c;
  c.name = name;
  c.duration_s = duration;
  c.joints.resize(sk.joint_count());
  auto& keys = c.joints[static_cast<std::size_t>(sk.find(joint))].rotation;
  for (int k = 0; k <= 30; ++k) {
    const float t = duration * static_cast<float>(k) / 30.0f;
    keys.times.push_back(t);
    keys.values.push_back(glm::angleAxis(glm::radians(deg) * std::sin(6.2831853f * t / duration), vec3(0, 1, 0)));
  }
  return c;
}

graph::StateDesc clip_state(const char* name, const char* clip, bool loop) {
  graph::StateDesc s;
  s.name = name;
  s.clip = clip;
  s.loop = loop;
  return s;
}

graph::TransitionDesc edge(const char* from, const char* to, float duration, std::vector<graph::ConditionDesc> when,
                           float exit_phase = -1.0f) {
  graph::TransitionDesc t;
  t.from = from;
  t.to = to;
  t.duration_s = duration;
  t.conditions = std::move(when);
  t.exit_phase = exit_phase;
  return t;
}

const GraphRig& rig() {
  static const std::unique_ptr<GraphRig> r = [] {
    auto r = std::make_unique<GraphRig>();
    r->skeleton = procedural::make_humanoid_skeleton();
    const Clip walk = procedural::make_locomotion_cycle(procedural::Gait::kWalk).value().clip;
    const Clip run = procedural::make_locomotion_cycle(procedural::Gait::kRun).value().clip;
    const Clip clips[] = {sway(r->skeleton, "idle", "chest", 2.0f, 3.0f), walk, run, walk,
                          sway(r->skeleton, "turn", "hips", 0.6f, 45.0f)};
    for (const Clip& c : clips) r->packed.push_back(offline::pack_clip(c, r->skeleton).value());
    r->clips = std::make_unique<graph::ClipSet>(graph::ClipSet::create(r->skeleton, 0).value());
    const char* names[] = {"idle", "walk", "run", "strafe", "turn"};
    for (std::size_t i = 0; i < 5; ++i) (void)r->clips->add(names[i], r->packed[i]);

    using graph::Compare;
    graph::GraphDesc d;
    d.parameters = {{"vx", graph::ParameterType::kFloat, 0.0f},
                    {"vz", graph::ParameterType::kFloat, 0.0f},
                    {"speed", graph::ParameterType::kFloat, 0.0f},
                    {"jump", graph::ParameterType::kTrigger, 0.0f}};
    graph::MachineDesc m;
    m.name = "locomotion";
    graph::StateDesc move;
    move.name = "move";
    move.kind = graph::MotionKind::kBlend2D;
    move.x_parameter = "vx";
    move.y_parameter = "vz";
    move.samples = {{"idle", 0, 0, 1}, {"walk", 0, 1.4f, 1}, {"run", 0, 3.5f, 1}, {"strafe", -1.4f, 0, 1}, {"strafe", 1.4f, 0, 1}};
    m.states = {clip_state("idle", "idle", true), move, clip_state("start", "walk", false), clip_state("stop", "walk", false),
                clip_state("turn_l", "turn", false), clip_state("turn_r", "turn", false), clip_state("jump", "run", false),
                clip_state("land", "walk", false)};
    m.states[2].speed = 2.0f;
    m.states[3].speed = 2.0f;
    m.states[6].speed = 1.5f;
    m.states[7].speed = 3.0f;
    m.transitions = {
        edge("*", "jump", 0.1f, {{"jump", Compare::kTriggered, 0}}),
        edge("idle", "start", 0.15f, {{"speed", Compare::kGreater, 0.2f}}),
        edge("idle", "turn_l", 0.15f, {{"vx", Compare::kLess, -1.0f}}),
        edge("idle", "turn_r", 0.15f, {{"vx", Compare::kGreater, 1.0f}}),
        edge("start", "move", 0.2f, {}, 0.5f),
        edge("move", "stop", 0.2f, {{"speed", Compare::kLess, 0.2f}}),
        edge("stop", "idle", 0.2f, {}, 1.0f),
        edge("turn_l", "idle", 0.2f, {}, 1.0f),
        edge("turn_r", "idle", 0.2f, {}, 1.0f),
        edge("jump", "land", 0.1f, {}, 1.0f),
        edge("land", "move", 0.2f, {}, 1.0f),
    };
    d.machines = {m};
    d.layers = {graph::LayerDesc{"base", "locomotion"}};
    r->graph = std::make_unique<graph::Graph>(graph::compile_graph(d, *r->clips).value());
    r->vx = *r->graph->find_parameter("vx");
    r->vz = *r->graph->find_parameter("vz");
    r->jump = *r->graph->find_parameter("jump");
    return r;
  }();
  return *r;
}

// A stick pattern per character: mostly moving forward at varying speed with some strafe, now
// and then stopping (idle, turns, starts) and jumping, so every state and transition runs.
struct Stick {
  float vx, vz;
  bool jump;
};
Stick stick(std::size_t i, double t) {
  const double p = static_cast<double>(i) * 0.618;
  const double slow = std::sin(0.31 * t + p);
  const float vz = slow < -0.8 ? 0.0f : static_cast<float>(2.0 + 1.4 * std::sin(0.9 * t + 3.0 * p));
  const float vx = static_cast<float>(0.9 * std::sin(0.5 * t + 5.0 * p));
  const bool jump = std::fmod(t + p * 7.0, 9.0) < kDt;
  return {vx, vz, jump};
}

struct Character {
  graph::GraphInstance instance;
  std::vector<mat4> model;
  double t = 0.0;
  vec3 motion{0.0f};
};

struct Scratch {
  graph::EvaluationScratch eval;
  std::vector<runtime::SoaTransform> pose;
  explicit Scratch(const GraphRig& r)
      : eval(graph::EvaluationScratch::for_graph(*r.graph)), pose(runtime::soa_size(r.skeleton.joint_count())) {}
};

void update(const GraphRig& r, Character& c, std::size_t i, Scratch& s) {
  c.t += kDt;
  const Stick k = stick(i, c.t);
  (void)c.instance.set_float(r.vx, k.vx);
  (void)c.instance.set_float(r.vz, k.vz);
  (void)c.instance.set_float(std::uint16_t{2}, std::sqrt(k.vx * k.vx + k.vz * k.vz));
  if (k.jump) (void)c.instance.set_trigger(r.jump);
  (void)c.instance.advance(kDt);
  (void)c.instance.evaluate(s.eval, s.pose);
  c.motion += c.instance.root_motion().translation;  // what would move the capsule
  (void)runtime::local_to_model_soa(r.skeleton, s.pose, c.model);
}

int threads_of(benchmark::State& state) {
  return state.range(0) > 0 ? static_cast<int>(state.range(0)) : tbb::info::default_concurrency();
}

void counters(benchmark::State& state, int threads) {
  state.counters["characters"] = static_cast<double>(kCharacters);
  state.counters["threads"] = threads;
  state.counters["characters_per_ms"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(kCharacters) / 1000.0, benchmark::Counter::kIsRate);
  state.counters["joints"] = static_cast<double>(rig().skeleton.joint_count());
}

// range(0): threads (0 = all cores).
void BM_character_graph_1000(benchmark::State& state) {
  const GraphRig& r = rig();
  const int threads = threads_of(state);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  std::vector<Character> chars;
  chars.reserve(kCharacters);
  for (std::size_t i = 0; i < kCharacters; ++i)
    chars.push_back(Character{graph::GraphInstance::create(*r.graph), std::vector<mat4>(r.skeleton.joint_count()), 0.0, vec3(0.0f)});
  tbb::enumerable_thread_specific<Scratch> scratch([&r] { return Scratch(r); });
  // Warm up past the first starts, so the states are spread as they are in play.
  for (int f = 0; f < 120; ++f)
    for (std::size_t i = 0; i < kCharacters; ++i) update(r, chars[i], i, scratch.local());
  std::size_t leaves = 0, changes = 0;
  for (auto _ : state) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, kCharacters, 16), [&](const tbb::blocked_range<std::size_t>& b) {
      Scratch& s = scratch.local();
      for (std::size_t i = b.begin(); i < b.end(); ++i) update(r, chars[i], i, s);
    });
    benchmark::ClobberMemory();
  }
  for (const Character& c : chars) {
    changes += c.instance.state_changes().size();
    for (const graph::ActiveState& a : c.instance.active_states(0)) {
      const auto& st = r.graph->states()[a.state];
      for (std::uint32_t k = 0; k < st.sample_count; ++k) leaves += c.instance.sample_weight(st.first_sample + k) > 0.0f;
    }
  }
  counters(state, threads);
  state.counters["clips_per_character"] = static_cast<double>(leaves) / kCharacters;
  state.SetLabel("procedural humanoid, 8 states, 2D blend space of 5 clips, packed clips");
}

// The same sampling, blending and local-to-model without the graph: three packed clips (walk,
// run, strafe) at advancing times, weights from the same stick.
struct Bare {
  float time[3] = {0, 0, 0};
  std::vector<mat4> model;
};

void BM_character_bare_1000(benchmark::State& state) {
  const GraphRig& r = rig();
  const int threads = threads_of(state);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  const std::size_t groups = runtime::soa_size(r.skeleton.joint_count());
  std::vector<Bare> chars(kCharacters);
  for (Bare& c : chars) c.model.resize(r.skeleton.joint_count());
  struct Poses {
    std::vector<runtime::SoaTransform> p[3], out;
  };
  tbb::enumerable_thread_specific<Poses> scratch([groups] {
    Poses p;
    for (auto& x : p.p) x.resize(groups);
    p.out.resize(groups);
    return p;
  });
  const PackedClip* clips[3] = {&r.packed[1], &r.packed[2], &r.packed[3]};
  double t = 0.0;
  for (auto _ : state) {
    t += kDt;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, kCharacters, 16), [&](const tbb::blocked_range<std::size_t>& b) {
      Poses& s = scratch.local();
      for (std::size_t i = b.begin(); i < b.end(); ++i) {
        Bare& c = chars[i];
        const Stick k = stick(i, t);
        const float w1 = std::clamp(k.vz / 3.5f, 0.0f, 1.0f), w2 = std::clamp(std::abs(k.vx) / 1.4f, 0.0f, 1.0f);
        const float w[3] = {1.0f - w1, w1, w2};
        for (int j = 0; j < 3; ++j) {
          const float d = clips[j]->duration_s();
          c.time[j] += kDt;
          if (c.time[j] > d) c.time[j] -= d;
          (void)compress::sample_packed(*clips[j], c.time[j], s.p[j]);
        }
        const runtime::BlendInput in[] = {{s.p[0], w[0]}, {s.p[1], w[1]}, {s.p[2], w[2]}};
        (void)runtime::blend_soa(in, r.clips->rest_soa(), s.out);
        (void)runtime::local_to_model_soa(r.skeleton, s.out, c.model);
      }
    });
    benchmark::ClobberMemory();
  }
  counters(state, threads);
  state.counters["clips_per_character"] = 3;
  state.SetLabel("procedural humanoid, 3 packed clips blended, no graph");
}

BENCHMARK(BM_character_graph_1000)->ArgNames({"threads"})->Arg(1)->Arg(2)->UseRealTime();
BENCHMARK(BM_character_bare_1000)->ArgNames({"threads"})->Arg(1)->Arg(2)->UseRealTime();

}  // namespace
