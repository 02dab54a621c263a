// Run-time LOD: the level by screen height with hysteresis, and update-rate LOD on a running
// character: updating every fourth frame and interpolating shows the full-rate motion one update
// late, within what interpolation can miss.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "anima/character/lod.h"
#include "character_fixture.h"

namespace anima::character {
namespace {

TEST(Lod, ProjectedHeightAndLevelsWithHysteresis) {
  // 1.8 m at 10 m with a 60-degree view: 1.8 / (2 x 10 x tan 30) = 0.1559 of the screen.
  EXPECT_NEAR(projected_height(1.8f, 10.0f, 60.0f * 3.14159265f / 180.0f), 0.15588f, 1e-4f);
  const float heights[] = {0.4f, 0.1f, 0.02f};
  auto s = LodSelector::create(heights, 0.1f);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->select(0.8f, 2), 0);
  EXPECT_EQ(s->select(0.2f, 0), 1);    // below 0.4 x 0.9
  EXPECT_EQ(s->select(0.37f, 0), 0);   // inside the margin: stays
  EXPECT_EQ(s->select(0.43f, 1), 1);   // inside the margin going nearer: stays
  EXPECT_EQ(s->select(0.45f, 1), 0);   // past 0.4 x 1.1
  EXPECT_EQ(s->select(0.001f, 0), 2);  // the last level stays below its threshold
  // A character moving back and forth across a threshold by less than the margin never flickers.
  int level = 0, changes = 0;
  for (int k = 0; k < 200; ++k) {
    const int next = s->select(0.4f + 0.03f * std::sin(0.3f * static_cast<float>(k)), level);
    changes += next != level;
    level = next;
  }
  EXPECT_EQ(changes, 0);
  const float bad[] = {0.1f, 0.4f};
  EXPECT_FALSE(LodSelector::create(bad));
  EXPECT_FALSE(LodSelector::create(heights, 0.9f));
}

TEST(Lod, UpdateEveryFourthFrameShowsTheMotionOneUpdateLate) {
  const auto& f = testing::fixture();
  constexpr float kDt = 1.0f / 60.0f;
  constexpr int kEvery = 4;
  // Far away, no foot locking (its holds depend on the frame times; a far character skips it).
  CharacterSetup setup = f.setup;
  setup.foot_lock.enabled = false;
  GroundMover full_mover(nullptr, vec3(0.0f)), lod_mover(nullptr, vec3(0.0f));
  auto scratch = graph::EvaluationScratch::for_graph(*f.graph);
  auto full = Character::create(setup, full_mover).value();
  auto far = Character::create(setup, lod_mover).value();
  const std::size_t n = f.skeleton.joint_count();
  std::vector<mat4> previous(far.model().begin(), far.model().end()), latest = previous, shown(n);
  std::vector<std::vector<mat4>> history;
  UpdateRateLod rate;
  LocomotionInput in;
  in.stick = vec2(0.0f, 0.5f);  // a steady walk
  int updates = 0;
  float worst = 0.0f;
  for (int k = 0; k < 240; ++k) {
    ASSERT_TRUE(full.update(kDt, in, scratch));
    history.emplace_back(full.model().begin(), full.model().end());
    if (const float step = rate.tick(kDt, kEvery); step > 0.0f) {
      ASSERT_TRUE(far.update(step, in, scratch));
      previous = latest;
      latest.assign(far.model().begin(), far.model().end());
      ++updates;
    }
    ASSERT_TRUE(interpolate_pose(previous, latest, rate.alpha(), shown));
    // Shown kEvery - 1 frames late: compare with the full-rate pose then, once walking steadily.
    if (k >= 120) {
      const std::vector<mat4>& then = history[static_cast<std::size_t>(k - kEvery + 1)];
      for (std::size_t j = 0; j < n; ++j) {
        const float d = glm::length((vec3(shown[j][3]) - vec3(shown[0][3])) - (vec3(then[j][3]) - vec3(then[0][3])));
        worst = std::max(worst, d);
      }
    }
  }
  EXPECT_EQ(updates, 60);
  std::printf("[ lod      ] every %d frames: joints within %.1f mm of the full-rate pose %d frames earlier\n", kEvery, 1000.0f * worst, kEvery - 1);
  // In the character's own frame (its root's path differs by the start-up's coarser steps):
  // measured 31.9 mm, the swing of a foot between updates 67 ms apart.
  EXPECT_LT(worst, 0.04f);
}

}  // namespace
}  // namespace anima::character
