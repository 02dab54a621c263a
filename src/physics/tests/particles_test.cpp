// Particles: settled lengths against statics, energy over long runs, free fall, bounces and
// friction against the analytic motion, collisions, kinematic attachments, determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "anima/physics/particles.h"

namespace {

using namespace anima;
using namespace anima::physics;

constexpr float kG = 9.81f;

ParticleSystem make(ParticleSettings s = {}) {
  auto r = ParticleSystem::create(s);
  EXPECT_TRUE(r.has_value());
  return std::move(*r);
}

// A vertical chain: particle 0 pinned at the origin, `count` particles of `mass` below it, joined
// by springs of rest length `rest`.
struct Chain {
  ParticleSystem system;
  std::vector<int> springs;
};
Chain hanging_chain(int count, float mass, float rest, float stiffness, float damping, vec3 direction = vec3(0, -1, 0),
                    ParticleSettings s = {}) {
  Chain c{make(s), {}};
  int prev = *c.system.add_particle(vec3(0.0f), 0.0f);
  for (int i = 1; i <= count; ++i) {
    const int p = *c.system.add_particle(direction * (rest * float(i)), mass);
    c.springs.push_back(*c.system.add_spring(prev, p, stiffness, damping, rest));
    prev = p;
  }
  return c;
}

TEST(Particles, AHangingSpringChainSettlesToTheStaticLengthsAtEveryStepRate) {
  // Spring i carries the weight of the particles below it: L_i = rest + (count - i) m g / k.
  const int count = 10;
  const float m = 0.1f, rest = 0.1f, k = 50.0f;
  ParticleSettings settings;
  settings.drag = 1.0f;  // settles in the 20 s (drag changes nothing at rest)
  for (const SpringModel model : {SpringModel::kCompliant, SpringModel::kForce})
  for (const float hz : {30.0f, 60.0f, 120.0f, 240.0f}) {
    settings.springs = model;
    Chain c = hanging_chain(count, m, rest, k, 1.0f, vec3(0, -1, 0), settings);
    for (int i = 0; i < int(20.0f * hz); ++i) ASSERT_TRUE(c.system.step(1.0f / hz).has_value());
    for (int i = 0; i < count; ++i) {
      const float want = rest + float(count - i) * m * kG / k;
      EXPECT_NEAR(c.system.length(c.springs[std::size_t(i)]), want, 0.01f * want) << hz << " Hz, spring " << i;
    }
    EXPECT_LT(c.system.kinetic_energy(), 1e-6f) << hz << " Hz, model " << int(model);
  }
}

// An undamped spring chain released horizontally: it swings and stretches. Returns the energy
// at the start, at rest (the lowest: hanging still), and the highest, lowest and final energy
// over 10,000 steps.
struct EnergyRun {
  float start, rest, highest, lowest, end;
  float swing() const { return start - rest; }
};
EnergyRun undamped_chain(SpringModel model, float hz) {
  ParticleSettings s;
  s.springs = model;
  Chain c = hanging_chain(8, 0.2f, 0.15f, 200.0f, 0.0f, vec3(1, 0, 0), s);
  ParticleSettings settle;
  settle.drag = 2.0f;
  Chain still = hanging_chain(8, 0.2f, 0.15f, 200.0f, 2.0f, vec3(0, -1, 0), settle);
  for (int i = 0; i < 2000; ++i) EXPECT_TRUE(still.system.step(1.0f / 60.0f).has_value());
  EnergyRun r{};
  r.rest = still.system.kinetic_energy() + still.system.potential_energy();
  r.start = r.highest = r.lowest = c.system.kinetic_energy() + c.system.potential_energy();
  for (int i = 0; i < 10000; ++i) {
    EXPECT_TRUE(c.system.step(1.0f / hz).has_value());
    const float e = c.system.kinetic_energy() + c.system.potential_energy();
    r.highest = std::max(r.highest, e);
    r.lowest = std::min(r.lowest, e);
  }
  r.end = c.system.kinetic_energy() + c.system.potential_energy();
  return r;
}

TEST(Particles, UndampedEnergyNeverGrowsOver10000Steps) {
  for (const float hz : {30.0f, 60.0f, 240.0f}) {
    // Compliant springs (XPBD): the energy never rises above the start, at any step rate.
    const EnergyRun xpbd = undamped_chain(SpringModel::kCompliant, hz);
    ASSERT_GT(xpbd.swing(), 10.0f);
    EXPECT_LE(xpbd.highest - xpbd.start, 1e-4f * xpbd.swing()) << hz << " Hz";
    // Force springs (symplectic Euler): the energy oscillates within a band set by the step and
    // does not drift: the end lies inside the band, the band is narrow at small steps.
    const EnergyRun force = undamped_chain(SpringModel::kForce, hz);
    const float band = hz >= 240.0f ? 0.01f : hz >= 60.0f ? 0.04f : 0.15f;
    EXPECT_LE(force.highest - force.start, band * force.swing()) << hz << " Hz";
    EXPECT_GE(force.lowest - force.start, -band * force.swing()) << hz << " Hz";
    EXPECT_NEAR(force.end, force.start, band * force.swing()) << hz << " Hz";
  }
}

TEST(Particles, FreeFallFollowsTheParabola) {
  ParticleSystem s = make();
  const int p = *s.add_particle(vec3(0.0f, 10.0f, 0.0f), 1.0f);
  s.set_state(p, vec3(0.0f, 10.0f, 0.0f), vec3(2.0f, 3.0f, 0.0f));
  for (int i = 0; i < 60; ++i) ASSERT_TRUE(s.step(1.0f / 60.0f).has_value());
  const vec3 x = s.positions()[std::size_t(p)];
  EXPECT_NEAR(x.x, 2.0f, 1e-4f);
  EXPECT_NEAR(x.y, 10.0f + 3.0f - 0.5f * kG, 0.005f * 0.5f * kG);  // symplectic Euler: O(h) in the drop
  EXPECT_NEAR(s.velocities()[std::size_t(p)].y, 3.0f - kG, 1e-3f);
}

TEST(Particles, BouncesLoseWhatRestitutionSaysAndRestingContactsStayPut) {
  const float r = 0.05f;
  for (const float e : {0.0f, 0.5f, 0.8f}) {
    ParticleSystem s = make();
    const int p = *s.add_particle(vec3(0.0f, 1.0f, 0.0f), 1.0f, r);
    s.colliders.planes.push_back({Plane{}, PhysicsMaterial{0.0f, e}});
    float lowest = 10.0f, apex = 0.0f;
    bool bounced = false;
    for (int i = 0; i < 240; ++i) {
      ASSERT_TRUE(s.step(1.0f / 120.0f).has_value());
      const float y = s.positions()[std::size_t(p)].y, vy = s.velocities()[std::size_t(p)].y;
      lowest = std::min(lowest, y);
      if (s.contact_count() > 0) bounced = true;
      if (bounced && vy > 0.0f) apex = std::max(apex, y);
      if (bounced && vy < 0.0f && apex > 0.0f) break;  // past the first rebound's apex
    }
    EXPECT_GE(lowest, r - 1e-4f);
    // Rebound height: e^2 of the drop (the center falls 1 - r onto the contact height r).
    if (e == 0.0f) {
      EXPECT_EQ(apex, 0.0f);  // never rose again
    } else {
      EXPECT_NEAR(apex - r, e * e * (1.0f - r), 0.05f * (1.0f - r)) << "restitution " << e;
    }
  }
  // Resting: dropped with e = 0, it stops at the contact height and stays.
  ParticleSystem s = make();
  const int p = *s.add_particle(vec3(0.0f, 0.5f, 0.0f), 1.0f, r);
  s.colliders.planes.push_back({Plane{}, PhysicsMaterial{0.5f, 0.0f}});
  for (int i = 0; i < 240; ++i) ASSERT_TRUE(s.step(1.0f / 60.0f).has_value());
  EXPECT_NEAR(s.positions()[std::size_t(p)].y, r, 1e-5f);
  EXPECT_LT(glm::length(s.velocities()[std::size_t(p)]), 1e-4f);
  EXPECT_EQ(s.contact_count(), 1u);
}

TEST(Particles, FrictionHoldsOnShallowSlopesAndSlidesWithCoulombDeceleration) {
  // A 30-degree slope through the origin, falling toward +x.
  const float theta = glm::radians(30.0f), r = 0.02f;
  const vec3 n(std::sin(theta), std::cos(theta), 0.0f), down_slope(std::cos(theta), -std::sin(theta), 0.0f);
  for (const float mu : {0.8f, 0.2f}) {
    ParticleSystem s = make();
    const vec3 start = n * r;  // touching
    const int p = *s.add_particle(start, 1.0f, r);
    s.colliders.planes.push_back({Plane::through(vec3(0.0f), n), PhysicsMaterial{mu, 0.0f}});
    const float t = 1.0f;
    for (int i = 0; i < 60; ++i) ASSERT_TRUE(s.step(1.0f / 60.0f).has_value());
    const float along = glm::dot(s.positions()[std::size_t(p)] - start, down_slope);
    EXPECT_NEAR(glm::dot(s.positions()[std::size_t(p)], n), r, 1e-4f);  // on the surface
    if (mu > std::tan(theta)) {
      EXPECT_LT(std::abs(along), 1e-4f);  // static friction holds it
    } else {
      const float a = kG * (std::sin(theta) - mu * std::cos(theta));
      EXPECT_NEAR(along, 0.5f * a * t * t, 0.03f * 0.5f * a * t * t);
    }
  }
}

TEST(Particles, ParticlesStayOutOfSpheresCapsulesAndBoxes) {
  // A grid of particles rains onto one collider of each kind, then everything settles.
  const float r = 0.02f;
  ParticleSystem s = make();
  s.colliders.spheres.push_back({Sphere{vec3(-2.0f, 0.5f, 0.0f), 0.5f}, {}});
  s.colliders.capsules.push_back({Capsule{vec3(-0.4f, 0.4f, -0.5f), vec3(0.4f, 0.6f, 0.5f), 0.3f}, {}});
  Obb box{vec3(2.0f, 0.4f, 0.0f), glm::mat3_cast(glm::angleAxis(0.5f, glm::normalize(vec3(1, 1, 0)))), vec3(0.4f, 0.3f, 0.5f)};
  s.colliders.boxes.push_back({box, {}});
  s.colliders.planes.push_back({Plane{}, {}});
  for (int x = 0; x < 40; ++x)
    for (int z = 0; z < 10; ++z) ASSERT_TRUE(s.add_particle(vec3(-3.0f + 0.15f * float(x), 2.0f, -0.5f + 0.1f * float(z)), 0.01f, r).has_value());
  int touched = 0;
  for (int i = 0; i < 180; ++i) {
    ASSERT_TRUE(s.step(1.0f / 60.0f).has_value());
    for (const vec3& p : s.positions()) {
      ASSERT_GE(glm::distance(p, vec3(-2.0f, 0.5f, 0.0f)), 0.5f + r - 1e-4f);
      const Capsule& c = s.colliders.capsules[0].shape;
      ASSERT_GE(glm::distance(p, c.a + (c.b - c.a) * closest_on_segment(c.a, c.b, p)), c.radius + r - 1e-4f);
      ASSERT_FALSE(box.contains(p));
      ASSERT_GE(glm::distance(box.closest_point(p), p), r - 1e-4f);
      ASSERT_GE(p.y, r - 1e-4f);
    }
    touched = std::max(touched, int(s.contact_count()));
  }
  EXPECT_GT(touched, 300);
}

TEST(Particles, KinematicParticlesMoveWhereTheyAreToldAndDragTheChain) {
  ParticleSettings settings;
  settings.drag = 1.0f;
  Chain c = hanging_chain(6, 0.1f, 0.1f, 100.0f, 0.5f, vec3(0, -1, 0), settings);
  for (int i = 0; i < 120; ++i) ASSERT_TRUE(c.system.step(1.0f / 60.0f).has_value());
  // The root moves 0.5 m sideways in one step, then stays.
  c.system.move_kinematic(0, vec3(0.5f, 0.0f, 0.0f));
  ASSERT_TRUE(c.system.step(1.0f / 60.0f).has_value());
  EXPECT_EQ(c.system.positions()[0], vec3(0.5f, 0.0f, 0.0f));
  for (int i = 0; i < 600; ++i) ASSERT_TRUE(c.system.step(1.0f / 60.0f).has_value());
  EXPECT_EQ(c.system.positions()[0], vec3(0.5f, 0.0f, 0.0f));
  for (std::size_t i = 1; i < c.system.size(); ++i) EXPECT_NEAR(c.system.positions()[i].x, 0.5f, 0.01f);
  // Simulated particles ignore move_kinematic.
  const vec3 before = c.system.positions()[3];
  c.system.move_kinematic(3, vec3(9.0f));
  ASSERT_TRUE(c.system.step(1.0f / 60.0f).has_value());
  EXPECT_LT(glm::distance(c.system.positions()[3], before), 1e-3f);
}

TEST(Particles, StiffRodsStayRigidAtThirtyHertz) {
  // Rods and very stiff springs (1e6 N/m on 0.1 kg: explicit integration would need steps under
  // 0.6 ms) released horizontally at 30 Hz (8 substeps): no explosion, lengths kept within 2%.
  ParticleSystem s = make();
  int prev = *s.add_particle(vec3(0.0f), 0.0f);
  std::vector<int> links;
  for (int i = 1; i <= 12; ++i) {
    const int p = *s.add_particle(vec3(0.1f * float(i), 0.0f, 0.0f), 0.1f);
    links.push_back(i % 2 ? *s.add_distance(prev, p) : *s.add_spring(prev, p, 1e6f, 0.0f));
    prev = p;
  }
  for (int i = 0; i < 900; ++i) {
    ASSERT_TRUE(s.step(1.0f / 30.0f).has_value());
    for (const vec3& v : s.velocities()) ASSERT_LT(glm::length(v), 20.0f);
  }
  for (const int l : links) EXPECT_NEAR(s.length(l), 0.1f, 0.002f);
}

TEST(Particles, EqualInputsGiveBitIdenticalStates) {
  auto run = [] {
    Chain c = hanging_chain(20, 0.05f, 0.05f, 80.0f, 0.1f, glm::normalize(vec3(1, -0.3f, 0.2f)));
    c.system.colliders.spheres.push_back({Sphere{vec3(0.4f, -0.6f, 0.0f), 0.3f}, {0.3f, 0.2f}});
    c.system.colliders.planes.push_back({Plane::through(vec3(0.0f, -1.0f, 0.0f), vec3(0, 1, 0)), {0.6f, 0.0f}});
    for (int i = 0; i < 1000; ++i) EXPECT_TRUE(c.system.step(1.0f / 60.0f).has_value());
    return std::vector<vec3>(c.system.positions().begin(), c.system.positions().end());
  };
  const auto a = run(), b = run();
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(vec3)), 0);
}

