// The Bullet world: bodies come to rest where statics say, runs repeat bit for bit, impulses and
// interpolation do what they claim.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "anima/physics_bullet/world.h"

namespace {

using namespace anima;
using namespace anima::physics;

World make(const WorldSettings& s = {}) {
  auto w = World::create(s);
  EXPECT_TRUE(w.has_value());
  return std::move(*w);
}

// Drops a turned box, a sphere and a lying capsule from up to 1 m; returns how far the box's
// lowest corner ever went below the ground, and checks where everything came to rest.
float drop(int substeps) {
  WorldSettings settings;
  settings.substeps = substeps;
  World w = make(settings);
  EXPECT_TRUE(w.add_plane(Plane{}, PhysicsMaterial{0.8f, 0.0f}).has_value());
  const vec3 he(0.3f, 0.2f, 0.1f);
  const Obb box{vec3(0.0f, 1.0f, 0.0f), glm::mat3_cast(glm::angleAxis(0.3f, glm::normalize(vec3(1, 0, 1)))), he};
  const int b = *w.add_box(box, 2.0f);
  const int s = *w.add_sphere(Sphere{vec3(2.0f, 0.5f, 0.0f), 0.25f}, 1.0f);
  const int c = *w.add_capsule(Capsule{vec3(-2.5f, 0.8f, 0.0f), vec3(-1.5f, 0.8f, 0.0f), 0.15f}, 1.5f);
  float lowest = 10.0f;
  for (int i = 0; i < 300; ++i) {  // 5 s
    EXPECT_TRUE(w.step().has_value());
    const BodyState st = w.state(b);
    const glm::mat3 r = glm::mat3_cast(st.rotation);
    for (int k = 0; k < 8; ++k) {
      const vec3 l((k & 1) ? he.x : -he.x, (k & 2) ? he.y : -he.y, (k & 4) ? he.z : -he.z);
      lowest = std::min(lowest, (st.position + r * l).y);
    }
  }
  EXPECT_LT(w.kinetic_energy(), 1e-3f) << substeps << " substeps";
  // At rest on one of its faces: that face's axis vertical, the center at its half extent.
  const glm::mat3 r = glm::mat3_cast(w.state(b).rotation);
  int up = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(r[a].y) > std::abs(r[up].y)) up = a;
  EXPECT_GT(std::abs(r[up].y), 0.999f);
  EXPECT_NEAR(w.state(b).position.y, he[up], 0.005f);
  EXPECT_NEAR(w.state(s).position.y, 0.25f, 0.005f);
  EXPECT_NEAR(w.state(c).position.y, 0.15f, 0.005f);
  EXPECT_NEAR(w.mass(b), 2.0f, 1e-6f);
  EXPECT_EQ(w.mass(0), 0.0f);
  return -lowest;
}

TEST(World, DroppedBodiesComeToRestOnTheGroundWithin5Seconds) {
  // The impact sinks in up to one substep's travel (4.4 m/s x 1/60 s = 7 cm) before the contact
  // pushes back: measured 3.2 cm at one substep, and under 1 cm at four.
  EXPECT_LT(drop(1), 0.04f);
  EXPECT_LT(drop(4), 0.01f);
}

TEST(World, EqualRunsAreBitIdentical) {
  auto run = [] {
    World w = make();
    EXPECT_TRUE(w.add_plane(Plane{}).has_value());
    for (int i = 0; i < 20; ++i) {
      const Obb box{vec3(0.1f * float(i % 3), 0.5f + 0.45f * float(i), 0.05f * float(i % 2)),
                    glm::mat3_cast(glm::angleAxis(0.2f * float(i), glm::normalize(vec3(1, 1, 0)))), vec3(0.2f)};
      EXPECT_TRUE(w.add_box(box, 1.0f).has_value());
    }
    for (int i = 0; i < 240; ++i) EXPECT_TRUE(w.step().has_value());
    std::vector<BodyState> out;
    for (std::size_t i = 0; i < w.body_count(); ++i) out.push_back(w.state(int(i)));
    return out;
  };
  const auto a = run(), b = run();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(BodyState)), 0);
  // The stack did something (it toppled or settled: not all still at their start heights).
  EXPECT_LT(a[20].position.y, 0.5f + 0.45f * 19.0f - 1.0f);
}

