#include <gtest/gtest.h>

#include "graph_fixture.h"

namespace anima::graph {
namespace {

using namespace testing;

// The error of compiling `d`: its place and what it says.
std::string error_of(const GraphDesc& d) {
  auto g = compile_graph(d, *rig().clips);
  if (g) return "(compiled)";
  return g.error().where + ": " + g.error().what;
}

void expect_error(const GraphDesc& d, const std::string& where, const std::string& what) {
  const std::string e = error_of(d);
  EXPECT_NE(e.find(where + ":"), std::string::npos) << e;
  EXPECT_NE(e.find(what), std::string::npos) << e;
}

TEST(GraphCompile, TheLocomotionGraphCompilesWithItsNamesResolved) {
  auto g = compile_graph(locomotion_desc(), *rig().clips);
  ASSERT_TRUE(g) << g.error().where << ": " << g.error().what;
  EXPECT_EQ(g->states().size(), 3u);
  EXPECT_EQ(g->layers().size(), 2u);
  const auto base = g->find_machine("base");
  ASSERT_TRUE(base);
  const auto move = g->find_state(*base, "move");
  ASSERT_TRUE(move);
  EXPECT_EQ(g->states()[*move].sample_count, 2);
  EXPECT_EQ(g->states()[*move].outgoing_count, 1);
  EXPECT_EQ(g->layers()[0].max_leaves, 3u);  // idle, walk, run
  EXPECT_EQ(g->layers()[1].mask.size(), runtime::soa_size(rig().skeleton.joint_count()) * 4);
  EXPECT_EQ(g->layers()[1].mask[static_cast<std::size_t>(rig().skeleton.find("upper_leg_l"))], 0.0f);
  EXPECT_EQ(g->layers()[1].mask[static_cast<std::size_t>(rig().skeleton.find("head"))], 1.0f);
}

TEST(GraphCompile, ErrorsSayWhereAndWhat) {
  {
    auto d = locomotion_desc();
    d.machines[0].states[1].samples[1].clip = "sprint";
    expect_error(d, "machines[0].states[1].blend1d.samples[1].clip", "no clip 'sprint'");
  }
  {
    auto d = locomotion_desc();
    d.machines[0].transitions[0].conditions[0].parameter = "velocity";
    expect_error(d, "machines[0].transitions[0].when[0].parameter", "no parameter 'velocity'");
  }
  {
    auto d = locomotion_desc();
    d.machines[0].transitions[0].conditions[0].parameter = "jump";  // a trigger compared with >
    expect_error(d, "machines[0].transitions[0].when[0].parameter", "is a trigger");
  }
  {
    auto d = locomotion_desc();
    d.machines[0].states[1].x_parameter = "grounded";
    expect_error(d, "machines[0].states[1].blend1d.parameter", "must be a float");
  }
  {
    auto d = locomotion_desc();
    d.machines[0].transitions.erase(d.machines[0].transitions.begin());  // nothing leads to move
    expect_error(d, "machines[0].states[1]", "cannot be reached");
  }
  {
    auto d = locomotion_desc();
    d.machines[0].transitions[0].duration_s = 0.0f;
    d.machines[0].transitions[1].duration_s = 0.0f;
    d.machines[0].transitions[1].conditions.clear();
    d.machines[0].transitions[0].conditions.clear();
    expect_error(d, "machines[0].transitions", "form a cycle: 'idle' -> 'move' -> 'idle'");
  }
  {
    // The same instant loop gated by a trigger is fine: firing consumes the trigger.
    auto d = locomotion_desc();
    for (auto& t : d.machines[0].transitions) t.duration_s = 0.0f, t.conditions = {{"jump", Compare::kTriggered, 0.0f}};
    EXPECT_EQ(error_of(d), "(compiled)");
  }
  {
    auto d = locomotion_desc();
    d.layers[1].machine = "base";
    expect_error(d, "layers[1].machine", "used more than once");
  }
  {
    auto d = locomotion_desc();
    d.machines[1].states.push_back(StateDesc{});
    d.machines[1].states.back().name = "self";
    d.machines[1].states.back().kind = MotionKind::kMachine;
    d.machines[1].states.back().machine = "upper";
    expect_error(d, "machines[1].states[1].machine", "used more than once");
  }
  {
    auto d = locomotion_desc();
    d.layers[1].mask_joint = "tail";
    expect_error(d, "layers[1].mask", "no joint 'tail'");
  }
  {
    auto d = locomotion_desc();
    d.machines[0].transitions.push_back(transition("*", "idle", 0.2f));
    d.machines[0].transitions.back().to_self = true;
    expect_error(d, "machines[0].transitions[2].blend", "cannot cross-fade with itself");
  }
  {
    auto d = locomotion_desc();
    d.machines[0].states[0].name = "move";
    expect_error(d, "machines[0].states[1].name", "defined twice");
  }
  {
    auto d = locomotion_desc();
    d.machines[0].transitions[0].exit_phase = 1.5f;
    expect_error(d, "machines[0].transitions[0].exit_phase", "fraction of the cycle");
  }
  {
    auto d = locomotion_desc();
    d.layers[0].mask_joint = "spine";
    expect_error(d, "layers[0]", "base layer");
  }
  {
    auto d = locomotion_desc();
    StateDesc flat;
    flat.name = "flat";
    flat.kind = MotionKind::kBlend2D;
    flat.x_parameter = flat.y_parameter = "speed";
    flat.samples = {{"walk", 0, 0, 1}, {"run", 1, 1, 1}, {"idle", 2, 2, 1}};
    d.machines[0].states.push_back(flat);
    d.machines[0].transitions.push_back(transition("idle", "flat", 0.2f));
    expect_error(d, "machines[0].states[2].blend2d.samples", "line");
  }
}

TEST(GraphCompile, BlendSpaceClipsNeedTheSameSyncMarkerCount) {
  // A set of its own: markers are per clip set.
  const Rig& r = rig();
  auto set = ClipSet::create(r.skeleton, 0).value();
  const ClipId walk = set.add("walk", r.walk_p).value();
  ASSERT_TRUE(set.add("run", r.run_p));
  ASSERT_TRUE(set.add("idle", r.idle_p));
  ASSERT_TRUE(set.add("wave", r.wave_p));
  const float markers[] = {0.0f, r.walk.clip.duration_s / 2};
  ASSERT_TRUE(set.set_sync_markers(walk, markers));
  auto g = compile_graph(locomotion_desc(), set);
  ASSERT_FALSE(g);
  EXPECT_EQ(g.error().where, "machines[0].states[1].blend1d.samples[1].clip");
  EXPECT_NE(g.error().what.find("has 1 sync markers"), std::string::npos) << g.error().what;
  const float bad[] = {0.5f, 0.2f};  // not increasing
  EXPECT_FALSE(set.set_sync_markers(walk, bad));
}

}  // namespace
}  // namespace anima::graph
