// The Character on the procedural humanoid's walk and run: speeds, the capsule under the root,
// feet that do not slide, turns within their limit, jumps, no allocation.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <memory>
#include <vector>

#include "anima/character/character.h"
#include "anima/character/metrics.h"
#include "anima/runtime/soa.h"
#include "anima/skeleton/skeleton.h"
#include "character_fixture.h"

namespace anima::character {
namespace {

constexpr float kDt = 1.0f / 60.0f;
constexpr float kPi = 3.14159265358979f;
using testing::Fixture;
using testing::fixture;

struct Sim {
  GroundMover mover{nullptr, vec3(0.0f)};
  graph::EvaluationScratch scratch = graph::EvaluationScratch::for_graph(*fixture().graph);
  Character character = Character::create(fixture().setup, mover).value();
};

TEST(Character, FullStickReachesTheRunAndTheCapsuleCarriesTheRoot) {
  const Fixture& f = fixture();
  auto r = std::make_unique<Sim>();
  LocomotionInput in;
  in.stick = vec2(0.0f, 1.0f);
  float t90 = -1.0f, gap = 0.0f;
  for (int k = 1; k <= 180; ++k) {
    ASSERT_TRUE(r->character.update(kDt, in, r->scratch));
    const float speed = glm::length(r->character.asked_velocity());
    if (t90 < 0.0f && speed >= 0.9f * f.run.speed_mps) t90 = k * kDt;
    // The root joint stays on the capsule (x, z), whatever the clip's root does.
    const vec3 root = vec3(r->character.model()[0][3]);
    gap = std::max(gap, std::hypot(root.x - r->character.position().x, root.z - r->character.position().z));
  }
  EXPECT_EQ(r->character.locomotion().gait, Gait::kRun);
  EXPECT_NEAR(glm::length(r->character.asked_velocity()), f.run.speed_mps, 0.05f * f.run.speed_mps);
  EXPECT_GT(t90, 0.0f);
  EXPECT_LT(t90, 0.36f);  // measured 0.333 s (the stick's rise, the acceleration limit, the blend)
  EXPECT_LT(gap, 1e-4f);
  // It went forward (+z): three seconds, mostly at a run.
  EXPECT_GT(r->character.position().z, 7.0f);
  EXPECT_NEAR(r->character.position().x, 0.0f, 1e-3f);
}

// The worst planted-foot drift over 4 s at a stick (after the start), from the world matrices;
// `push` scales the velocity asked of the mover (1: as the animation asks).
float foot_slide(float stick, float push, std::size_t* contacts, bool lock) {
  const Fixture& f = fixture();
  CharacterSetup setup = f.setup;
  setup.foot_lock.enabled = lock;
  struct PushedMover final : Mover {
    GroundMover inner{nullptr, vec3(0.0f)};
    float push = 1.0f;
    void move(const vec3& v, float jump, float dt) override { inner.move(v * push, jump, dt); }
    vec3 feet() const override { return inner.feet(); }
    bool on_ground() const override { return inner.on_ground(); }
  } mover;
  mover.push = push;
  auto scratch = graph::EvaluationScratch::for_graph(*f.graph);
  auto character = Character::create(setup, mover).value();
  LocomotionInput in;
  in.stick = vec2(0.0f, stick);
  FootSlideMeter meter(f.planted);
  std::array<vec3, 4> points;
  const std::array<float, 4> ground{};
  for (int k = 0; k < 330; ++k) {
    EXPECT_TRUE(character.update(kDt, in, scratch));
    if (k < 90) continue;  // past the start
    for (std::size_t i = 0; i < 4; ++i) points[i] = vec3(character.model()[static_cast<std::size_t>(f.foot_points[i])][3]);
    meter.add(points, ground);
  }
  *contacts = meter.contacts();
  return meter.max_slide_m();
}

TEST(Character, PlantedFeetDoNotSlideAtAnySpeed) {
  for (float stick : {0.45f, 0.7f, 1.0f}) {  // slow walk (played slower), walk, run
    std::size_t contacts = 0;
    const float slide = foot_slide(stick, 1.0f, &contacts, false);
    std::size_t locked_contacts = 0;
    const float locked = foot_slide(stick, 1.0f, &locked_contacts, true);
    EXPECT_GT(contacts, 8u) << stick;
    EXPECT_GT(locked_contacts, 4u) << stick;  // a held foot makes one contact of heel and toe
    // Measured (2026-12-22) without foot locking 0.85, 0.92, 0.51 cm; with it 0.35, 0.46, 0.42.
    // The target is 1.5.
    EXPECT_LT(slide, 0.012f) << "stick " << stick << ": " << slide * 100 << " cm";
    EXPECT_LT(locked, 0.006f) << "stick " << stick << ": " << locked * 100 << " cm, locked";
  }
  // The meter sees sliding: a capsule pushed 10% faster than the animation drags the feet.
  std::size_t contacts = 0;
  const float dragged = foot_slide(0.7f, 1.1f, &contacts, false);
  EXPECT_GT(dragged, 0.03f);
  const float locked = foot_slide(0.7f, 1.1f, &contacts, true);
  // Foot locking holds them where the mover and the animation disagree (measured 8.3 cm free,
  // 0.15 locked).
  EXPECT_LT(locked, 0.005f);
}

TEST(Character, TurnsStayWithinTheLimitAndFollowTheStick) {
  auto r = std::make_unique<Sim>();
  LocomotionInput in;
  in.stick = vec2(0.0f, 0.6f);
  for (int k = 0; k < 60; ++k) ASSERT_TRUE(r->character.update(kDt, in, r->scratch));
  in.stick = vec2(0.6f, 0.0f);  // to the right: yaw -90 degrees
  float prev = r->character.yaw(), worst = 0.0f;
  for (int k = 0; k < 90; ++k) {
    ASSERT_TRUE(r->character.update(kDt, in, r->scratch));
    worst = std::max(worst, std::abs(yaw_difference(prev, r->character.yaw())) / kDt);
    prev = r->character.yaw();
  }
  EXPECT_LE(worst * 180.0f / kPi, fixture().setup.locomotion.stick.turn_rate_dps + 0.01f);
  EXPECT_NEAR(r->character.yaw(), -kPi / 2, 1e-3f);
  // Now moving toward -x.
  const vec3 v = r->character.asked_velocity();
  EXPECT_LT(v.x, -0.5f);
  EXPECT_NEAR(v.z, 0.0f, 0.05f);
}

TEST(Character, LettingGoStopsAndAJumpLeavesTheGroundAfterItsAnticipation) {
  auto r = std::make_unique<Sim>();
  LocomotionInput in;
  in.stick = vec2(0.0f, 1.0f);
  for (int k = 0; k < 120; ++k) ASSERT_TRUE(r->character.update(kDt, in, r->scratch));
  in.stick = vec2(0.0f);
  float stop = -1.0f;
  for (int k = 1; k <= 120 && stop < 0.0f; ++k) {
    ASSERT_TRUE(r->character.update(kDt, in, r->scratch));
    if (glm::length(r->character.asked_velocity()) < 0.05f) stop = k * kDt;
  }
  EXPECT_GT(stop, 0.0f);
  EXPECT_LT(stop, 0.33f);  // measured 0.300 s
  in.jump = true;
  int lift = -1;
  for (int k = 0; k < 60; ++k) {
    ASSERT_TRUE(r->character.update(kDt, in, r->scratch));
    if (lift < 0 && !r->mover.on_ground()) lift = k;
  }
  EXPECT_NEAR(lift * kDt, fixture().setup.locomotion.jump.anticipation_s, 1.5f * kDt);
  EXPECT_TRUE(r->mover.on_ground());  // landed (4 m/s up: 0.82 s in the air)
}

// Walks up a 6-degree slope (from z = 1 on) for 5 s with foot locking off (it alone would hold
// feet where they touch the slope): the deepest a foot point (ankle or toe, less its planted
// height) goes into the ground.
struct SlopeWalk {
  float deepest_cm = 0.0f;
};
SlopeWalk walk_up_slope(bool place) {
  const Fixture& f = fixture();
  const float slope = std::tan(6.0f * kPi / 180.0f);
  std::vector<float> heights(41 * 161);
  for (std::size_t k = 0; k < 161; ++k)
    for (std::size_t i = 0; i < 41; ++i) heights[k * 41 + i] = slope * std::max(0.0f, 0.1f * static_cast<float>(k) - 3.0f);
  auto ground = ik::HeightfieldGround::create(41, 161, vec2(-2.0f, -2.0f), 0.1f, heights).value();
  CharacterSetup setup = f.setup;
  setup.ground = &ground;
  setup.foot_lock.enabled = false;
  setup.foot_placement.enabled = place;
  GroundMover mover(&ground, vec3(0.0f));
  auto scratch = graph::EvaluationScratch::for_graph(*f.graph);
  auto c = Character::create(setup, mover).value();
  LocomotionInput in;
  in.stick = vec2(0.0f, 0.5f);
  SlopeWalk r;
  for (int k = 0; k < 300; ++k) {
    EXPECT_TRUE(c.update(kDt, in, scratch));
    if (k < 60) continue;  // under way, on the slope
    for (std::size_t point = 0; point < 4; ++point) {
      const vec3 x(c.model()[static_cast<std::size_t>(f.foot_points[point])][3]);
      r.deepest_cm = std::max(r.deepest_cm, -100.0f * (x.y - ground.height_at(x.x, x.z) - f.planted[point]));
    }
  }
  EXPECT_GT(c.position().z, 3.0f);  // it got onto the slope
  return r;
}

TEST(Character, FootPlacementPutsTheFeetOnASlope) {
  const SlopeWalk flat_feet = walk_up_slope(false);
  const SlopeWalk placed = walk_up_slope(true);
  // The animation's feet, made on flat ground, go 4.0 cm into the slope ahead; placed, 0.14 cm.
  EXPECT_GT(flat_feet.deepest_cm, 3.0f);
  EXPECT_LT(placed.deepest_cm, 0.3f);
}

// Look-at: standing, a target up and to the left; the head's aim (from between the eyes) turns
// onto it after the fade, and a target behind is held at the yaw limit.
TEST(Character, LooksAtATargetWithinItsLimits) {
  const Fixture& f = fixture();
  auto r = std::make_unique<Sim>();
  Character& c = r->character;
  const LookAtSettings& la = f.setup.look_at;
  ASSERT_EQ(la.chain_size, 4u);
  const std::size_t head = static_cast<std::size_t>(la.chain[3].joint);
  auto aim_error_deg = [&](const vec3& target) {
    const mat4& m = c.model()[head];
    const vec3 eyes = vec3(m * vec4(la.offset, 1.0f));
    const vec3 forward = glm::normalize(glm::mat3(m) * la.aim_axis);
    return std::acos(std::clamp(glm::dot(forward, glm::normalize(target - eyes)), -1.0f, 1.0f)) * 180.0f / kPi;
  };
  LocomotionInput still;
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(c.update(kDt, still, r->scratch));
  const vec3 left_up(1.5f, 2.0f, 1.5f);  // 45 degrees to the left, above the eyes
  const float before = aim_error_deg(left_up);
  c.look_at(left_up);
  ASSERT_TRUE(c.update(kDt, still, r->scratch));
  EXPECT_NEAR(c.look_weight(), kDt / la.fade_s, 1e-4f);  // fading in
  for (int k = 0; k < 30; ++k) ASSERT_TRUE(c.update(kDt, still, r->scratch));
  EXPECT_FLOAT_EQ(c.look_weight(), 1.0f);
  const float after = aim_error_deg(left_up);
  std::printf("look-at: %.1f deg off before, %.3f after\n", before, after);
  EXPECT_GT(before, 30.0f);
  EXPECT_LT(after, 0.5f);
  // Behind: the head stops at the yaw limit (75 degrees), the target 180 away: 105 degrees off.
  const vec3 behind(0.0f, 1.6f, -3.0f);
  c.look_at(behind);
  for (int k = 0; k < 30; ++k) ASSERT_TRUE(c.update(kDt, still, r->scratch));
  EXPECT_NEAR(aim_error_deg(behind), 180.0f - la.max_yaw * 180.0f / kPi, 3.0f);
  // Weight 0: back to looking ahead.
  c.look_at(behind, 0.0f);
  for (int k = 0; k < 30; ++k) ASSERT_TRUE(c.update(kDt, still, r->scratch));
  EXPECT_FLOAT_EQ(c.look_weight(), 0.0f);
}

// The procedural set's stop on the left foot (mirrored from the right one): once its heel pivot
// is done (the first third), its left ankle stays put while the right foot steps up beside it,
// as the right stop's right ankle does.
TEST(Character, TheMirroredStopPlantsTheLeftHeel) {
  const Fixture& f = fixture();
  const graph::ClipSet& clips = f.graph->clips();
  const Skeleton& sk = f.skeleton;
  auto drift = [&](const char* clip, const char* foot) {
    const auto id = clips.find(clip);
    EXPECT_TRUE(id.has_value()) << clip;
    if (!id) return 1.0f;
    std::vector<runtime::SoaTransform> soa(clips.rest_soa().size());
    std::vector<Transform> local(sk.joint_count());
    std::vector<mat4> model(sk.joint_count());
    const float d = clips[*id].duration_s;
    vec3 last(0.0f);
    float worst = 0.0f;
    for (int k = 60; k >= 20; --k) {
      EXPECT_TRUE(clips.sample(*id, d * static_cast<float>(k) / 60.0f, nullptr, soa));
      EXPECT_TRUE(runtime::from_soa(soa, local));
      EXPECT_TRUE(skeleton::local_to_model(sk, local, model));
      const vec3 a(model[static_cast<std::size_t>(sk.find(foot))][3]);
      if (k == 60) last = a;
      worst = std::max(worst, glm::length(a - last));
    }
    return worst;
  };
  const float right = drift("walk_stop", "foot_r"), left = drift("walk_stop_l", "foot_l");
  std::printf("stops: right ankle %.2f mm, left ankle %.2f mm\n", 1000.0f * right, 1000.0f * left);
  EXPECT_LT(right, 0.003f);
  EXPECT_LT(left, 0.003f);
  EXPECT_NEAR(left, right, 0.0005f);
}

TEST(Character, BadCallsAreErrors) {
  auto r = std::make_unique<Sim>();
  LocomotionInput in;
  EXPECT_FALSE(r->character.update(0.0f, in, r->scratch));
  EXPECT_FALSE(r->character.update(std::nanf(""), in, r->scratch));
  CharacterSetup bad;
  GroundMover m(nullptr, vec3(0.0f));
  EXPECT_FALSE(Character::create(bad, m));
  CharacterSetup s = fixture().setup;
  s.locomotion.gait.run_exit = 2.0f;
  auto e = Character::create(s, m);
  ASSERT_FALSE(e);
  EXPECT_NE(e.error().what.find("gait.run_exit"), std::string::npos);
}

}  // namespace
}  // namespace anima::character