// A box sent sliding at 3 m/s stops after v^2 / (2 mu g) (Coulomb friction; Bullet multiplies
// the two materials' coefficients), with friction directions rebuilt or cached between steps.
TEST(World, SlidingBoxStopsAtTheCoulombDistance) {
  for (const bool cached : {false, true}) {
    WorldSettings s;
    s.cache_friction_directions = cached;
    World w = make(s);
    ASSERT_TRUE(w.add_plane(Plane{}, PhysicsMaterial{0.5f, 0.0f}).has_value());
    const int b = *w.add_box(Obb{vec3(0.0f, 0.2f, 0.0f), mat3(1.0f), vec3(0.3f, 0.2f, 0.2f)}, 3.0f, PhysicsMaterial{1.0f, 0.0f});
    for (int i = 0; i < 10; ++i) ASSERT_TRUE(w.step().has_value());  // settle on its face
    const float x0 = w.state(b).position.x;
    w.set_velocity(b, vec3(3.0f, 0.0f, 0.0f), vec3(0.0f));
    for (int i = 0; i < 120; ++i) ASSERT_TRUE(w.step().has_value());
    const float expected = 3.0f * 3.0f / (2.0f * 0.5f * 9.81f);  // 0.917 m
    EXPECT_NEAR(w.state(b).position.x - x0, expected, 0.05f * expected) << (cached ? "cached" : "rebuilt");
    EXPECT_LT(glm::length(w.state(b).linear_velocity), 1e-3f);
    EXPECT_NEAR(w.state(b).position.z, 0.0f, 0.005f);  // straight on (measured 2 mm sideways)
  }
}

TEST(World, ImpulsesAndInterpolation) {
  WorldSettings s;
  s.gravity = vec3(0.0f);
  World w = make(s);
  const int b = *w.add_sphere(Sphere{vec3(0.0f), 0.5f}, 4.0f);
  w.apply_impulse(b, vec3(8.0f, 0.0f, 0.0f), vec3(0.0f));  // through the center: no spin
  ASSERT_TRUE(w.step().has_value());
  EXPECT_NEAR(w.state(b).linear_velocity.x, 2.0f, 1e-5f);
  EXPECT_LT(glm::length(w.state(b).angular_velocity), 1e-6f);
  EXPECT_NEAR(w.state(b).position.x, 2.0f * s.step, 1e-5f);
  EXPECT_NEAR(w.interpolated(b, 0.5f).position.x, 1.0f * s.step, 1e-5f);
  EXPECT_NEAR(w.kinetic_energy(), 0.5f * 4.0f * 4.0f, 1e-4f);
  // Off center: it spins too, about the axis r x J.
  w.apply_impulse(b, vec3(0.0f, 0.0f, 1.0f), w.state(b).position + vec3(0.0f, 0.5f, 0.0f));
  ASSERT_TRUE(w.step().has_value());
  EXPECT_GT(w.state(b).angular_velocity.x, 0.1f);
}

TEST(World, BadSettingsAndBodiesAreErrors) {
  WorldSettings s;
  s.step = 0.0f;
  EXPECT_FALSE(World::create(s).has_value());
  s = {};
  s.solver_iterations = 0;
  EXPECT_FALSE(World::create(s).has_value());
  World w = make();
  EXPECT_FALSE(w.add_box(Obb{vec3(0.0f), glm::mat3(1.0f), vec3(0.0f, 1.0f, 1.0f)}, 1.0f).has_value());
  EXPECT_FALSE(w.add_sphere(Sphere{vec3(0.0f), 1.0f}, -1.0f).has_value());
  EXPECT_FALSE(w.add_sphere(Sphere{vec3(NAN), 1.0f}, 1.0f).has_value());
  EXPECT_FALSE(w.add_capsule(Capsule{vec3(0.0f), vec3(1.0f), 0.0f}, 1.0f).has_value());
  EXPECT_FALSE(w.add_plane(Plane{vec3(0.0f), 0.0f}).has_value());
  EXPECT_EQ(w.body_count(), 0u);
}

}  // namespace
