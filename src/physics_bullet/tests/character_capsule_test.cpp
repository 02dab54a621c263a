// The character capsule in a small level of boxes and ramps: slopes up to the limit, steps up to
// the step height, walls, falls.
#include <gtest/gtest.h>

#include <cmath>

#include "anima/physics_bullet/character_capsule.h"

namespace {

using namespace anima;
using namespace anima::physics;
using namespace anima::physics_bullet;

constexpr float kDeg = 3.14159265f / 180.0f;

World level() {
  auto w = World::create();
  EXPECT_TRUE(w.has_value());
  EXPECT_TRUE(w->add_plane(Plane{}).has_value());
  return std::move(*w);
}

// A static ramp rising along +z from the ground at z = z0 with the given slope.
void add_ramp(World& w, float z0, float slope, float x = 0.0f) {
  const float len = 8.0f, thick = 0.5f;
  const glm::mat3 axes = glm::mat3_cast(glm::angleAxis(-slope, vec3(1.0f, 0.0f, 0.0f)));
  // The top face's near edge on the ground at z0: center = edge + along * len/2 - normal * thick/2.
  const vec3 along = axes * vec3(0.0f, 0.0f, 1.0f), normal = axes * vec3(0.0f, 1.0f, 0.0f);
  const vec3 center = vec3(x, 0.0f, z0) + along * (0.5f * len) - normal * (0.5f * thick);
  EXPECT_TRUE(w.add_box(Obb{center, axes, vec3(1.0f, 0.5f * thick, 0.5f * len)}, 0.0f).has_value());
}

// Walks toward +z for `seconds` at 60 Hz; returns the capsule.
CharacterCapsule walk(const World& w, vec3 feet, float seconds, float speed = 1.5f) {
  auto c = CharacterCapsule::create(w, feet);
  EXPECT_TRUE(c.has_value());
  for (int i = 0; i < int(seconds * 60.0f); ++i) EXPECT_TRUE(c->move(vec3(0.0f, 0.0f, speed), 1.0f / 60.0f).has_value());
  return *c;
}

TEST(CharacterCapsule, WalksUpA30DegreeRampAndStopsAtA60DegreeOne) {
  World w = level();
  add_ramp(w, 1.0f, 30.0f * kDeg, 0.0f);
  add_ramp(w, 1.0f, 60.0f * kDeg, 5.0f);
  // 30 degrees: up the ramp, on the ground, at the ramp's height for where it is.
  const CharacterCapsule up = walk(w, vec3(0.0f, 0.0f, 0.0f), 3.0f);
  EXPECT_TRUE(up.on_ground());
  const float along = up.feet().z - 1.0f;
  ASSERT_GT(along, 2.0f);
  // The capsule's round bottom touches the slope where its surface is at radius along the normal:
  // feet = surface - r + r / cos(slope).
  const float surface = along * std::tan(30.0f * kDeg), r = up.settings().radius;
  EXPECT_NEAR(up.feet().y, surface + r / std::cos(30.0f * kDeg) - r, 0.02f);
  EXPECT_NEAR(std::acos(up.ground_normal().y), 30.0f * kDeg, 0.5f * kDeg);
  // Back down at running speed: it keeps to the ramp (grounded every step, no hops).
  CharacterCapsule down = up;
  int airborne = 0;
  for (int i = 0; i < 120; ++i) {
    ASSERT_TRUE(down.move(vec3(0.0f, 0.0f, -4.0f), 1.0f / 60.0f).has_value());
    airborne += !down.on_ground();
  }
  EXPECT_EQ(airborne, 0);
  EXPECT_LT(down.feet().y, 0.01f);
  // 60 degrees: it stops at the foot of the ramp.
  const CharacterCapsule stopped = walk(w, vec3(5.0f, 0.0f, 0.0f), 3.0f);
  EXPECT_LT(stopped.feet().y, 0.05f);
  EXPECT_LT(stopped.feet().z, 1.0f);
  EXPECT_TRUE(stopped.on_ground());
}

TEST(CharacterCapsule, StepsUp30CentimetresButNot60) {
  World w = level();
  // Two ledges 4 m deep: 0.3 m high at x = 0, 0.6 m high at x = 4.
  ASSERT_TRUE(w.add_box(Obb{vec3(0.0f, 0.15f, 3.0f), glm::mat3(1.0f), vec3(1.0f, 0.15f, 2.0f)}, 0.0f).has_value());
  ASSERT_TRUE(w.add_box(Obb{vec3(4.0f, 0.3f, 3.0f), glm::mat3(1.0f), vec3(1.0f, 0.3f, 2.0f)}, 0.0f).has_value());
  const CharacterCapsule low = walk(w, vec3(0.0f), 2.0f);
  EXPECT_NEAR(low.feet().y, 0.3f, 0.01f);
  EXPECT_GT(low.feet().z, 1.5f);
  EXPECT_TRUE(low.on_ground());
  const CharacterCapsule high = walk(w, vec3(4.0f, 0.0f, 0.0f), 2.0f);
  EXPECT_LT(high.feet().y, 0.01f);
  EXPECT_LT(high.feet().z, 1.0f);
}

TEST(CharacterCapsule, SlidesAlongWallsFallsAndLands) {
  World w = level();
  // A wall across the way at z = 2, turned 30 degrees: walking into it slides along it.
  const glm::mat3 turned = glm::mat3_cast(glm::angleAxis(30.0f * kDeg, vec3(0.0f, 1.0f, 0.0f)));
  ASSERT_TRUE(w.add_box(Obb{vec3(0.0f, 1.0f, 2.5f), turned, vec3(4.0f, 1.0f, 0.2f)}, 0.0f).has_value());
  const Obb wall{vec3(0.0f, 1.0f, 2.5f), turned, vec3(4.0f, 1.0f, 0.2f)};
  auto c0 = CharacterCapsule::create(w, vec3(0.0f));
  ASSERT_TRUE(c0.has_value());
  for (int i = 0; i < 180; ++i) {
    ASSERT_TRUE(c0->move(vec3(0.0f, 0.0f, 1.5f), 1.0f / 60.0f).has_value());
    // Never into the wall: the capsule's axis stays a radius (less the skin) away from it.
    for (float y : {0.3f, 0.9f, 1.5f}) {
      const vec3 p = c0->feet() + vec3(0.0f, y, 0.0f);
      EXPECT_GE(glm::distance(wall.closest_point(p), p), c0->settings().radius - 0.01f);
    }
  }
  EXPECT_GT(std::abs(c0->feet().x), 0.5f);  // it slid sideways along the wall
  // Off a 2 m high platform: falls and lands on the ground, having taken the free-fall time.
  World high = level();
  ASSERT_TRUE(high.add_box(Obb{vec3(0.0f, 1.0f, 0.0f), glm::mat3(1.0f), vec3(1.0f, 1.0f, 1.0f)}, 0.0f).has_value());
  auto c = CharacterCapsule::create(high, vec3(0.0f, 2.0f, 0.5f));
  ASSERT_TRUE(c.has_value());
  ASSERT_TRUE(c->move(vec3(0.0f), 1.0f / 60.0f).has_value());
  EXPECT_TRUE(c->on_ground());
  int airborne = 0;
  for (int i = 0; i < 180; ++i) {
    ASSERT_TRUE(c->move(vec3(0.0f, 0.0f, 2.0f), 1.0f / 60.0f).has_value());
    airborne += !c->on_ground();
    EXPECT_GE(c->feet().y, -0.01f);
  }
  EXPECT_TRUE(c->on_ground());
  EXPECT_NEAR(c->feet().y, 0.0f, 0.01f);
  // sqrt(2 h / g) = 0.64 s for the 2 m drop (the round bottom slides off the edge first).
  EXPECT_NEAR(float(airborne) / 60.0f, std::sqrt(2.0f * 2.0f / 9.81f), 0.15f);
  EXPECT_FALSE(CharacterCapsule::create(high, vec3(0.0f), CapsuleSettings{0.5f, 0.8f}).has_value());
}

// The capsule is no body of the world: creating one adds nothing, rays pass through it, and bad
// moves are errors that leave it where it was.
TEST(CharacterCapsule, ReachableVelocityIsWhatAMoveWouldAchieveWithoutMoving) {
  World w = level();
  // A wall whose face is at z = 2 (x from -3 to 3).
  ASSERT_TRUE(w.add_box(Obb{vec3(0.0f, 1.0f, 2.25f), glm::mat3(1.0f), vec3(3.0f, 1.0f, 0.25f)}, 0.0f).has_value());
  auto c = CharacterCapsule::create(w, vec3(0.0f));
  ASSERT_TRUE(c.has_value());
  ASSERT_TRUE(c->move(vec3(0.0f), 1.0f / 60.0f).has_value());  // settle on the ground
  // Free: all of it, whatever the lookahead.
  const vec3 free = c->reachable_velocity(vec3(0.0f, 0.0f, 2.0f), 0.5f);
  EXPECT_NEAR(free.z, 2.0f, 1e-3f);
  EXPECT_NEAR(free.x, 0.0f, 1e-4f);
  // The wall 1.7 m ahead of the capsule's front: over 1 s at 2 m/s it gets 1.7 m (less the skin).
  const float radius = CapsuleSettings{}.radius;
  const vec3 cut = c->reachable_velocity(vec3(0.0f, 0.0f, 2.0f), 1.0f);
  EXPECT_NEAR(cut.z, 2.0f - radius, 0.02f);
  // Against the wall: nothing into it; diagonally, the part along it.
  ASSERT_TRUE(c->teleport(vec3(0.0f, 0.0f, 2.0f - radius - 0.01f)).has_value());
  ASSERT_TRUE(c->move(vec3(0.0f), 1.0f / 60.0f).has_value());
  const vec3 into = c->reachable_velocity(vec3(0.0f, 0.0f, 2.0f), 0.2f);
  EXPECT_LT(into.z, 0.06f);  // the 1 cm left, over 0.2 s
  const vec3 diagonal = c->reachable_velocity(vec3(1.0f, 0.0f, 1.0f), 0.2f);
  EXPECT_NEAR(diagonal.x, 1.0f, 0.02f);
  EXPECT_LT(diagonal.z, 0.06f);
  // It did not move.
  EXPECT_NEAR(c->feet().z, 2.0f - radius - 0.01f, 0.006f);
}

TEST(CharacterCapsule, JumpsAsHighAndAsLongAsBallisticsSay) {
  World w = level();
  auto c = CharacterCapsule::create(w, vec3(0.0f));
  ASSERT_TRUE(c.has_value());
  ASSERT_TRUE(c->move(vec3(0.0f), 1.0f / 60.0f).has_value());  // settle on the ground
  ASSERT_TRUE(c->on_ground());
  const float v = 4.0f, g = -w.settings().gravity.y;
  ASSERT_TRUE(c->jump(v).has_value());
  EXPECT_FALSE(c->jump(v).has_value());  // not twice
  float top = 0.0f;
  int frames = 0;
  do {
    ASSERT_TRUE(c->move(vec3(1.0f, 0.0f, 0.0f), 1.0f / 60.0f).has_value());
    top = std::max(top, c->feet().y);
    ++frames;
  } while (!c->on_ground() && frames < 300);
  // Gravity integrates by steps (speed first, then position): the apex is v^2 / 2g less half a
  // step of rise, v dt / 2 (0.815 - 0.033 m).
  EXPECT_NEAR(top, v * v / (2.0f * g) - 0.5f * v / 60.0f, 0.01f);
  EXPECT_NEAR(frames / 60.0f, 2.0f * v / g, 2.0f / 60.0f);  // 0.82 s
  EXPECT_NEAR(c->feet().y, 0.0f, 0.01f);
  EXPECT_FALSE(c->jump(std::nanf("")).has_value());
}

TEST(CharacterCapsule, AddsNoBodyAndRefusesBadMoves) {
  World w = level();
  auto c = CharacterCapsule::create(w, vec3(0.0f));
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(w.body_count(), 1u);
  const auto ray = w.raycast(vec3(0.0f, 1.0f, -2.0f), vec3(0.0f, 1.0f, 2.0f));  // through its middle
  EXPECT_FALSE(ray.has_value());
  ASSERT_TRUE(c->move(vec3(1.0f, 0.0f, 0.0f), 0.5f).has_value());
  const vec3 at = c->feet();
  EXPECT_NEAR(at.x, 0.5f, 1e-4f);
  EXPECT_FALSE(c->move(vec3(NAN, 0.0f, 0.0f), 1.0f / 60.0f).has_value());
  EXPECT_FALSE(c->move(vec3(1.0f, 0.0f, 0.0f), 0.0f).has_value());
  EXPECT_FALSE(c->move(vec3(1.0f, 0.0f, 0.0f), INFINITY).has_value());
  EXPECT_FALSE(c->teleport(vec3(NAN)).has_value());
  EXPECT_FALSE(CharacterCapsule::create(w, vec3(INFINITY)).has_value());
  EXPECT_EQ(c->feet(), at);
}

}  // namespace
