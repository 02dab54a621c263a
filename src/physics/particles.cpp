// XPBD particles: per substep, integrate velocities and predict positions, project the
// constraints (Gauss-Seidel, Lagrange multipliers reset each substep: "small steps") and the
// collisions, derive velocities from the motion, then apply restitution to the contacts.
#include "anima/physics/particles.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace anima::physics {

namespace {

bool finite(const vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// A particle (center x, radius r) against one solid: the push-out normal and depth (> 0 when
// penetrating).
struct Penetration {
  vec3 normal{0.0f};
  float depth = 0.0f;
};

Penetration against(const Plane& p, const vec3& x, float r) { return {p.normal, r - p.signed_distance(x)}; }

Penetration against_point(const vec3& c, float radius, const vec3& x, float r) {
  const vec3 d = x - c;
  const float dist2 = glm::dot(d, d), reach = radius + r;
  if (dist2 >= reach * reach) return {};
  const float dist = std::sqrt(dist2);
  // At the very center any direction is as good: push up.
  return {dist > 1e-12f ? d / dist : vec3(0.0f, 1.0f, 0.0f), reach - dist};
}

Penetration against(const Sphere& s, const vec3& x, float r) { return against_point(s.center, s.radius, x, r); }

Penetration against(const Capsule& c, const vec3& x, float r) {
  return against_point(c.a + (c.b - c.a) * closest_on_segment(c.a, c.b, x), c.radius, x, r);
}

Penetration against(const Obb& b, const vec3& x, float r) {
  const vec3 l = b.to_local(x);
  const vec3 q = glm::clamp(l, -b.half_extents, b.half_extents);
  if (q != l) return against_point(b.to_world(q), 0.0f, x, r);  // outside: from the closest point
  // Inside: out through the nearest face.
  int axis = 0;
  float best = b.half_extents.x - std::abs(l.x);
  for (int i = 1; i < 3; ++i) {
    const float gap = b.half_extents[i] - std::abs(l[i]);
    if (gap < best) best = gap, axis = i;
  }
  return {b.axes[axis] * (l[axis] < 0.0f ? -1.0f : 1.0f), best + r};
}

}  // namespace

int FixedStep::advance(float frame_dt) {
  if (!(step_ > 0.0f) || !std::isfinite(frame_dt) || frame_dt <= 0.0f) return 0;
  accumulated_ += frame_dt;
  int steps = 0;
  while (accumulated_ >= step_ && steps < max_steps_) {
    accumulated_ -= step_;
    ++steps;
  }
  if (steps == max_steps_ && accumulated_ >= step_) accumulated_ = std::fmod(accumulated_, step_);  // drop the backlog
  return steps;
}

Result<ParticleSystem> ParticleSystem::create(const ParticleSettings& s) {
  if (s.substeps < 1 || s.iterations < 1)
    return make_error("particle system: substeps and iterations must be at least 1 (got " + std::to_string(s.substeps) +
                      " and " + std::to_string(s.iterations) + ")");
  if (!(s.drag >= 0.0f) || !std::isfinite(s.drag)) return make_error("particle system: drag must be finite and >= 0");
  if (!finite(s.gravity)) return make_error("particle system: gravity must be finite");
  return ParticleSystem(s);
}

Result<int> ParticleSystem::add_particle(const vec3& position, float mass, float radius) {
  if (!finite(position)) return make_error("particle system: particle position must be finite");
  if (!(mass >= 0.0f) || !std::isfinite(mass)) return make_error("particle system: mass must be finite and >= 0 (0: kinematic)");
  if (!(radius >= 0.0f) || !std::isfinite(radius)) return make_error("particle system: radius must be finite and >= 0");
  position_.push_back(position);
  previous_.push_back(position);
  predicted_.push_back(position);
  velocity_.push_back(vec3(0.0f));
  step_start_.push_back(position);
  kinematic_from_.push_back(position);
  kinematic_to_.push_back(position);
  inv_mass_.push_back(mass > 0.0f ? 1.0f / mass : 0.0f);
  radius_.push_back(radius);
  contact_.push_back({});
  return static_cast<int>(position_.size() - 1);
}

Status ParticleSystem::check_pair(int a, int b, const char* what) const {
  const auto n = static_cast<int>(size());
  if (a < 0 || b < 0 || a >= n || b >= n)
    return make_error(std::string("particle system: ") + what + " between particles " + std::to_string(a) + " and " +
                      std::to_string(b) + ", but there are " + std::to_string(n));
  if (a == b) return make_error(std::string("particle system: ") + what + " from particle " + std::to_string(a) + " to itself");
  return ok();
}

Result<int> ParticleSystem::add_spring(int a, int b, float stiffness, float damping, float rest_length) {
  ANIMA_CHECK(check_pair(a, b, "spring"));
  if (!(stiffness > 0.0f) || !std::isfinite(stiffness)) return make_error("particle system: spring stiffness must be finite and > 0 (N/m)");
  if (!(damping >= 0.0f) || !std::isfinite(damping)) return make_error("particle system: spring damping must be finite and >= 0 (N s/m)");
  if (!std::isfinite(rest_length)) return make_error("particle system: rest length must be finite");
  const float rest = rest_length < 0.0f ? glm::distance(position_[std::size_t(a)], position_[std::size_t(b)]) : rest_length;
  constraints_.push_back({a, b, rest, 1.0f / stiffness, damping});
  lambda_.push_back(0.0f);
  return static_cast<int>(constraints_.size() - 1);
}

Result<int> ParticleSystem::add_distance(int a, int b, float rest_length) {
  ANIMA_CHECK(check_pair(a, b, "distance constraint"));
  if (!std::isfinite(rest_length)) return make_error("particle system: rest length must be finite");
  const float rest = rest_length < 0.0f ? glm::distance(position_[std::size_t(a)], position_[std::size_t(b)]) : rest_length;
  constraints_.push_back({a, b, rest, 0.0f, 0.0f});
  lambda_.push_back(0.0f);
  return static_cast<int>(constraints_.size() - 1);
}

void ParticleSystem::move_kinematic(int i, const vec3& target) {
  if (i < 0 || std::size_t(i) >= size() || inv_mass_[std::size_t(i)] > 0.0f || !finite(target)) return;
  kinematic_to_[std::size_t(i)] = target;
}

void ParticleSystem::set_state(int i, const vec3& position, const vec3& velocity) {
  if (i < 0 || std::size_t(i) >= size() || !finite(position) || !finite(velocity)) return;
  const auto k = std::size_t(i);
  position_[k] = previous_[k] = predicted_[k] = step_start_[k] = kinematic_from_[k] = kinematic_to_[k] = position;
  velocity_[k] = inv_mass_[k] > 0.0f ? velocity : vec3(0.0f);
}

float ParticleSystem::mass(int i) const {
  const float w = inv_mass_[std::size_t(i)];
  return w > 0.0f ? 1.0f / w : 0.0f;
}

Status ParticleSystem::step(float dt) {
  if (!(dt > 0.0f) || !std::isfinite(dt)) return make_error("particle system: step of " + std::to_string(dt) + " s (must be finite and > 0)");
  const std::size_t n = size();
  for (std::size_t i = 0; i < n; ++i) {
    step_start_[i] = position_[i];
    kinematic_from_[i] = position_[i];
    contact_[i].touched = false;
  }
  const int substeps = settings_.substeps;
  const float h = dt / float(substeps);
  for (int s = 0; s < substeps; ++s) substep(h, float(s + 1) / float(substeps));
  contacts_ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (inv_mass_[i] == 0.0f) position_[i] = kinematic_to_[i];  // exactly, whatever the rounding
    contacts_ += contact_[i].touched;
  }
  return ok();
}

