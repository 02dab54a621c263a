// Bullet's discrete dynamics world with the sequential-impulse solver; one stepSimulation call
// per fixed step (no internal substepping or interpolation: anima's FixedStep decides when).
#include "anima/physics_bullet/world.h"

#include <btBulletDynamicsCommon.h>
#include <glm/gtx/quaternion.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace anima::physics {

namespace {

btVector3 bt(const vec3& v) { return {v.x, v.y, v.z}; }
vec3 glm3(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
btQuaternion bt(const quat& q) { return {q.x, q.y, q.z, q.w}; }
quat glmq(const btQuaternion& q) { return {q.w(), q.x(), q.y(), q.z()}; }
bool finite(const vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

}  // namespace

// Bullet's group / mask test, plus: bodies of one owner (the user index) never collide.
struct OwnerFilter : btOverlapFilterCallback {
  bool needBroadphaseCollision(btBroadphaseProxy* a, btBroadphaseProxy* b) const override {
    if (!((a->m_collisionFilterGroup & b->m_collisionFilterMask) && (b->m_collisionFilterGroup & a->m_collisionFilterMask)))
      return false;
    const auto* oa = static_cast<const btCollisionObject*>(a->m_clientObject);
    const auto* ob = static_cast<const btCollisionObject*>(b->m_clientObject);
    return !(oa && ob && oa->getUserIndex() >= 0 && oa->getUserIndex() == ob->getUserIndex());
  }
};

struct World::Impl {
  WorldSettings settings;
  OwnerFilter owner_filter;
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btDefaultMotionState>> motion_states;
  std::vector<std::unique_ptr<btRigidBody>> bodies;
  std::vector<BodyState> previous;  // before the last step
  std::vector<std::unique_ptr<btTypedConstraint>> joints;

  ~Impl() {
    for (auto& j : joints) world.removeConstraint(j.get());
    for (auto& b : bodies) world.removeRigidBody(b.get());
  }

  Status check_pair(int a, int b) const {
    const auto n = static_cast<int>(bodies.size());
    if (a < 0 || b < 0 || a >= n || b >= n || a == b)
      return make_error("physics world: a joint needs two different bodies of the " + std::to_string(n) + " (got " +
                        std::to_string(a) + " and " + std::to_string(b) + ")");
    return ok();
  }
  // The joint frame in a body's local space.
  btTransform local_frame(int body, const vec3& pivot, const mat3& frame) const {
    const btTransform world_frame(bt(glm::normalize(glm::quat_cast(frame))), bt(pivot));
    return bodies[std::size_t(body)]->getWorldTransform().inverse() * world_frame;
  }
  int add_joint(std::unique_ptr<btTypedConstraint> j) {
    world.addConstraint(j.get(), true);  // no collisions between the two bodies
    joints.push_back(std::move(j));
    return static_cast<int>(joints.size() - 1);
  }

  Result<int> add(std::unique_ptr<btCollisionShape> shape, const vec3& position, const quat& rotation, float mass,
                  const PhysicsMaterial& m) {
    if (!(mass >= 0.0f) || !std::isfinite(mass)) return make_error("physics world: mass must be finite and >= 0 (0: static)");
    if (!finite(position)) return make_error("physics world: body position must be finite");
    btVector3 inertia(0, 0, 0);
    if (mass > 0.0f) shape->calculateLocalInertia(mass, inertia);
    auto motion = std::make_unique<btDefaultMotionState>(btTransform(bt(glm::normalize(rotation)), bt(position)));
    btRigidBody::btRigidBodyConstructionInfo info(mass, motion.get(), shape.get(), inertia);
    info.m_friction = m.friction;
    info.m_restitution = m.restitution;
    auto body = std::make_unique<btRigidBody>(info);
    body->setUserIndex(-1);
    world.addRigidBody(body.get());
    shapes.push_back(std::move(shape));
    motion_states.push_back(std::move(motion));
    bodies.push_back(std::move(body));
    previous.push_back(state_of(*bodies.back()));
    return static_cast<int>(bodies.size() - 1);
  }

  static BodyState state_of(const btRigidBody& b) {
    const btTransform& t = b.getWorldTransform();
    return {glm3(t.getOrigin()), glmq(t.getRotation()), glm3(b.getLinearVelocity()), glm3(b.getAngularVelocity())};
  }
};

World::World(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;
World::~World() = default;

Result<World> World::create(const WorldSettings& s) {
  if (!(s.step > 0.0f) || !std::isfinite(s.step)) return make_error("physics world: step must be finite and > 0");
  if (s.solver_iterations < 1 || s.substeps < 1) return make_error("physics world: substeps and solver_iterations must be at least 1");
  if (!finite(s.gravity)) return make_error("physics world: gravity must be finite");
  auto impl = std::make_unique<Impl>();
  impl->settings = s;
  // A convex shape on a plane gets one new contact point per step without these, so a resting
  // box rocks on a corner for seconds, 7 cm into the ground (the first test caught it): gather
  // several points per step by perturbing the shape, for planes and for convex pairs.
  impl->config.setPlaneConvexMultipointIterations(3, 3);
  if (s.multipoint_convex) impl->config.setConvexConvexMultipointIterations(3, 3);
  impl->world.setGravity(bt(s.gravity));
  impl->world.getPairCache()->setOverlapFilterCallback(&impl->owner_filter);
  impl->world.getSolverInfo().m_numIterations = s.solver_iterations;
  if (s.cache_friction_directions) impl->world.getSolverInfo().m_solverMode |= SOLVER_ENABLE_FRICTION_DIRECTION_CACHING;
  return World(std::move(impl));
}

Result<int> World::add_plane(const Plane& p, const PhysicsMaterial& m) {
  if (!finite(p.normal) || !(glm::dot(p.normal, p.normal) > 0.0f) || !std::isfinite(p.offset))
    return make_error("physics world: plane normal must be finite and nonzero");
  const vec3 n = glm::normalize(p.normal);
  return impl_->add(std::make_unique<btStaticPlaneShape>(bt(n), p.offset), vec3(0.0f), quat(1, 0, 0, 0), 0.0f, m);
}

Result<int> World::add_box(const Obb& b, float mass, const PhysicsMaterial& m) {
  if (!(b.half_extents.x > 0.0f && b.half_extents.y > 0.0f && b.half_extents.z > 0.0f) || !finite(b.half_extents))
    return make_error("physics world: box half extents must be finite and > 0");
  // btBoxShape's collision margin (0.04 by default) is taken out of the extents, so the box
  // collides at its true size; small boxes get a smaller margin.
  auto shape = std::make_unique<btBoxShape>(bt(b.half_extents));
  shape->setMargin(std::min(0.04f, 0.2f * std::min({b.half_extents.x, b.half_extents.y, b.half_extents.z})));
  return impl_->add(std::move(shape), b.center, glm::quat_cast(b.axes), mass, m);
}

Result<int> World::add_sphere(const Sphere& s, float mass, const PhysicsMaterial& m) {
  if (!(s.radius > 0.0f) || !std::isfinite(s.radius)) return make_error("physics world: sphere radius must be finite and > 0");
  return impl_->add(std::make_unique<btSphereShape>(s.radius), s.center, quat(1, 0, 0, 0), mass, m);
}

Result<int> World::add_capsule(const Capsule& c, float mass, const PhysicsMaterial& m) {
  if (!(c.radius > 0.0f) || !std::isfinite(c.radius) || !finite(c.a) || !finite(c.b))
    return make_error("physics world: capsule radius must be finite and > 0, its ends finite");
  const vec3 axis = c.b - c.a;
  const float len = glm::length(axis);
  // Bullet's capsules run along their local y.
  const quat rot = len > 0.0f ? glm::rotation(vec3(0.0f, 1.0f, 0.0f), axis / len) : quat(1, 0, 0, 0);
  return impl_->add(std::make_unique<btCapsuleShape>(c.radius, len), (c.a + c.b) * 0.5f, rot, mass, m);
}

Result<int> World::add_hinge(int a, int b, const vec3& pivot, const mat3& frame, float min_angle, float max_angle) {
  ANIMA_CHECK(impl_->check_pair(a, b));
  if (!(min_angle <= max_angle)) return make_error("physics world: hinge min_angle must not exceed max_angle");
  auto j = std::make_unique<btHingeConstraint>(*impl_->bodies[std::size_t(a)], *impl_->bodies[std::size_t(b)],
                                               impl_->local_frame(a, pivot, frame), impl_->local_frame(b, pivot, frame), true);
  j->setLimit(min_angle, max_angle, 0.9f, 0.6f, 1.0f);
  return impl_->add_joint(std::move(j));
}

Result<int> World::add_cone_twist(int a, int b, const vec3& pivot, const mat3& frame, float swing1, float swing2, float twist) {
  ANIMA_CHECK(impl_->check_pair(a, b));
  if (!(swing1 >= 0.0f && swing2 >= 0.0f && twist >= 0.0f)) return make_error("physics world: cone-twist spans must be >= 0");
  auto j = std::make_unique<btConeTwistConstraint>(*impl_->bodies[std::size_t(a)], *impl_->bodies[std::size_t(b)],
                                                   impl_->local_frame(a, pivot, frame), impl_->local_frame(b, pivot, frame));
  j->setLimit(swing1, swing2, twist, 1.0f, 0.6f, 1.0f);
  return impl_->add_joint(std::move(j));
}

std::size_t World::joint_count() const { return impl_->joints.size(); }

void World::set_hinge_motor(int joint, float angle, float max_impulse) {
  auto* h = dynamic_cast<btHingeConstraint*>(impl_->joints[std::size_t(joint)].get());
  if (!h) return;
  if (!(max_impulse > 0.0f)) {
    h->enableMotor(false);
    return;
  }
  h->enableMotor(true);
  h->setMaxMotorImpulse(max_impulse);
  // The target speed holds through all substeps: reach the angle by the end of the step.
  h->setMotorTarget(angle, impl_->settings.step);
  h->getRigidBodyA().activate(true);
}

void World::set_cone_twist_motor(int joint, const quat& target, float max_impulse) {
  auto* c = dynamic_cast<btConeTwistConstraint*>(impl_->joints[std::size_t(joint)].get());
  if (!c) return;
  if (!(max_impulse > 0.0f)) {
    c->enableMotor(false);
    return;
  }
  c->enableMotor(true);
  c->setMaxMotorImpulseNormalized(max_impulse);
  // Bullet wants frame A's rotation relative to frame B: the inverse of the child-in-parent turn.
  c->setMotorTargetInConstraintSpace(bt(glm::conjugate(glm::normalize(target))));
  c->getRigidBodyA().activate(true);
}

void World::set_transform(int body, const vec3& position, const quat& rotation) {
  btRigidBody& b = *impl_->bodies[std::size_t(body)];
  const btTransform t(bt(glm::normalize(rotation)), bt(position));
  b.setWorldTransform(t);
  b.setInterpolationWorldTransform(t);
  b.getMotionState()->setWorldTransform(t);
  b.activate(true);
  impl_->previous[std::size_t(body)] = Impl::state_of(b);
}

void World::set_damping(int body, float linear, float angular) {
  impl_->bodies[std::size_t(body)]->setDamping(linear, angular);
}

void World::set_sleeping(int body, float linear_speed, float angular_speed) {
  impl_->bodies[std::size_t(body)]->setSleepingThresholds(linear_speed, angular_speed);
}

void World::set_collision_owner(int body, int owner) {
  btRigidBody* b = impl_->bodies[std::size_t(body)].get();
  b->setUserIndex(owner < 0 ? -1 : owner);
  // Re-add so that existing broadphase pairs are filtered again.
  const int group = b->getBroadphaseHandle()->m_collisionFilterGroup, mask = b->getBroadphaseHandle()->m_collisionFilterMask;
  impl_->world.removeRigidBody(b);
  impl_->world.addRigidBody(b, group, mask);
}

void World::set_collision_filter(int body, int group, int mask) {
  btRigidBody* b = impl_->bodies[std::size_t(body)].get();
  impl_->world.removeRigidBody(b);
  impl_->world.addRigidBody(b, group, mask);
}

std::optional<World::SweepHit> World::sweep_capsule(const vec3& center, float radius, float half_height, const vec3& d) const {
  if (!(glm::dot(d, d) > 0.0f)) return std::nullopt;
  btCapsuleShape shape(radius, 2.0f * half_height);
  const btTransform from(btQuaternion::getIdentity(), bt(center)), to(btQuaternion::getIdentity(), bt(center + d));
  btCollisionWorld::ClosestConvexResultCallback hit(bt(center), bt(center + d));
  hit.m_collisionFilterGroup = btBroadphaseProxy::CharacterFilter;
  hit.m_collisionFilterMask = btBroadphaseProxy::StaticFilter;  // the level, not bodies
  impl_->world.convexSweepTest(&shape, from, to, hit);
  if (!hit.hasHit()) return std::nullopt;
  return SweepHit{hit.m_closestHitFraction, glm::normalize(glm3(hit.m_hitNormalWorld)), glm3(hit.m_hitPointWorld)};
}

int World::raycast_body(const vec3& from, const vec3& to, SweepHit* out) const {
  btCollisionWorld::ClosestRayResultCallback hit(bt(from), bt(to));
  impl_->world.rayTest(bt(from), bt(to), hit);
  if (!hit.hasHit()) return -1;
  for (std::size_t i = 0; i < impl_->bodies.size(); ++i)
    if (impl_->bodies[i].get() == hit.m_collisionObject) {
      if (out) *out = SweepHit{hit.m_closestHitFraction, glm::normalize(glm3(hit.m_hitNormalWorld)), glm3(hit.m_hitPointWorld)};
      return static_cast<int>(i);
    }
  return -1;
}

std::optional<World::SweepHit> World::raycast_static(const vec3& from, const vec3& to) const {
  btCollisionWorld::ClosestRayResultCallback hit(bt(from), bt(to));
  hit.m_collisionFilterGroup = btBroadphaseProxy::CharacterFilter;
  hit.m_collisionFilterMask = btBroadphaseProxy::StaticFilter;
  impl_->world.rayTest(bt(from), bt(to), hit);
  if (!hit.hasHit()) return std::nullopt;
  return SweepHit{hit.m_closestHitFraction, glm::normalize(glm3(hit.m_hitNormalWorld)), glm3(hit.m_hitPointWorld)};
}

Status World::step() {
  for (std::size_t i = 0; i < impl_->bodies.size(); ++i) impl_->previous[i] = Impl::state_of(*impl_->bodies[i]);
  // maxSubSteps 0: exactly one Bullet step of the given length, no interpolation inside Bullet.
  const float h = impl_->settings.step / float(impl_->settings.substeps);
  for (int i = 0; i < impl_->settings.substeps; ++i) impl_->world.stepSimulation(h, 0, h);
  for (const auto& b : impl_->bodies) {
    const BodyState s = Impl::state_of(*b);
    if (!finite(s.position) || !finite(s.linear_velocity))
      return make_error("physics world: the simulation diverged (a body's state is not finite)");
  }
  return ok();
}

std::size_t World::body_count() const { return impl_->bodies.size(); }

BodyState World::state(int body) const { return Impl::state_of(*impl_->bodies[std::size_t(body)]); }

BodyState World::interpolated(int body, float alpha) const {
  const BodyState& a = impl_->previous[std::size_t(body)];
  const BodyState b = state(body);
  BodyState r = b;
  r.position = glm::mix(a.position, b.position, alpha);
  r.rotation = glm::slerp(a.rotation, glm::dot(a.rotation, b.rotation) < 0.0f ? -b.rotation : b.rotation, alpha);
  return r;
}

float World::mass(int body) const {
  const float inv = impl_->bodies[std::size_t(body)]->getInvMass();
  return inv > 0.0f ? 1.0f / inv : 0.0f;
}

void World::set_velocity(int body, const vec3& linear, const vec3& angular) {
  btRigidBody& b = *impl_->bodies[std::size_t(body)];
  b.setLinearVelocity(bt(linear));
  b.setAngularVelocity(bt(angular));
  b.activate(true);
}

void World::apply_impulse(int body, const vec3& impulse, const vec3& world_point) {
  btRigidBody& b = *impl_->bodies[std::size_t(body)];
  b.applyImpulse(bt(impulse), bt(world_point) - b.getCenterOfMassPosition());
  b.activate(true);
}

float World::kinetic_energy() const {
  double e = 0.0;
  for (const auto& b : impl_->bodies) {
    if (b->getInvMass() == 0.0f) continue;
    const btVector3 v = b->getLinearVelocity(), w = b->getAngularVelocity();
    const btVector3 iw = b->getInvInertiaTensorWorld().inverse() * w;
    e += 0.5 * double(v.length2()) / double(b->getInvMass()) + 0.5 * double(w.dot(iw));
  }
  return float(e);
}

const WorldSettings& World::settings() const { return impl_->settings; }

}  // namespace anima::physics
