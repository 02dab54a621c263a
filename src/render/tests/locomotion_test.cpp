// LocomotionMixer (phase-synchronized blending with continuous root motion) and the demo.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "anima/render/context.h"
#include "anima/render/demo.h"
#include "anima/render/locomotion.h"
#include "anima/render/video.h"
#include "test_figure.h"

namespace anima::render {
namespace {

TEST(Locomotion, RootMotionAccumulatesAcrossLoops) {
  const Asset asset = test::make_test_figure();
  auto mixer = LocomotionMixer::create(asset.skeleton, asset.clips[0], asset.clips[1]);
  ASSERT_TRUE(mixer) << mixer.error().message();
  std::vector<Transform> local(asset.skeleton.joint_count());
  float previous_z = mixer->root_offset().z;
  const float dt = 1.0f / 30.0f;
  const int steps = 75;  // 2.5 s: two loop restarts of the 1 s walk
  for (int i = 0; i < steps; ++i) {
    mixer->advance(dt, 0.0f);
    ASSERT_TRUE(mixer->pose(local));
    const float z = local[0].translation.z;
    EXPECT_EQ(z, mixer->root_offset().z);
    // Moves forward every step by speed x dt: never jumps back when the cycle restarts.
    EXPECT_NEAR(z - previous_z, test::kWalkSpeed * dt, 1e-4f) << "step " << i;
    previous_z = z;
  }
  EXPECT_NEAR(previous_z, test::kWalkSpeed * steps * dt, 1e-3f);
  EXPECT_NEAR(mixer->phase(), std::fmod(steps * dt, test::kWalkDuration), 1e-4f);
}

TEST(Locomotion, RunSpeedAndPhaseSyncedCrossfade) {
  const Asset asset = test::make_test_figure();
  auto mixer = LocomotionMixer::create(asset.skeleton, asset.clips[0], asset.clips[1]);
  ASSERT_TRUE(mixer);
  const float dt = 0.01f;
  for (int i = 0; i < 100; ++i) mixer->advance(dt, 1.0f);
  EXPECT_NEAR(mixer->root_offset().z, test::kRunSpeed * 1.0f, 1e-3f);
  // Full weight: the pose is the run clip at phase x run duration (root x/z aside).
  std::vector<Transform> local(asset.skeleton.joint_count()), run(asset.skeleton.joint_count());
  ASSERT_TRUE(mixer->pose(local));
  ASSERT_TRUE(clip::sample(asset.clips[1], asset.skeleton, mixer->phase() * test::kRunDuration, run));
  for (std::size_t j = 1; j < local.size(); ++j) {
    EXPECT_LT(glm::length(local[j].translation - run[j].translation), 1e-5f) << j;
    EXPECT_GT(std::abs(glm::dot(local[j].rotation, run[j].rotation)), 1.0f - 1e-5f) << j;
  }
  // Half weight: the cycle length is the mean of 1.0 s and 0.7 s (0.85 s), and a step covers the
  // mean of both clips' displacement over the same phase: 0.2 x (1.4 m + 2.1 m) / 2 = 0.35 m.
  auto half = LocomotionMixer::create(asset.skeleton, asset.clips[0], asset.clips[1]);
  ASSERT_TRUE(half);
  half->advance(0.17f, 0.5f);
  EXPECT_NEAR(half->phase(), 0.17f / 0.85f, 1e-4f);
  const float cycle_walk = test::kWalkSpeed * test::kWalkDuration, cycle_run = test::kRunSpeed * test::kRunDuration;
  EXPECT_NEAR(half->root_offset().z, 0.2f * 0.5f * (cycle_walk + cycle_run), 1e-3f);
  // Both clips' thighs swing with the same phase: the blend lies between them.
  std::vector<Transform> a(local.size()), b(local.size());
  ASSERT_TRUE(half->pose(local));
  ASSERT_TRUE(clip::sample(asset.clips[0], asset.skeleton, half->phase() * test::kWalkDuration, a));
  ASSERT_TRUE(clip::sample(asset.clips[1], asset.skeleton, half->phase() * test::kRunDuration, b));
  const float angle = glm::angle(local[4].rotation), angle_a = glm::angle(a[4].rotation),
              angle_b = glm::angle(b[4].rotation);
  EXPECT_GT(angle, std::min(angle_a, angle_b) - 1e-4f);
  EXPECT_LT(angle, std::max(angle_a, angle_b) + 1e-4f);
  EXPECT_GT(std::abs(angle_a - angle_b), 0.05f);
}

TEST(Locomotion, RejectsBadClips) {
  Asset asset = test::make_test_figure();
  EXPECT_FALSE(LocomotionMixer::create(asset.skeleton, asset.clips[0], asset.clips[1], 99));
  Clip empty = asset.clips[0];
  empty.duration_s = 0.0f;
  for (JointTrack& t : empty.joints) t = JointTrack{};
  auto zero = LocomotionMixer::create(asset.skeleton, asset.clips[0], empty);
  ASSERT_FALSE(zero);
  EXPECT_NE(zero.error().message().find("duration"), std::string::npos);
}

TEST(Demo, WritesSheetAndVideo) {
  if (auto ctx = HeadlessContext::create(); !ctx) GTEST_SKIP() << "no EGL display: " << ctx.error().message();
  const Asset asset = test::make_test_figure();
  const auto dir = std::filesystem::temp_directory_path() / ("anima-demo-test-" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  DemoSettings s;
  s.out_dir = dir;
  s.width = 192;
  s.height = 108;
  s.seconds = 2.0f;
  s.fps = 10;
  s.sheet_frames = 6;
  s.progress = false;
  s.video = static_cast<bool>(find_ffmpeg());
  auto out = render_demo(asset, s);
  ASSERT_TRUE(out) << out.error().message();
  EXPECT_EQ(out->frames, 20);
  // 1 s of walking, crossfade centred at 1 s, 1 s of running: between the two speeds' totals.
  EXPECT_GT(out->distance_m, 0.9f * 2.0f * test::kWalkSpeed);
  EXPECT_LT(out->distance_m, 1.1f * 2.0f * test::kRunSpeed);
  EXPECT_TRUE(std::filesystem::exists(out->sheet));
  if (s.video) {
    EXPECT_GT(std::filesystem::file_size(out->video), 1000u);
  }
  // Missing clips are reported by name.
  Asset no_run = asset;
  no_run.clips.pop_back();
  auto bad = render_demo(no_run, s);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().what.find("'run'"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace anima::render