void ParticleSystem::substep(float h, float kinematic_t) {
  const std::size_t n = size();
  const vec3 g = settings_.gravity;
  const float drag = settings_.drag > 0.0f ? std::exp(-settings_.drag * h) : 1.0f;
  const bool forces = settings_.springs == SpringModel::kForce;
  // 0. Spring forces (force model): v += h F / m, symplectic Euler with the predict below.
  if (forces)
    for (const Constraint& k : constraints_) {
      if (k.compliance == 0.0f) continue;
      const auto a = std::size_t(k.a), b = std::size_t(k.b);
      const vec3 d = position_[a] - position_[b];
      const float len = glm::length(d);
      if (!(len > 1e-12f)) continue;
      const vec3 impulse = d * (-(len - k.rest) / (k.compliance * len) * h);  // -k C dir h
      velocity_[a] += impulse * inv_mass_[a];
      velocity_[b] -= impulse * inv_mass_[b];
    }
  // 1. Predict.
  for (std::size_t i = 0; i < n; ++i) {
    previous_[i] = position_[i];
    contact_[i].active = false;
    if (inv_mass_[i] > 0.0f) {
      velocity_[i] = (velocity_[i] + g * h) * drag;
      position_[i] += velocity_[i] * h;
    } else {
      const vec3 to = glm::mix(kinematic_from_[i], kinematic_to_[i], kinematic_t);
      velocity_[i] = (to - position_[i]) * (1.0f / h);
      position_[i] = to;
    }
    predicted_[i] = position_[i];
  }
  // 2. Constraints and collisions.
  std::fill(lambda_.begin(), lambda_.end(), 0.0f);
  const float inv_h = 1.0f / h, inv_h2 = inv_h * inv_h;
  for (int it = 0; it < settings_.iterations; ++it) {
    for (std::size_t c = 0; c < constraints_.size(); ++c) {
      const Constraint& k = constraints_[c];
      if (forces && k.compliance != 0.0f) continue;  // applied as a force above
      const auto a = std::size_t(k.a), b = std::size_t(k.b);
      const float wa = inv_mass_[a], wb = inv_mass_[b], w = wa + wb;
      if (w == 0.0f) continue;
      const vec3 d = position_[a] - position_[b];
      const float len2 = glm::dot(d, d);
      if (!(len2 > 1e-24f)) continue;  // coincident: no direction to push along
      const float len = std::sqrt(len2);
      const vec3 dir = d / len;
      const float C = len - k.rest;
      // XPBD (Macklin et al. 2016): alpha~ = compliance / h^2. (Damping is a velocity pass
      // below: in the position solve it would bias the statics of Gauss-Seidel chains.)
      const float alpha = k.compliance * inv_h2;
      const float dl = (-C - alpha * lambda_[c]) / (w + alpha);
      lambda_[c] += dl;
      position_[a] += dir * (wa * dl);
      position_[b] -= dir * (wb * dl);
    }
    if (!colliders.empty())
      for (std::size_t i = 0; i < n; ++i)
        if (inv_mass_[i] > 0.0f) collide(i);
  }
  // 3. Velocities: the predicted ones plus what the corrections moved. (The same as
  // (x - previous) / h, but free particles keep their exact velocity: far from the origin the
  // rounding of x would otherwise feed back into v, a drift of 1% per second at 10 m.)
  const float rest_speed = 2.0f * glm::length(g) * h;  // slower arrivals come to rest (no jitter)
  for (std::size_t i = 0; i < n; ++i) {
    if (inv_mass_[i] > 0.0f) velocity_[i] += (position_[i] - predicted_[i]) * inv_h;
    const Contact& c = contact_[i];
    if (!c.active) continue;
    const float vn = glm::dot(velocity_[i], c.normal);
    const float e = -c.normal_speed > rest_speed ? c.restitution : 0.0f;
    velocity_[i] += c.normal * (std::max(-e * c.normal_speed, 0.0f) - vn);
  }
  // 4. Spring damping, implicit along each spring: the relative speed becomes v / (1 + c h w)
  // (stable for any damping; nothing at rest, so the statics are untouched).
  for (const Constraint& k : constraints_) {
    if (k.damping == 0.0f) continue;
    const auto a = std::size_t(k.a), b = std::size_t(k.b);
    const float wa = inv_mass_[a], wb = inv_mass_[b], w = wa + wb;
    const vec3 d = position_[a] - position_[b];
    const float len2 = glm::dot(d, d);
    if (w == 0.0f || !(len2 > 1e-24f)) continue;
    const vec3 dir = d * (1.0f / std::sqrt(len2));
    const float vr = glm::dot(velocity_[a] - velocity_[b], dir);
    const float impulse = -vr * k.damping * h / (1.0f + k.damping * h * w);
    velocity_[a] += dir * (wa * impulse);
    velocity_[b] -= dir * (wb * impulse);
  }
}

