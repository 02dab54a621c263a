// Counts heap allocations made while a graph instance runs its per-frame calls.
#include <gtest/gtest.h>

#include <cstdlib>

#include "graph_fixture.h"
#include "anima/test/count_allocations.h"

namespace anima::graph {
namespace {

TEST(GraphNoAlloc, AdvanceAndEvaluateDoNotAllocate) {
  using namespace testing;
  GraphDesc d = locomotion_desc();
  d.machines[0].transitions[1].blend = TransitionBlend::kInertialize;
  d.machines[0].states.push_back(clip_state("jump", "wave", false));
  d.machines[0].transitions.push_back(transition("*", "jump", 0.1f, {{"jump", Compare::kTriggered, 0}}));
  TransitionDesc land = transition("jump", "idle", 0.2f);
  land.exit_phase = 1.0f;
  d.machines[0].transitions.push_back(land);
  const Graph g = compile_graph(d, *rig().clips).value();
  auto gi = GraphInstance::create(g);
  auto scratch = EvaluationScratch::for_graph(g);
  std::vector<runtime::SoaTransform> pose(runtime::soa_size(rig().skeleton.joint_count()));
  const std::uint16_t speed = *g.find_parameter("speed"), wave = *g.find_parameter("wave"), jump = *g.find_parameter("jump");
  std::size_t changes = 0, events = 0;
  test::AllocationCount count;
  for (int f = 0; f < 600; ++f) {
    const float t = f / 60.0f;
    (void)gi.set_float(speed, 2.0f + 2.0f * std::sin(t));
    (void)gi.set_float(wave, t > 5.0f ? 1.0f : 0.0f);
    if (f % 251 == 0) (void)gi.set_trigger(jump);
    ASSERT_TRUE(gi.advance(1.0f / 60.0f));
    ASSERT_TRUE(gi.evaluate(scratch, pose));
    changes += gi.state_changes().size();
    events += gi.events().size();
  }
  EXPECT_EQ(count.stop(), 0);
  EXPECT_GT(changes, 8u);  // the run went through transitions, inertialization and one-shots
  EXPECT_GT(events, 10u);
}

}  // namespace
}  // namespace anima::graph
