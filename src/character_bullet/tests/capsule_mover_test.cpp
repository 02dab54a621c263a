// The Character on the Bullet capsule: root motion drives it over flat ground like the ground
// mover, a wall stops it (and the pose stays on the capsule), a step lifts it, a jump leaves the
// ground after its anticipation and lands.
#include <gtest/gtest.h>

#include <cmath>

#include "../../character/tests/character_fixture.h"
#include "anima/character_bullet/capsule_mover.h"

namespace anima::character_bullet {
namespace {

using namespace anima::character;
using namespace anima::physics_bullet;
constexpr float kDt = 1.0f / 60.0f;

World level() {
  auto w = World::create();
  EXPECT_TRUE(w.has_value());
  EXPECT_TRUE(w->add_plane(physics::Plane{}).has_value());
  return std::move(*w);
}

struct Drive {
  float gap_cm = 0.0f, top_y = 0.0f;
  int lift_frame = -1, land_frame = -1;
  vec3 end{0.0f};
};

// Drives the character with `stick` (and a jump pressed at frame `jump_at`, -1: none) for
// `frames` frames on `world`.
Drive drive(const World& world, vec2 stick, int frames, int jump_at = -1) {
  const auto& f = testing::fixture();
  auto capsule = CharacterCapsule::create(world, vec3(0.0f));
  EXPECT_TRUE(capsule.has_value());
  CapsuleMover mover(*capsule);
  auto scratch = graph::EvaluationScratch::for_graph(*f.graph);
  auto c = Character::create(f.setup, mover).value();
  Drive r;
  for (int k = 0; k < frames; ++k) {
    LocomotionInput in;
    in.stick = stick;
    in.jump = jump_at >= 0 && k >= jump_at && k < jump_at + 5;
    const bool was_on_ground = mover.on_ground();
    EXPECT_TRUE(c.update(kDt, in, scratch));
    EXPECT_TRUE(mover.last_status()) << mover.last_status().error().message();
    if (r.lift_frame < 0 && was_on_ground && !mover.on_ground() && jump_at >= 0) r.lift_frame = k;
    if (r.lift_frame >= 0 && r.land_frame < 0 && !was_on_ground && mover.on_ground()) r.land_frame = k;
    r.top_y = std::max(r.top_y, c.position().y);
    const vec3 root(c.model()[0][3]);
    r.gap_cm = std::max(r.gap_cm, 100.0f * std::hypot(root.x - c.position().x, root.z - c.position().z));
  }
  r.end = capsule->feet();
  return r;
}

TEST(CapsuleMover, OnFlatGroundItGoesWhereTheGroundMoverGoes) {
  const World w = level();
  const Drive r = drive(w, vec2(0.0f, 1.0f), 180);
  // The same drive on GroundMover.
  const auto& f = testing::fixture();
  GroundMover ground(nullptr, vec3(0.0f));
  auto scratch = graph::EvaluationScratch::for_graph(*f.graph);
  auto c = Character::create(f.setup, ground).value();
  LocomotionInput in;
  in.stick = vec2(0.0f, 1.0f);
  for (int k = 0; k < 180; ++k) ASSERT_TRUE(c.update(kDt, in, scratch));
  EXPECT_GT(r.end.z, 7.0f);
  EXPECT_NEAR(r.end.z, c.position().z, 0.02f * c.position().z);
  EXPECT_NEAR(r.end.y, 0.0f, 0.01f);
  EXPECT_LT(r.gap_cm, 0.01f);
}

TEST(CapsuleMover, AWallStopsItAndThePoseStaysOnTheCapsule) {
  World w = level();
  ASSERT_TRUE(w.add_box(physics::Obb{vec3(0.0f, 1.0f, 4.25f), glm::mat3(1.0f), vec3(3.0f, 1.0f, 0.25f)}, 0.0f).has_value());
  const Drive r = drive(w, vec2(0.0f, 1.0f), 240);
  const float radius = CapsuleSettings{}.radius;
  EXPECT_LT(r.end.z, 4.0f - radius + 0.02f);  // against the wall's face at z = 4
  EXPECT_GT(r.end.z, 4.0f - radius - 0.05f);
  EXPECT_LT(r.gap_cm, 0.01f);
}

TEST(CapsuleMover, PushedIntoAWallItStandsStillAndWalksOffWhenTheStickTurns) {
  World w = level();
  ASSERT_TRUE(w.add_box(physics::Obb{vec3(0.0f, 1.0f, 4.25f), glm::mat3(1.0f), vec3(3.0f, 1.0f, 0.25f)}, 0.0f).has_value());
  const auto& f = testing::fixture();
  auto capsule = CharacterCapsule::create(w, vec3(0.0f));
  ASSERT_TRUE(capsule.has_value());
  CapsuleMover mover(*capsule);
  auto scratch = graph::EvaluationScratch::for_graph(*f.graph);
  auto c = Character::create(f.setup, mover).value();
  LocomotionInput in;
  in.stick = vec2(0.0f, 1.0f);
  // Run into the wall (reached within about 2 s) and keep pushing for 2 s more; the feet over
  // the last second.
  float ankle_drift = 0.0f, max_asked = 0.0f;
  vec3 ankle0[2];
  for (int k = 0; k < 240; ++k) {
    ASSERT_TRUE(c.update(kDt, in, scratch));
    if (k >= 180) {
      max_asked = std::max(max_asked, glm::length(c.asked_velocity()));
      for (int side = 0; side < 2; ++side) {
        const vec3 a(c.model()[static_cast<std::size_t>(f.foot_points[static_cast<std::size_t>(2 * side)])][3]);
        if (k == 180) ankle0[side] = a;
        ankle_drift = std::max(ankle_drift, glm::length(a - ankle0[side]));
      }
    }
  }
  const float radius = CapsuleSettings{}.radius;
  EXPECT_GT(c.position().z, 4.0f - radius - 0.1f);  // at the wall
  EXPECT_LT(max_asked, 0.05f);                       // asks nothing of it: standing, not running on the spot
  EXPECT_LT(ankle_drift, 0.01f);
  const auto active = c.graph().active_states(0);
  ASSERT_EQ(active.size(), 1u);
  EXPECT_EQ(active[0].state, f.graph->find_state(0, "idle").value());
  // The stick turned along the wall (to the right, -x): it walks off.
  in.stick = vec2(1.0f, 0.0f);
  const float x0 = c.position().x;
  for (int k = 0; k < 120; ++k) ASSERT_TRUE(c.update(kDt, in, scratch));
  EXPECT_LT(c.position().x, x0 - 5.0f);  // 5.9 m: it turns and runs
}

TEST(CapsuleMover, AStepLiftsItAndAJumpLandsAfterItsArc) {
  World w = level();
  // A 20 cm step from z = 2 on.
  ASSERT_TRUE(w.add_box(physics::Obb{vec3(0.0f, 0.1f, 6.0f), glm::mat3(1.0f), vec3(3.0f, 0.1f, 4.0f)}, 0.0f).has_value());
  const Drive stepped = drive(w, vec2(0.0f, 0.7f), 240);
  EXPECT_GT(stepped.end.z, 2.5f);
  EXPECT_NEAR(stepped.end.y, 0.2f, 0.01f);
  // Standing on flat ground, a jump: lift-off after the anticipation, an arc of v^2 / 2g.
  const World flat = level();
  const Drive jumped = drive(flat, vec2(0.0f), 120, 30);  // after the landing cooldown of the first settle
  const auto& s = testing::fixture().setup;
  ASSERT_GE(jumped.lift_frame, 0);
  EXPECT_NEAR((jumped.lift_frame - 30) * kDt, s.locomotion.jump.anticipation_s, 1.5f * kDt);
  const float g = 9.81f, v = s.jump_speed_mps;
  EXPECT_NEAR(jumped.top_y, v * v / (2.0f * g) - 0.5f * v * kDt, 0.01f);  // the stepped apex
  ASSERT_GE(jumped.land_frame, 0);
  EXPECT_NEAR((jumped.land_frame - jumped.lift_frame) * kDt, 2.0f * v / g, 3.0f * kDt);
}

}  // namespace
}  // namespace anima::character_bullet
