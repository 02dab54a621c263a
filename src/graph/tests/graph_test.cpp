// GraphInstance: what plays, how fast, when transitions fire, what evaluate() outputs.
#include <gtest/gtest.h>

#include <random>

#include "anima/compress/packed_clip.h"
#include "anima/mixer/pose_ops.h"
#include "anima/runtime/pose.h"
#include "graph_fixture.h"

namespace anima::graph {
namespace {

using namespace testing;
using Pose = std::vector<runtime::SoaTransform>;

constexpr float kDt = 1.0f / 60.0f;

Graph compile(const GraphDesc& d, const ClipSet& set, GraphOptions o = {}) {
  auto g = compile_graph(d, set, o);
  EXPECT_TRUE(g) << g.error().where << ": " << g.error().what;
  return std::move(g).value();
}

std::size_t groups() { return runtime::soa_size(rig().skeleton.joint_count()); }
std::size_t joints() { return rig().skeleton.joint_count(); }

Pose sample(const PackedClip& c, float t) {
  Pose p(groups());
  EXPECT_TRUE(compress::sample_packed(c, t, p));
  return p;
}

Pose evaluate(GraphInstance& gi, EvaluationScratch& s) {
  Pose p(groups());
  auto st = gi.evaluate(s, p);
  EXPECT_TRUE(st) << st.error().what;
  return p;
}

GraphDesc one_state(const char* clip) {
  GraphDesc d;
  MachineDesc m;
  m.name = "m";
  m.states.push_back(clip_state(clip, clip));
  d.machines = {m};
  d.layers = {LayerDesc{"base", "m"}};
  return d;
}

std::uint16_t state(const Graph& g, const char* machine, const char* name) {
  return *g.find_state(*g.find_machine(machine), name);
}

TEST(GraphInstance, AClipStatePlaysItsClipAndMovesTheRootByItsStride) {
  const Rig& r = rig();
  const Graph g = compile(one_state("walk"), *r.clips);
  auto gi = GraphInstance::create(g);
  auto scratch = EvaluationScratch::for_graph(g);
  const float d = r.walk.clip.duration_s;
  const int frames = static_cast<int>(std::lround(3.0f * d / kDt));  // three cycles (to a frame)
  vec3 moved(0.0f);
  float worst = 0.0f;
  for (int f = 1; f <= frames; ++f) {
    ASSERT_TRUE(gi.advance(kDt));
    moved += gi.root_motion().translation;
    const float t = std::fmod(static_cast<float>(f) * kDt, d);
    worst = std::max(worst, max_abs_diff(evaluate(gi, scratch), sample(r.walk_p, t), joints()));
  }
  EXPECT_LT(worst, 1e-4f);  // the same clip at the same time (times accumulate in double)
  const float expected = r.walk.speed_mps * static_cast<float>(frames) * kDt;
  EXPECT_NEAR(moved.z, expected, 2e-3f);
  EXPECT_NEAR(moved.x, 0.0f, 2e-3f);
}

TEST(GraphInstance, RootMotionIsTheSameWhetherOrNotEvaluateSampledTheRoot) {
  const Rig& r = rig();
  const Graph g = compile(locomotion_desc(), *r.clips);
  auto a = GraphInstance::create(g), b = GraphInstance::create(g);
  auto scratch = EvaluationScratch::for_graph(g);
  Pose pose(groups());
  vec3 ta(0.0f), tb(0.0f);
  float ya = 0.0f, yb = 0.0f;
  for (int f = 0; f < 300; ++f) {
    const float speed = 2.0f + 1.9f * std::sin(f * 0.05f);
    ASSERT_TRUE(a.set_float("speed", speed));
    ASSERT_TRUE(b.set_float("speed", speed));
    ASSERT_TRUE(a.advance(kDt));
    ASSERT_TRUE(b.advance(kDt));
    ASSERT_TRUE(a.evaluate(scratch, pose));  // a reads the root from its samples, b samples it
    ta += a.root_motion().translation, ya += a.root_motion().yaw_rad;
    tb += b.root_motion().translation, yb += b.root_motion().yaw_rad;
    EXPECT_LT(glm::length(a.root_motion().translation - b.root_motion().translation), 1e-5f) << f;
  }
  EXPECT_GT(ta.z, 5.0f);
  EXPECT_LT(glm::length(ta - tb), 1e-4f);
  EXPECT_NEAR(ya, yb, 1e-5f);
}

TEST(GraphInstance, ABlendSpaceKeepsItsClipsInPhaseAtTheWeightedCycleRate) {
  const Rig& r = rig();
  const Graph g = compile(locomotion_desc(), *r.clips);
  auto gi = GraphInstance::create(g);
  ASSERT_TRUE(gi.set_float("speed", 2.45f));  // halfway: 0.5 walk, 0.5 run
  for (int f = 0; f < 30; ++f) ASSERT_TRUE(gi.advance(kDt));  // through the 0.2 s fade
  const std::uint16_t move = state(g, "base", "move");
  ASSERT_EQ(gi.current_state(0), move);
  ASSERT_EQ(gi.active_states(0).size(), 1u);
  const double u0 = gi.phase(move);
  const float wd = r.walk.clip.duration_s, rd = r.run.clip.duration_s;
  const double cycle = 0.5 * wd + 0.5 * rd;  // sum(w d) / sum(w s)
  vec3 moved(0.0f);
  const int frames = 240;
  for (int f = 0; f < frames; ++f) {
    ASSERT_TRUE(gi.advance(kDt));
    moved += gi.root_motion().translation;
    // Both clips at the same fraction of their cycles.
    const std::uint32_t s0 = g.states()[move].first_sample;
    EXPECT_NEAR(gi.sample_time(s0) / wd, gi.sample_time(s0 + 1) / rd, 1e-4f);
  }
  EXPECT_NEAR(gi.phase(move) - u0, frames * kDt / cycle, 1e-6);
  const double stride = 0.5 * r.walk.stride_m + 0.5 * r.run.stride_m;
  EXPECT_NEAR(moved.z, stride * frames * kDt / cycle, 5e-3);
}

TEST(GraphInstance, SyncMarkersLineUpClipsWhoseStepsFallAtDifferentFractions) {
  const Rig& r = rig();
  auto set = ClipSet::create(r.skeleton, 0).value();
  const ClipId walk = set.add("walk", r.walk_p).value();
  const ClipId run = set.add("run", r.run_p).value();
  ASSERT_TRUE(set.add("idle", r.idle_p));
  ASSERT_TRUE(set.add("wave", r.wave_p));
  const float wd = r.walk.clip.duration_s, rd = r.run.clip.duration_s;
  const float walk_markers[] = {0.1f * wd, 0.6f * wd};  // steps at 10% and 60%
  const float run_markers[] = {0.0f, 0.3f * rd};        // steps at 0% and 30%: a limp
  ASSERT_TRUE(set.set_sync_markers(walk, walk_markers));
  ASSERT_TRUE(set.set_sync_markers(run, run_markers));
  const Graph g = compile(locomotion_desc(), set);
  auto gi = GraphInstance::create(g);
  ASSERT_TRUE(gi.set_float("speed", 2.0f));
  const std::uint16_t move = state(g, "base", "move");
  const std::uint32_t s0 = g.states()[move].first_sample;
  // Segment and fraction inside it, from a clip's time and its markers.
  auto where = [](float t, std::span<const float> m, float d) {
    const float a = m[0], b = m[1];
    if (t >= a && t < b) return 0.0f + (t - a) / (b - a);
    const float tt = t < a ? t + d : t;
    return 1.0f + (tt - b) / (a + d - b);
  };
  int checked = 0;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> dt(0.001f, 0.05f);
  for (int f = 0; f < 400; ++f) {
    ASSERT_TRUE(gi.advance(dt(rng)));
    if (gi.current_state(0) != move) continue;
    const float a = where(gi.sample_time(s0), walk_markers, wd);
    const float b = where(gi.sample_time(s0 + 1), run_markers, rd);
    const float diff = std::abs(a - b);
    EXPECT_LT(std::min(diff, 2.0f - diff), 1e-3f) << "frame " << f;
    ++checked;
  }
  EXPECT_GT(checked, 300);
}

TEST(GraphInstance, ACrossFadeBlendsBothStatesByItsProgress) {
  const Rig& r = rig();
  const Graph g = compile(locomotion_desc(), *r.clips);
  auto gi = GraphInstance::create(g);
  auto scratch = EvaluationScratch::for_graph(g);
  for (int f = 0; f < 10; ++f) ASSERT_TRUE(gi.advance(kDt));
  ASSERT_TRUE(gi.set_float("speed", 1.4f));  // walk alone
  ASSERT_TRUE(gi.advance(kDt));
  ASSERT_EQ(gi.state_changes().size(), 1u);
  EXPECT_EQ(gi.state_changes()[0].to, state(g, "base", "move"));
  for (int f = 1; f <= 11; ++f) {  // 12 frames make the 0.2 s
    ASSERT_TRUE(gi.advance(kDt));
    const auto active = gi.active_states(0);
    ASSERT_EQ(active.size(), 2u);
    const float fade = active[1].fade;
    EXPECT_NEAR(fade, f * kDt / 0.2f, 1e-5f);
    // What evaluate() shows: idle and walk at their times, blended by the fade.
    const std::uint16_t idle = state(g, "base", "idle"), move = state(g, "base", "move");
    const Pose a = sample(r.idle_p, gi.sample_time(g.states()[idle].first_sample));
    const Pose b = sample(r.walk_p, gi.sample_time(g.states()[move].first_sample));
    Pose expected(groups());
    const runtime::BlendInput in[] = {{b, fade}, {a, 1.0f - fade}};
    ASSERT_TRUE(runtime::blend_soa(in, r.clips->rest_soa(), expected));
    EXPECT_LT(max_abs_diff(evaluate(gi, scratch), expected, joints()), 1e-6f) << f;
  }
  ASSERT_TRUE(gi.advance(kDt));
  EXPECT_EQ(gi.active_states(0).size(), 1u);  // done: idle dropped
}

TEST(GraphInstance, AnExitPhaseWaitsForThatPointOfTheCycle) {
  const Rig& r = rig();
  GraphDesc d = locomotion_desc();
  d.machines[0].transitions[1].exit_phase = 0.5f;  // stop on the right foot
  const Graph g = compile(d, *r.clips);
  auto gi = GraphInstance::create(g);
  ASSERT_TRUE(gi.set_float("speed", 1.4f));
  const std::uint16_t move = state(g, "base", "move");
  while (!(gi.current_state(0) == move && gi.phase(move) > 1.1)) ASSERT_TRUE(gi.advance(kDt));
  ASSERT_TRUE(gi.set_float("speed", 0.0f));
  int fired = -1;
  double before = 0.0, after = 0.0;
  for (int f = 0; f < 120 && fired < 0; ++f) {
    before = gi.phase(move);
    ASSERT_TRUE(gi.advance(kDt));
    if (!gi.state_changes().empty()) fired = f, after = gi.phase(move);
  }
  ASSERT_GE(fired, 0);
  // It fired on the frame whose playback crossed phase 1.5, not before.
  EXPECT_LT(before, 1.5);
  EXPECT_GE(after, 1.5);
  EXPECT_EQ(gi.current_state(0), state(g, "base", "idle"));
}

TEST(GraphInstance, EventsFireOncePerCrossingFromTheDominantSample) {
  const Rig& r = rig();
  const Graph g = compile(locomotion_desc(), *r.clips);
  auto gi = GraphInstance::create(g);
  ASSERT_TRUE(gi.set_float("speed", 2.0f));
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> dt(0.0f, 0.2f);
  const std::uint16_t move = state(g, "base", "move");
  while (gi.current_state(0) != move || gi.active_states(0).size() != 1) ASSERT_TRUE(gi.advance(kDt));
  const double u0 = gi.phase(move);
  int steps = 0;
  for (int f = 0; f < 500; ++f) {
    ASSERT_TRUE(gi.advance(dt(rng)));
    for (const GraphEvent& e : gi.events()) {
      EXPECT_EQ(e.clip, r.walk_id);  // walk weighs more at 2.0 m/s
      ++steps;
    }
  }
  const double u1 = gi.phase(move);
  // Steps at phase 0 and 0.5 of every cycle, in (u0, u1].
  const int expected = static_cast<int>(std::floor(2.0 * u1) - std::floor(2.0 * u0));
  EXPECT_EQ(steps, expected);
  EXPECT_GT(expected, 40);
}

GraphDesc jump_desc() {
  GraphDesc d = locomotion_desc();
  StateDesc jump = clip_state("jump", "wave", false);  // a one-shot
  d.machines[0].states.push_back(jump);
  d.machines[0].transitions.insert(d.machines[0].transitions.begin(),
                                   transition("*", "jump", 0.1f,
                                              {{"jump", Compare::kTriggered, 0}, {"grounded", Compare::kIsTrue, 0}}));
  TransitionDesc land = transition("jump", "idle", 0.1f);
  land.exit_phase = 1.0f;
  d.machines[0].transitions.push_back(land);
  return d;
}

TEST(GraphInstance, TriggersAreConsumedByTheirTransitionOrExpire) {
  const Rig& r = rig();
  const Graph g = compile(jump_desc(), *r.clips);
  const std::uint16_t jump = state(g, "base", "jump"), idle = state(g, "base", "idle");
  const std::uint16_t trig = *g.find_parameter("jump");
  {
    auto gi = GraphInstance::create(g);
    ASSERT_TRUE(gi.set_trigger(trig));
    ASSERT_TRUE(gi.advance(kDt));
    EXPECT_EQ(gi.current_state(0), jump);
    EXPECT_EQ(gi.value(trig), 0.0f);  // consumed
    // The one-shot plays to its end (1 s) and lands.
    double t = 0.0;
    while (gi.current_state(0) == jump && t < 3.0) {
      ASSERT_TRUE(gi.advance(kDt));
      t += kDt;
    }
    EXPECT_NEAR(t, 1.0, 2.0 * kDt);
    EXPECT_EQ(gi.current_state(0), idle);
  }
  {
    // Airborne: the press waits (an input buffer) and counts if we land in time...
    auto gi = GraphInstance::create(g);
    ASSERT_TRUE(gi.set_bool("grounded", false));
    ASSERT_TRUE(gi.set_trigger(trig));
    for (int f = 0; f < 9; ++f) ASSERT_TRUE(gi.advance(kDt));  // 0.15 s
    EXPECT_EQ(gi.value(trig), 1.0f);
    ASSERT_TRUE(gi.set_bool("grounded", true));
    ASSERT_TRUE(gi.advance(kDt));
    EXPECT_EQ(gi.current_state(0), jump);
  }
  {
    // ...and expires after trigger_lifetime_s if we do not.
    auto gi = GraphInstance::create(g);
    ASSERT_TRUE(gi.set_bool("grounded", false));
    ASSERT_TRUE(gi.set_trigger(trig));
    for (int f = 0; f < 16; ++f) ASSERT_TRUE(gi.advance(kDt));  // 0.267 s > 0.25 s
    EXPECT_EQ(gi.value(trig), 0.0f);
    ASSERT_TRUE(gi.set_bool("grounded", true));
    ASSERT_TRUE(gi.advance(kDt));
    EXPECT_NE(gi.current_state(0), jump);
  }
}

TEST(GraphInstance, InertializationStartsFromWhatWasShownAndEndsOnTheTarget) {
  const Rig& r = rig();
  GraphDesc d = locomotion_desc();
  d.machines[0].transitions[0].blend = TransitionBlend::kInertialize;
  d.machines[0].transitions[0].duration_s = 0.3f;
  const Graph g = compile(d, *r.clips);
  ASSERT_TRUE(g.layers()[0].inertializes);
  auto gi = GraphInstance::create(g);
  auto scratch = EvaluationScratch::for_graph(g);
  Pose shown;
  for (int f = 0; f < 40; ++f) {
    ASSERT_TRUE(gi.advance(kDt));
    shown = evaluate(gi, scratch);
  }
  ASSERT_TRUE(gi.set_float("speed", 3.5f));  // run
  ASSERT_TRUE(gi.advance(kDt));
  ASSERT_EQ(gi.active_states(0).size(), 1u);  // no second pose: the run alone plays
  const std::uint16_t move = state(g, "base", "move");
  const std::uint32_t run_sample = g.states()[move].first_sample + 1;
  Pose target = sample(r.run_p, gi.sample_time(run_sample));
  const float jump = max_angle(shown, target, joints());
  ASSERT_GT(jump, glm::radians(60.0f));  // switching would pop this much (measured 100 degrees)
  Pose out = evaluate(gi, scratch);
  EXPECT_LT(max_angle(out, shown, joints()), glm::radians(0.5f));  // continuous (measured 0.16 degrees)
  // The offset decays without overshoot, and is gone after the duration.
  float last = max_angle(out, target, joints());
  for (int f = 2; f <= 24; ++f) {
    ASSERT_TRUE(gi.advance(kDt));
    out = evaluate(gi, scratch);
    target = sample(r.run_p, gi.sample_time(run_sample));
    const float offset = max_angle(out, target, joints());
    EXPECT_LE(offset, last + 1e-3f) << "frame " << f;
    last = offset;
    if (f * kDt >= 0.3f + 1e-4f) {
      EXPECT_LT(max_abs_diff(out, target, joints()), 1e-6f) << "frame " << f;
    }
  }
  EXPECT_FALSE(gi.inertializing(0));
}

TEST(GraphInstance, ASyncedTransitionStartsAtTheSourcesPhase) {
  const Rig& r = rig();
  GraphDesc d;
  d.parameters = {{"fast", ParameterType::kBool, 0.0f}};
  MachineDesc m;
  m.name = "m";
  m.states = {clip_state("walk", "walk"), clip_state("run", "run")};
  TransitionDesc t = transition("walk", "run", 0.2f, {{"fast", Compare::kIsTrue, 0}});
  t.sync = true;
  m.transitions = {t, transition("run", "walk", 0.2f, {{"fast", Compare::kIsFalse, 0}})};
  d.machines = {m};
  d.layers = {LayerDesc{"base", "m"}};
  const Graph g = compile(d, *r.clips);
  auto gi = GraphInstance::create(g);
  for (int f = 0; f < 50; ++f) ASSERT_TRUE(gi.advance(kDt));
  const std::uint16_t walk = state(g, "m", "walk"), run = state(g, "m", "run");
  const double u = gi.phase(walk);
  ASSERT_TRUE(gi.set_bool("fast", true));
  ASSERT_TRUE(gi.advance(kDt));
  ASSERT_EQ(gi.current_state(0), run);
  const double walk_after = gi.phase(walk);
  EXPECT_NEAR(gi.phase(run), walk_after - std::floor(walk_after), 1e-9);
  EXPECT_GT(walk_after, u);
}

TEST(GraphInstance, AMaskedLayerLeavesTheLegsOfTheBaseUntouched) {
  const Rig& r = rig();
  const Graph g = compile(locomotion_desc(), *r.clips);
  auto with = GraphInstance::create(g), without = GraphInstance::create(g);
  auto scratch = EvaluationScratch::for_graph(g);
  ASSERT_TRUE(with.set_float("wave", 1.0f));
  for (auto* gi : {&with, &without}) {
    ASSERT_TRUE(gi->set_float("speed", 1.4f));
    for (int f = 0; f < 37; ++f) ASSERT_TRUE(gi->advance(kDt));
  }
  const Pose a = evaluate(with, scratch), b = evaluate(without, scratch);
  const Skeleton& sk = r.skeleton;
  const auto mask = mixer::joint_subtree_mask(sk, "spine").value();
  float legs = 0.0f, arm = 0.0f;
  for (const char* leg : {"upper_leg_l", "lower_leg_r", "foot_l", "hips", "root"}) {
    const auto j = static_cast<std::size_t>(sk.find(leg));
    ASSERT_EQ(mask[j], 0.0f);
    const std::size_t gi = j / 4, l = j % 4;
    legs = std::max({legs, std::abs(a[gi].qx[l] - b[gi].qx[l]), std::abs(a[gi].qw[l] - b[gi].qw[l]),
                     std::abs(a[gi].tz[l] - b[gi].tz[l])});
  }
  EXPECT_EQ(legs, 0.0f);  // bit for bit
  const auto j = static_cast<std::size_t>(sk.find("upper_arm_r"));
  const quat qa(a[j / 4].qw[j % 4], a[j / 4].qx[j % 4], a[j / 4].qy[j % 4], a[j / 4].qz[j % 4]);
  const quat qb(b[j / 4].qw[j % 4], b[j / 4].qx[j % 4], b[j / 4].qy[j % 4], b[j / 4].qz[j % 4]);
  arm = 2.0f * std::acos(std::min(1.0f, std::abs(glm::dot(qa, qb))));
  EXPECT_GT(arm, glm::radians(10.0f));  // the wave shows on the arm
}

TEST(GraphInstance, ANestedMachineRestartsAtItsEntryWhenEnteredAfresh) {
  const Rig& r = rig();
  GraphDesc d = locomotion_desc();
  d.machines[0].name = "ground";
  MachineDesc top;
  top.name = "top";
  StateDesc ground;
  ground.name = "ground";
  ground.kind = MotionKind::kMachine;
  ground.machine = "ground";
  top.states = {ground, clip_state("air", "wave")};
  top.transitions = {transition("ground", "air", 0.1f, {{"grounded", Compare::kIsFalse, 0}}),
                     transition("air", "ground", 0.1f, {{"grounded", Compare::kIsTrue, 0}})};
  d.machines.push_back(top);
  d.layers[0].machine = "top";
  const Graph g = compile(d, *r.clips);
  auto gi = GraphInstance::create(g);
  const std::uint16_t ground_m = *g.find_machine("ground");
  const std::uint16_t move = state(g, "ground", "move"), idle = state(g, "ground", "idle");
  ASSERT_TRUE(gi.set_float("speed", 1.4f));
  for (int f = 0; f < 30; ++f) ASSERT_TRUE(gi.advance(kDt));
  EXPECT_EQ(gi.current_state(ground_m), move);
  // Off the ground briefly: "ground" fades out but keeps its state when it comes back.
  ASSERT_TRUE(gi.set_bool("grounded", false));
  ASSERT_TRUE(gi.advance(kDt));
  ASSERT_TRUE(gi.set_bool("grounded", true));
  ASSERT_TRUE(gi.advance(kDt));
  EXPECT_EQ(gi.current_state(ground_m), move);
  EXPECT_TRUE(gi.machine_running(ground_m));
  // Long enough for "ground" to fade out completely: it comes back at its entry (idle), which
  // then leaves for move again as the speed says.
  ASSERT_TRUE(gi.set_bool("grounded", false));
  for (int f = 0; f < 30; ++f) ASSERT_TRUE(gi.advance(kDt));
  EXPECT_FALSE(gi.machine_running(ground_m));
  ASSERT_TRUE(gi.set_bool("grounded", true));
  ASSERT_TRUE(gi.advance(kDt));
  EXPECT_EQ(gi.current_state(ground_m), idle);
  ASSERT_TRUE(gi.advance(kDt));
  EXPECT_EQ(gi.current_state(ground_m), move);
}

TEST(GraphInstance, ANonInterruptibleTransitionFinishesBeforeTheNextOne) {
  const Rig& r = rig();
  GraphDesc d = locomotion_desc();
  d.machines[0].transitions[0].interruptible = false;
  d.machines[0].transitions[0].duration_s = 0.5f;
  const Graph g = compile(d, *r.clips);
  auto gi = GraphInstance::create(g);
  ASSERT_TRUE(gi.set_float("speed", 1.4f));
  ASSERT_TRUE(gi.advance(kDt));
  ASSERT_TRUE(gi.set_float("speed", 0.0f));
  int frames = 0;
  while (gi.current_state(0) == state(g, "base", "move") && frames < 100) {
    ASSERT_TRUE(gi.advance(kDt));
    ++frames;
  }
  EXPECT_NEAR(frames * kDt, 0.5f, 1.5f * kDt);
}

TEST(GraphInstance, InterruptedFadesBlendOnFromWhatIsShownWithinTheStackLimit) {
  const Rig& r = rig();
  GraphOptions o;
  o.max_fading_states = 2;
  const Graph g = compile(locomotion_desc(), *r.clips, o);
  auto gi = GraphInstance::create(g);
  auto scratch = EvaluationScratch::for_graph(g);
  const std::uint16_t idle = state(g, "base", "idle"), move = state(g, "base", "move");
  float worst_jump = 0.0f;
  for (int f = 0; f < 60; ++f) {
    // The weight each state had before this frame's transition.
    float before[2] = {0.0f, 0.0f};
    for (const ActiveState& a : gi.active_states(0)) before[a.state == move] += a.weight;
    ASSERT_TRUE(gi.set_float("speed", f % 2 ? 0.0f : 1.4f));  // flip every frame
    ASSERT_TRUE(gi.advance(kDt));
    ASSERT_EQ(gi.state_changes().size(), 1u) << f;
    const auto active = gi.active_states(0);
    EXPECT_LE(active.size(), 3u);
    float sum = 0.0f, after[2] = {0.0f, 0.0f};
    for (const ActiveState& a : active) sum += a.weight, after[a.state == move] += a.weight;
    EXPECT_NEAR(sum, 1.0f, 1e-6f);
    // A transition starts at weight 0; the rest moves only by one frame of fade (and what a
    // full stack renormalizes), never by a jump to another state.
    worst_jump = std::max(worst_jump, std::abs(after[0] - before[0]));
    const Pose p = evaluate(gi, scratch);
    for (const auto& grp : p)
      for (int l = 0; l < 4; ++l) ASSERT_TRUE(std::isfinite(grp.qw[l]) && std::isfinite(grp.tx[l]));
  }
  EXPECT_LT(worst_jump, 0.2f);
  (void)idle;
}

TEST(GraphInstance, BadCallsAreErrorsThatChangeNothing) {
  const Graph g = compile(locomotion_desc(), *rig().clips);
  auto gi = GraphInstance::create(g);
  EXPECT_FALSE(gi.advance(-1.0f));
  EXPECT_FALSE(gi.advance(std::nanf("")));
  EXPECT_FALSE(gi.set_float("speed", std::nanf("")));
  EXPECT_FALSE(gi.set_float("grounded", 1.0f));
  EXPECT_FALSE(gi.set_bool("speed", true));
  EXPECT_FALSE(gi.set_trigger("speed"));
  EXPECT_FALSE(gi.set_float("nope", 1.0f));
  EXPECT_EQ(gi.time_s(), 0.0);
  auto scratch = EvaluationScratch::for_graph(g);
  Pose small(1);
  EXPECT_FALSE(gi.evaluate(scratch, small));
}

}  // namespace
}  // namespace anima::graph
