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
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "anima/graph/graph.h"
#include "anima/importers/importers.h"
#include "anima/offline/bind_clip.h"
#include "anima/graph/instance.h"
#include "anima/offline/pack_clip.h"
#include "anima/procedural/humanoid.h"
#include "anima/runtime/pose.h"

namespace {

using namespace anima;

constexpr std::size_t kCharacters = 1000;
constexpr float kDt = 1.0f / 60.0f;

struct GraphRig {
  std::string label;
  Skeleton skeleton;
  std::vector<PackedClip> packed;  // idle, walk, run, strafe (a walk), turn
  std::unique_ptr<graph::ClipSet> clips;
  std::unique_ptr<graph::Graph> graph;
  std::uint16_t vx = 0, vz = 0, speed = 0, jump = 0;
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

std::filesystem::path graph_asset(const char* relative) {
  const char* env = std::getenv("ANIMA_ASSETS_DIR");
  return std::filesystem::path(env && *env ? env : ANIMA_DEFAULT_ASSETS_DIR) / relative;
}

// The five clips the graph plays ("idle", "walk", "run", "strafe", "turn"), packed: the procedural
// humanoid's (rig 0), or the pab files' (rig 1, 67 joints: crossarms, walk, jog, walk, crossarms),
// the rig of the bare pipeline's figures.
bool load_clips(std::int64_t which, GraphRig& r) {
  if (which == 0) {
    r.skeleton = procedural::make_humanoid_skeleton();
    const Clip walk = procedural::make_locomotion_cycle(procedural::Gait::kWalk).value().clip;
    const Clip run = procedural::make_locomotion_cycle(procedural::Gait::kRun).value().clip;
    const Clip clips[] = {sway(r.skeleton, "idle", "chest", 2.0f, 3.0f), walk, run, walk,
                          sway(r.skeleton, "turn", "hips", 0.6f, 45.0f)};
    for (const Clip& c : clips) r.packed.push_back(offline::pack_clip(c, r.skeleton).value());
    r.label = "procedural humanoid";
    return true;
  }
  auto sk = importers::load(graph_asset("fbx/pab/skeleton.fbx"));
  if (!sk) return false;
  r.skeleton = sk->skeleton;
  offline::CompressionOptions o;
  o.unit_m = sk->unit_m;
  std::vector<Clip> three;
  for (const char* rel : {"fbx/pab/crossarms.fbx", "fbx/pab/walk.fbx", "fbx/pab/jog.fbx"}) {
    auto a = importers::load(graph_asset(rel));
    if (!a || a->clips.empty()) return false;
    auto bound = offline::bind_clip_by_name(a->clips[0], a->skeleton, r.skeleton);
    if (!bound) return false;
    three.push_back(std::move(bound).value());
  }
  for (int k : {0, 1, 2, 1, 0}) {
    auto packed = offline::pack_clip(three[static_cast<std::size_t>(k)], r.skeleton, o);
    if (!packed) return false;
    r.packed.push_back(std::move(packed).value());
  }
  r.label = "pab";
  return true;
}

const GraphRig* rig(std::int64_t which) {
  static std::unique_ptr<GraphRig> rigs[2];
  static bool tried[2] = {false, false};
  const std::size_t w = which == 0 ? 0 : 1;
  if (tried[w]) return rigs[w].get();
  tried[w] = true;
  auto r = std::make_unique<GraphRig>();
  if (!load_clips(which, *r)) return nullptr;
  {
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
    r->speed = *r->graph->find_parameter("speed");
    r->jump = *r->graph->find_parameter("jump");
  }
  rigs[w] = std::move(r);
  return rigs[w].get();
}

// A stick pattern per character: mostly moving forward at varying speed with some strafe, now
// and then stopping (idle, turns, starts) and jumping, so every state and transition runs.
struct Stick {
  float vx, vz, speed;
  bool jump;
};
Stick stick(std::size_t i, double t) {
  const double p = static_cast<double>(i) * 0.618;
  const double slow = std::sin(0.31 * t + p);
  const float vz = slow < -0.8 ? 0.0f : static_cast<float>(2.0 + 1.4 * std::sin(0.9 * t + 3.0 * p));
  const float vx = static_cast<float>(0.9 * std::sin(0.5 * t + 5.0 * p));
  const bool jump = std::fmod(t + p * 7.0, 9.0) < kDt;
  return {vx, vz, std::sqrt(vx * vx + vz * vz), jump};
}

struct Character {
  graph::GraphInstance instance;
  std::vector<mat4> model;
  std::size_t frame = 0;
  vec3 motion{0.0f};
};

struct Scratch {
  graph::EvaluationScratch eval;
  std::vector<runtime::SoaTransform> pose;
  explicit Scratch(const GraphRig& r)
      : eval(graph::EvaluationScratch::for_graph(*r.graph)), pose(runtime::soa_size(r.skeleton.joint_count())) {}
};

// The sticks of kStickFrames frames for every character, computed once: the game's input is
// not the graph's cost (the bare side has none either).
constexpr std::size_t kStickFrames = 600;
const std::vector<Stick>& sticks() {
  static const std::vector<Stick> all = [] {
    std::vector<Stick> v(kStickFrames * kCharacters);
    for (std::size_t f = 0; f < kStickFrames; ++f)
      for (std::size_t i = 0; i < kCharacters; ++i) v[f * kCharacters + i] = stick(i, (static_cast<double>(f) + 1.0) * kDt);
    return v;
  }();
  return all;
}

void update(const GraphRig& r, Character& c, std::size_t i, Scratch& s, bool root_motion = true) {
  const Stick& k = sticks()[(c.frame++ % kStickFrames) * kCharacters + i];
  (void)c.instance.set_float(r.vx, k.vx);
  (void)c.instance.set_float(r.vz, k.vz);
  (void)c.instance.set_float(r.speed, k.speed);
  if (k.jump) (void)c.instance.set_trigger(r.jump);
  (void)c.instance.advance(kDt);
  (void)c.instance.evaluate(s.eval, s.pose);
  if (root_motion) c.motion += c.instance.root_motion().translation;  // what would move the capsule
  (void)runtime::local_to_model_soa(r.skeleton, s.pose, c.model);
}

int threads_of(benchmark::State& state) {
  return state.range(1) > 0 ? static_cast<int>(state.range(1)) : tbb::info::default_concurrency();
}

void counters(benchmark::State& state, const GraphRig& r, int threads) {
  state.counters["characters"] = static_cast<double>(kCharacters);
  state.counters["threads"] = threads;
  state.counters["characters_per_ms"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(kCharacters) / 1000.0, benchmark::Counter::kIsRate);
  state.counters["joints"] = static_cast<double>(r.skeleton.joint_count());
}

// range(0): the rig (0 procedural humanoid, 1 pab); range(1): threads (0 = all cores);
// range(2): 1 = root motion added up each frame (what drives a capsule), 0 = not asked for
// (the graph and its sampling alone).
void BM_character_graph_1000(benchmark::State& state) {
  const GraphRig* rp = rig(state.range(0));
  if (!rp) return state.SkipWithError("assets unavailable (set ANIMA_ASSETS_DIR)");
  const GraphRig& r = *rp;
  const int threads = threads_of(state);
  const bool root_motion = state.range(2) != 0;
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  std::vector<Character> chars;
  chars.reserve(kCharacters);
  for (std::size_t i = 0; i < kCharacters; ++i)
    chars.push_back(Character{graph::GraphInstance::create(*r.graph), std::vector<mat4>(r.skeleton.joint_count()), 0, vec3(0.0f)});
  tbb::enumerable_thread_specific<Scratch> scratch([&r] { return Scratch(r); });
  // Warm up past the first starts, so the states are spread as they are in play.
  for (int f = 0; f < 120; ++f)
    for (std::size_t i = 0; i < kCharacters; ++i) update(r, chars[i], i, scratch.local());
  std::size_t leaves = 0, changes = 0;
  for (auto _ : state) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, kCharacters, 16), [&](const tbb::blocked_range<std::size_t>& b) {
      Scratch& s = scratch.local();
      for (std::size_t i = b.begin(); i < b.end(); ++i) update(r, chars[i], i, s, root_motion);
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
  counters(state, r, threads);
  state.counters["clips_per_character"] = static_cast<double>(leaves) / kCharacters;
  state.SetLabel(r.label + ", 8 states, 2D blend space of 5 clips, packed clips" + (root_motion ? ", root motion" : ""));
}

// The same sampling, blending and local-to-model without the graph: what the graph sampled,
// recorded from a run of the same characters (per frame, per character: each clip played, its
// time and weight), replayed through compress::sample_packed, runtime::blend_soa_filled and
// local_to_model_soa. So both sides sample the same clips at the same times.
struct Leaf {
  const PackedClip* clip;
  float time, weight;
};
constexpr std::size_t kRecordedFrames = 120;
constexpr std::size_t kMaxLeaves = 6;
struct Recorded {
  std::uint8_t count = 0;
  Leaf leaf[kMaxLeaves];
};

std::vector<Recorded> record(const GraphRig& r) {
  {
    std::vector<Recorded> out(kRecordedFrames * kCharacters);
    std::vector<Character> chars;
    for (std::size_t i = 0; i < kCharacters; ++i)
      chars.push_back(Character{graph::GraphInstance::create(*r.graph), std::vector<mat4>(r.skeleton.joint_count()), 0, vec3(0.0f)});
    Scratch s(r);
    for (int f = 0; f < 120; ++f)
      for (std::size_t i = 0; i < kCharacters; ++i) update(r, chars[i], i, s);
    for (std::size_t f = 0; f < kRecordedFrames; ++f)
      for (std::size_t i = 0; i < kCharacters; ++i) {
        update(r, chars[i], i, s);
        Recorded& rec = out[f * kCharacters + i];
        for (const graph::ActiveState& a : chars[i].instance.active_states(0)) {
          const auto& st = r.graph->states()[a.state];
          for (std::uint32_t k = 0; k < st.sample_count; ++k) {
            const std::uint32_t sample = st.first_sample + k;
            const float w = a.weight * chars[i].instance.sample_weight(sample);
            if (!(w > 0.0f) || rec.count == kMaxLeaves) continue;
            const auto clip = r.graph->samples()[sample].clip;
            rec.leaf[rec.count++] = Leaf{r.clips->operator[](clip).packed, chars[i].instance.sample_time(sample), w};
          }
        }
      }
    return out;
  }
}

void BM_character_bare_1000(benchmark::State& state) {
  const GraphRig* rp = rig(state.range(0));
  if (!rp) return state.SkipWithError("assets unavailable (set ANIMA_ASSETS_DIR)");
  const GraphRig& r = *rp;
  static std::vector<Recorded> recordings[2];
  std::vector<Recorded>& rec = recordings[state.range(0) == 0 ? 0 : 1];
  if (rec.empty()) rec = record(r);
  const int threads = threads_of(state);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  const std::size_t groups = runtime::soa_size(r.skeleton.joint_count());
  std::vector<std::vector<mat4>> model(kCharacters, std::vector<mat4>(r.skeleton.joint_count()));
  struct Poses {
    std::vector<runtime::SoaTransform> p[kMaxLeaves], out;
  };
  tbb::enumerable_thread_specific<Poses> scratch([groups] {
    Poses p;
    for (auto& x : p.p) x.resize(groups);
    p.out.resize(groups);
    return p;
  });
  std::size_t frame = 0;
  double clips = 0.0;
  for (const Recorded& x : rec) clips += x.count;
  for (auto _ : state) {
    const Recorded* now = rec.data() + (frame++ % kRecordedFrames) * kCharacters;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, kCharacters, 16), [&](const tbb::blocked_range<std::size_t>& b) {
      Poses& s = scratch.local();
      runtime::BlendInput in[kMaxLeaves];
      for (std::size_t i = b.begin(); i < b.end(); ++i) {
        const Recorded& c = now[i];
        for (std::size_t k = 0; k < c.count; ++k) {
          (void)compress::sample_packed(*c.leaf[k].clip, c.leaf[k].time, s.p[k]);
          in[k] = runtime::BlendInput{s.p[k], c.leaf[k].weight};
        }
        (void)runtime::blend_soa_filled(std::span(in, c.count), r.clips->rest_soa(), s.out);
        (void)runtime::local_to_model_soa(r.skeleton, s.out, model[i]);
      }
    });
    benchmark::ClobberMemory();
  }
  counters(state, r, threads);
  state.counters["clips_per_character"] = clips / static_cast<double>(rec.size());
  state.SetLabel(r.label + ", the graph's clips replayed without it");
}

BENCHMARK(BM_character_graph_1000)->ArgNames({"rig", "threads", "root_motion"})->ArgsProduct({{0, 1}, {1, 2}, {0, 1}})->UseRealTime();
BENCHMARK(BM_character_bare_1000)->ArgNames({"rig", "threads"})->ArgsProduct({{0, 1}, {1, 2}})->UseRealTime();

}  // namespace
