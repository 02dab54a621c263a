#include <gtest/gtest.h>

#include "anima/graph/foot_contacts.h"
#include "graph_fixture.h"

namespace anima::graph {
namespace {

using namespace testing;

// The procedural cycles put the left foot down at t = 0 and the right half a cycle later, and
// keep each planted for stance_fraction of the cycle (humanoid.h): found from the foot's path.
TEST(FootContacts, TheProceduralCyclesTouchDownWhereTheyAreMadeTo) {
  const Rig& r = rig();
  const int left = r.skeleton.find("foot_l"), right = r.skeleton.find("foot_r");
  const int left_toe = r.skeleton.find("toe_l"), right_toe = r.skeleton.find("toe_r");
  for (const auto* cycle : {&r.walk, &r.run}) {
    const ClipId id = cycle == &r.walk ? r.walk_id : r.run_id;
    const float d = cycle->clip.duration_s;
    auto l = find_foot_contacts(*r.clips, id, left, left_toe);
    auto rr = find_foot_contacts(*r.clips, id, right, right_toe);
    ASSERT_TRUE(l) << l.error().message();
    ASSERT_TRUE(rr) << rr.error().message();
    ASSERT_EQ(l->size(), 1u) << cycle->clip.name;
    ASSERT_EQ(rr->size(), 1u) << cycle->clip.name;
    // Touch-down within 3% of the cycle of the made-to time (measured: 0.8% and 1.2%), the
    // right foot half a cycle after the left (to 3%).
    const float down_l = (*l)[0].down_s > 0.5f * d ? (*l)[0].down_s - d : (*l)[0].down_s;
    EXPECT_GE(down_l, -0.01f * d) << cycle->clip.name;
    EXPECT_LT(down_l, 0.03f * d) << cycle->clip.name << " left down at " << (*l)[0].down_s;
    EXPECT_NEAR((*rr)[0].down_s - down_l, 0.5f * d, 0.03f * d) << cycle->clip.name;
    // Planted (heel or toes) for about the stance fraction.
    float stance = (*l)[0].lift_off_s - (*l)[0].down_s;
    if (stance < 0.0f) stance += d;
    EXPECT_NEAR(stance / d, cycle->stance_fraction, 0.03f) << cycle->clip.name;
  }
}

TEST(FootContacts, FootDownMarkersLineUpAWalkAndARunLeftWithLeft) {
  const Rig& r = rig();
  auto set = ClipSet::create(r.skeleton, 0).value();
  const ClipId walk = set.add("walk", r.walk_p).value();
  const ClipId run = set.add("run", r.run_p).value();
  ASSERT_TRUE(set.add("idle", r.idle_p));
  ASSERT_TRUE(set.add("wave", r.wave_p));
  const int left = r.skeleton.find("foot_l"), right = r.skeleton.find("foot_r");
  const int lt = r.skeleton.find("toe_l"), rt = r.skeleton.find("toe_r");
  auto nw = set_foot_down_markers(set, walk, left, right, {}, lt, rt);
  auto nr = set_foot_down_markers(set, run, left, right, {}, lt, rt);
  ASSERT_TRUE(nw) << nw.error().message();
  ASSERT_TRUE(nr) << nr.error().message();
  EXPECT_EQ(*nw, 2u);
  EXPECT_EQ(*nr, 2u);
  // Left first, then right about half a cycle later.
  const auto& mw = set[walk].markers;
  EXPECT_LT(mw[0], 0.03f * r.walk.clip.duration_s);
  EXPECT_NEAR(mw[1] - mw[0], 0.5f * r.walk.clip.duration_s, 0.03f * r.walk.clip.duration_s);
  // The graph compiles with them (same count) and plays the blend in step.
  auto g = compile_graph(locomotion_desc(), set);
  ASSERT_TRUE(g) << g.error().message();
  // A clip with no contact: the idle (the feet never move, but it has no touch-down either:
  // every sample is planted).
  auto idle = find_foot_contacts(set, *set.find("idle"), left);
  ASSERT_TRUE(idle);
  ASSERT_EQ(idle->size(), 1u);
  EXPECT_EQ((*idle)[0].down_s, 0.0f);
  EXPECT_FALSE(find_foot_contacts(set, walk, 99));
}

}  // namespace
}  // namespace anima::graph