void ParticleSystem::collide(std::size_t i) {
  const float r = radius_[i];
  auto resolve = [&](const Penetration& p, const PhysicsMaterial& m) {
    if (!(p.depth > 0.0f)) return;
    Contact& c = contact_[i];
    if (!c.active) {
      c.active = c.touched = true;
      c.normal = p.normal;
      c.normal_speed = glm::dot(velocity_[i], p.normal);  // the predicted velocity: arriving speed
      c.restitution = m.restitution;
    }
    vec3& x = position_[i];
    x += p.normal * p.depth;
    // Position-level Coulomb friction (Macklin et al. 2014): the tangential motion this substep
    // is undone up to friction x the normal correction (all of it: sticking).
    const vec3 dx = x - previous_[i];
    const vec3 dt = dx - p.normal * glm::dot(dx, p.normal);
    const float lt = glm::length(dt), limit = m.friction * p.depth;
    x -= lt <= limit ? dt : dt * (limit / lt);
  };
  for (const auto& c : colliders.planes) resolve(against(c.shape, position_[i], r), c.material);
  for (const auto& c : colliders.spheres) resolve(against(c.shape, position_[i], r), c.material);
  for (const auto& c : colliders.capsules) resolve(against(c.shape, position_[i], r), c.material);
  for (const auto& c : colliders.boxes) resolve(against(c.shape, position_[i], r), c.material);
}

void ParticleSystem::interpolate(float alpha, std::span<vec3> out) const {
  const std::size_t n = std::min(out.size(), size());
  for (std::size_t i = 0; i < n; ++i) out[i] = glm::mix(step_start_[i], position_[i], alpha);
}

float ParticleSystem::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < size(); ++i)
    if (inv_mass_[i] > 0.0f) e += 0.5 * double(glm::dot(velocity_[i], velocity_[i])) / double(inv_mass_[i]);
  return float(e);
}

float ParticleSystem::potential_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < size(); ++i)
    if (inv_mass_[i] > 0.0f) e -= double(glm::dot(settings_.gravity, position_[i])) / double(inv_mass_[i]);
  for (const Constraint& k : constraints_) {
    if (k.compliance == 0.0f) continue;
    const double stretch = double(glm::distance(position_[std::size_t(k.a)], position_[std::size_t(k.b)])) - double(k.rest);
    e += 0.5 * stretch * stretch / double(k.compliance);
  }
  return float(e);
}

float ParticleSystem::length(int c) const {
  const Constraint& k = constraints_[std::size_t(c)];
  return glm::distance(position_[std::size_t(k.a)], position_[std::size_t(k.b)]);
}

float ParticleSystem::rest_length(int c) const { return constraints_[std::size_t(c)].rest; }

}  // namespace anima::physics
