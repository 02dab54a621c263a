#pragma once
// Particles joined by springs and distance constraints, colliding with planes, spheres, capsules
// and boxes: ropes, chains, hair strands, soft attachments. The book's particle and spring
// primer, solved the way games do it today: XPBD (extended position-based dynamics) in small
// substeps. Springs are compliant distance constraints (compliance = 1 / stiffness) with an
// implicit damper along them, so their stiffness and damping are physical (N/m, N s/m) and
// independent of the step, and the solve is stable at any step and stiffness: stiff springs
// converge to rigid rods instead of exploding. Friction is applied at the position level (static and kinetic),
// restitution on the normal velocity after each substep.
//
// Setup (adding particles, constraints, colliders) allocates; step() allocates nothing and is
// deterministic: equal inputs give bit-identical states. One system per thread.
#include <cstddef>
#include <span>
#include <vector>

#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/physics/shapes.h"

namespace anima::physics {

struct PhysicsMaterial {
  float friction = 0.4f;     // Coulomb coefficient, static and kinetic
  float restitution = 0.0f;  // 0: contacts stop, 1: they bounce back at the arrival speed
};

template <class Shape>
struct Collider {
  Shape shape;
  PhysicsMaterial material;
};

// Solid obstacles: particles are pushed out of them (a plane's solid is the half space behind
// it). Move them between steps (a head sphere following its bone); a step treats them as still.
struct Colliders {
  std::vector<Collider<Plane>> planes;
  std::vector<Collider<Sphere>> spheres;
  std::vector<Collider<Capsule>> capsules;
  std::vector<Collider<Obb>> boxes;
  bool empty() const { return planes.empty() && spheres.empty() && capsules.empty() && boxes.empty(); }
};

// How springs act (rods are always constraints).
enum class SpringModel {
  // XPBD compliant constraints: stable at any stiffness and step; behaves like implicit Euler,
  // so undamped springs still lose energy at about stiffness / mass x substep per second
  // (docs/PHYSICS.md has the figures). Right for stiff springs, hair, anything that must not
  // explode.
  kCompliant,
  // Hooke forces integrated with symplectic Euler (the book's springs): energy oscillates but
  // does not drift, so undamped systems keep swinging. Stable only while every spring's
  // sqrt(stiffness x (1/m_a + 1/m_b)) x substep stays below about 1.
  kForce,
};

struct ParticleSettings {
  vec3 gravity{0.0f, -9.81f, 0.0f};
  SpringModel springs = SpringModel::kCompliant;
  int substeps = 8;    // per step: XPBD converges with the substep, not the iteration count
  int iterations = 1;  // constraint passes per substep
  float drag = 0.0f;   // linear air drag, 1/s (velocity decays as exp(-drag t))
};

// Fixed-step clock for rendering at any frame rate: advance() says how many fixed steps to run
// for the frame's time, alpha() how far the frame lies between the last two steps.
class FixedStep {
 public:
  explicit FixedStep(float step = 1.0f / 60.0f, int max_steps = 8) : step_(step), max_steps_(max_steps) {}
  // Steps to run now (at most max_steps: a long hitch drops time instead of spiralling).
  int advance(float frame_dt);
  float alpha() const { return step_ > 0.0f ? accumulated_ / step_ : 0.0f; }
  float step() const { return step_; }

 private:
  float step_;
  int max_steps_;
  float accumulated_ = 0.0f;
};

class ParticleSystem {
 public:
  // Fails for fewer than 1 substep or iteration, negative drag, non-finite gravity.
  static Result<ParticleSystem> create(const ParticleSettings& settings = {});

  // --- setup (allocates) ---
  // mass > 0: simulated; mass == 0: kinematic (moved by the caller only: an attachment, a root).
  // radius: the particle's collision radius (0: a point). Returns the particle's index.
  Result<int> add_particle(const vec3& position, float mass, float radius = 0.0f);
  // A spring between two particles: stiffness in N/m (> 0), damping in N s/m (>= 0) along the
  // spring; rest length < 0 takes the current distance.
  Result<int> add_spring(int a, int b, float stiffness, float damping = 0.0f, float rest_length = -1.0f);
  // An inextensible rod (a spring of infinite stiffness).
  Result<int> add_distance(int a, int b, float rest_length = -1.0f);
  Colliders colliders;

  // --- per step (no allocation) ---
  // Advances by dt seconds (> 0, finite) in settings.substeps substeps.
  Status step(float dt);
  // A kinematic particle's position at the end of the next step; it moves there linearly over
  // the substeps (so constraints see a smooth motion). Ignored for simulated particles.
  void move_kinematic(int particle, const vec3& target);
  // Puts a particle somewhere with a velocity (teleport: no motion in between).
  void set_state(int particle, const vec3& position, const vec3& velocity);

  // --- state ---
  std::size_t size() const { return position_.size(); }
  std::size_t constraint_count() const { return constraints_.size(); }
  std::span<const vec3> positions() const { return position_; }
  std::span<const vec3> velocities() const { return velocity_; }
  float mass(int particle) const;
  // Positions between the previous step's end and the last one's (alpha from FixedStep).
  void interpolate(float alpha, std::span<vec3> out) const;
  // Energies in joules: kinetic, and potential (gravity relative to the origin along -gravity,
  // plus the springs' 1/2 k stretch^2). Rods store none.
  float kinetic_energy() const;
  float potential_energy() const;
  // The current length of constraint i and its rest length.
  float length(int constraint) const;
  float rest_length(int constraint) const;
  // Particles that touched a collider during the last step.
  std::size_t contact_count() const { return contacts_; }
  const ParticleSettings& settings() const { return settings_; }

 private:
  struct Constraint {
    int a, b;
    float rest;
    float compliance;  // 1 / stiffness, 0 for rods
    float damping;
  };
  struct Contact {
    vec3 normal;
    float normal_speed;  // along the normal before the substep's solve (negative: arriving)
    float restitution;
    bool active;   // in this substep
    bool touched;  // in this step
  };
  explicit ParticleSystem(const ParticleSettings& s) : settings_(s) {}
  Status check_pair(int a, int b, const char* what) const;
  // One substep of length h; kinematic particles move to kinematic_t of the way to their target.
  void substep(float h, float kinematic_t);
  void collide(std::size_t i);

  ParticleSettings settings_;
  std::vector<vec3> position_, previous_, predicted_, velocity_, step_start_, kinematic_from_, kinematic_to_;
  std::vector<float> inv_mass_, radius_, lambda_;
  std::vector<Contact> contact_;
  std::vector<Constraint> constraints_;
  std::size_t contacts_ = 0;
};

}  // namespace anima::physics