TEST(Particles, FixedStepCountsStepsAndInterpolates) {
  FixedStep clock(1.0f / 60.0f, 4);
  int steps = 0;
  for (int frame = 0; frame < 144; ++frame) {
    steps += clock.advance(1.0f / 144.0f);
    EXPECT_GE(clock.alpha(), 0.0f);
    EXPECT_LT(clock.alpha(), 1.0f);
  }
  EXPECT_NEAR(steps, 60, 1);
  EXPECT_EQ(clock.advance(1.0f), 4);  // a hitch: capped, the backlog dropped
  EXPECT_LT(clock.alpha(), 1.0f);
  // Interpolation runs from the previous step's end to the last one's.
  ParticleSystem s = make();
  const int p = *s.add_particle(vec3(0.0f), 1.0f);
  s.set_state(p, vec3(0.0f), vec3(1.0f, 0.0f, 0.0f));
  ASSERT_TRUE(s.step(0.5f).has_value());
  std::vector<vec3> out(1);
  s.interpolate(0.5f, out);
  EXPECT_NEAR(out[0].x, 0.25f, 1e-5f);
}

TEST(Particles, BadSetupAndStepsAreErrors) {
  ParticleSettings bad;
  bad.substeps = 0;
  EXPECT_FALSE(ParticleSystem::create(bad).has_value());
  bad = {};
  bad.gravity = vec3(NAN);
  EXPECT_FALSE(ParticleSystem::create(bad).has_value());
  ParticleSystem s = make();
  EXPECT_FALSE(s.add_particle(vec3(0.0f), -1.0f).has_value());
  EXPECT_FALSE(s.add_particle(vec3(INFINITY), 1.0f).has_value());
  ASSERT_TRUE(s.add_particle(vec3(0.0f), 1.0f).has_value());
  ASSERT_TRUE(s.add_particle(vec3(1.0f), 1.0f).has_value());
  const auto spring = s.add_spring(0, 5, 10.0f);
  ASSERT_FALSE(spring.has_value());
  EXPECT_NE(spring.error().message().find("between particles 0 and 5, but there are 2"), std::string::npos);
  EXPECT_FALSE(s.add_spring(0, 0, 10.0f).has_value());
  EXPECT_FALSE(s.add_spring(0, 1, 0.0f).has_value());
  EXPECT_FALSE(s.add_spring(0, 1, 10.0f, -1.0f).has_value());
  EXPECT_FALSE(s.step(0.0f).has_value());
  EXPECT_FALSE(s.step(NAN).has_value());
  EXPECT_EQ(s.constraint_count(), 0u);
}

}  // namespace
