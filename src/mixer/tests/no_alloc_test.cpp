// Counts heap allocations made while the controller runs its per-frame calls.
#include <gtest/gtest.h>

#include <cstdlib>
#include <memory>
#include <vector>

#include "anima/mixer/controller.h"
#include "anima/procedural/humanoid.h"
#include "anima/test/count_allocations.h"

namespace anima {
namespace {

TEST(ControllerNoAlloc, UpdateAndEvaluateDoNotAllocate) {
  const Skeleton sk = procedural::make_humanoid_skeleton();
  auto walk = procedural::make_locomotion_cycle(procedural::Gait::kWalk).value();
  auto run = procedural::make_locomotion_cycle(procedural::Gait::kRun).value();
  walk.clip.events = {{0.0f, "step_l", ""}, {walk.clip.duration_s / 2, "step_r", ""}};
  auto ctl = mixer::Controller::create(sk).value();
  mixer::TrackDesc td;
  td.sync_group = 0;
  const int w = ctl.add_track(walk.clip, td).value();
  const int r = ctl.add_track(run.clip, td).value();
  mixer::LayerDesc upper;
  upper.joint_weights = mixer::joint_subtree_mask(sk, "spine").value();
  upper.weight = 0.5f;
  const int l = ctl.add_layer(upper).value();
  mixer::TrackDesc tu;
  tu.layer = l;
  tu.mode = mixer::PlaybackMode::kPingPong;
  ASSERT_TRUE(ctl.add_track(run.clip, tu).has_value());
  mixer::LayerDesc add;
  add.mode = mixer::LayerMode::kAdditive;
  const int la = ctl.add_layer(add).value();
  mixer::TrackDesc ta;
  ta.layer = la;
  ta.weight = 0.3f;
  ta.speed = -0.7f;
  ASSERT_TRUE(ctl.add_track(walk.clip, ta).has_value());
  ASSERT_TRUE(ctl.cross_fade(w, r, 0.5, 1.0, false).has_value());
  std::vector<Transform> pose(sk.joint_count());
  int fired = 0;
  ctl.set_event_callback([&](const mixer::FiredEvent&) { ++fired; });
  // Warm-up: the event list reaches its steady capacity.
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(ctl.update(1.0f / 60.0f).has_value());
    ASSERT_TRUE(ctl.evaluate(pose).has_value());
  }
  // The counter works: a heap block made in the window is seen.
  {
    test::AllocationCount probe_count;
    auto probe = std::make_unique<std::vector<double>>(1000, 1.0);
    EXPECT_GE(probe_count.stop(), 1);
    EXPECT_EQ(probe->size(), 1000u);
  }
  test::AllocationCount count;
  for (int i = 0; i < 300; ++i) {
    (void)ctl.update(1.0f / 60.0f);
    (void)ctl.evaluate(pose);
  }
  EXPECT_EQ(count.stop(), 0);
  EXPECT_GT(fired, 4);
}

}  // namespace
}  // namespace anima
