// The walk's start and stop: they begin and end on the rest pose and the cycle's pose, their
// planted foot stays put in the clip's space (where the root carries the motion), and the root's
// speed meets the cycle's.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "anima/clip/clip.h"
#include "anima/procedural/humanoid.h"
#include "anima/skeleton/skeleton.h"

namespace anima::procedural {
namespace {

std::vector<mat4> model_at(const Clip& clip, const Skeleton& sk, float t) {
  std::vector<Transform> local(sk.joint_count());
  std::vector<mat4> model(sk.joint_count());
  EXPECT_TRUE(clip::sample(clip, sk, t, local));
  EXPECT_TRUE(skeleton::local_to_model(sk, local, model));
  return model;
}

// The largest distance between the joints of two poses, each taken relative to its root joint.
float pose_distance(const std::vector<mat4>& a, const std::vector<mat4>& b) {
  const vec3 ra(a[0][3]), rb(b[0][3]);
  float d = 0.0f;
  for (std::size_t j = 0; j < a.size(); ++j) d = std::max(d, glm::length((vec3(a[j][3]) - ra) - (vec3(b[j][3]) - rb)));
  return d;
}

float root_speed(const Clip& clip, const Skeleton& sk, float t, float dt) {
  const float t0 = std::max(0.0f, t - dt), t1 = std::min(clip.duration_s, t + dt);
  return (model_at(clip, sk, t1)[0][3].z - model_at(clip, sk, t0)[0][3].z) / (t1 - t0);
}

TEST(WalkStartStop, TheyJoinTheRestPoseAndTheCycle) {
  const Skeleton sk = make_humanoid_skeleton();
  const auto walk = make_locomotion_cycle(Gait::kWalk).value();
  auto start = make_locomotion_start();
  auto stop = make_locomotion_stop();
  ASSERT_TRUE(start) << start.error().message();
  ASSERT_TRUE(stop) << stop.error().message();
  ASSERT_TRUE(start->validate(sk));
  ASSERT_TRUE(stop->validate(sk));
  std::vector<mat4> rest(sk.joint_count());
  ASSERT_TRUE(skeleton::local_to_model(sk, sk.rest_pose(), rest));
  const float d = walk.clip.duration_s;
  // Start: standing -> the cycle at phase 0; stop: the cycle at phase 0.5 -> standing. Standing
  // is the rest pose with the legs fitted by the gait's IK (the pelvis a little lower), the
  // same at the stop's end as at the start's beginning.
  const auto standing = model_at(*start, sk, 0.0f);
  EXPECT_LT(pose_distance(standing, rest), 0.05f);
  EXPECT_LT(pose_distance(model_at(*stop, sk, stop->duration_s), standing), 0.002f);
  EXPECT_LT(pose_distance(model_at(*start, sk, start->duration_s), model_at(walk.clip, sk, 0.0f)), 0.005f);
  // Phase 0.5 falls between two of the walk's keys (33 per cycle): the clip's own linear
  // interpolation there moves the swinging knee by about 2 cm, which bounds this one.
  EXPECT_LT(pose_distance(model_at(*stop, sk, 0.0f), model_at(walk.clip, sk, 0.5f * d)), 0.025f);
  // The root leaves at rest and arrives at the cycle's speed; the stop the other way round.
  const float dt = 1.0f / 60.0f;
  EXPECT_NEAR(root_speed(*start, sk, dt, dt), 0.0f, 0.15f);
  EXPECT_NEAR(root_speed(*start, sk, start->duration_s - dt, dt), walk.speed_mps, 0.15f);
  EXPECT_NEAR(root_speed(*stop, sk, dt, dt), walk.speed_mps, 0.15f);
  EXPECT_NEAR(root_speed(*stop, sk, stop->duration_s - dt, dt), 0.0f, 0.15f);
  EXPECT_GT(start->duration_s, 0.3f);
  EXPECT_GT(stop->duration_s, 0.3f);
}

TEST(WalkStartStop, ThePlantedFootStaysPut) {
  const Skeleton sk = make_humanoid_skeleton();
  const auto start = make_locomotion_start().value();
  const auto stop = make_locomotion_stop().value();
  const std::size_t toe_r = static_cast<std::size_t>(sk.find("toe_r")), foot_r = static_cast<std::size_t>(sk.find("foot_r"));
  // Start: the right ball (toe joint) does not move.
  const vec3 ball0(model_at(start, sk, 0.0f)[toe_r][3]);
  float drift = 0.0f;
  for (int k = 0; k <= 60; ++k) {
    const vec3 b(model_at(start, sk, start.duration_s * static_cast<float>(k) / 60.0f)[toe_r][3]);
    drift = std::max(drift, glm::length(b - ball0));
  }
  EXPECT_LT(drift, 0.003f);
  // Stop: once the right foot is flat (after its heel pivot) its ankle does not move.
  const vec3 ankle_end(model_at(stop, sk, stop.duration_s)[foot_r][3]);
  drift = 0.0f;
  for (int k = 20; k <= 60; ++k) {
    const vec3 a(model_at(stop, sk, stop.duration_s * static_cast<float>(k) / 60.0f)[foot_r][3]);
    drift = std::max(drift, glm::length(a - ankle_end));
  }
  EXPECT_LT(drift, 0.003f);
}

}  // namespace
}  // namespace anima::procedural
