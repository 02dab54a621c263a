// Ragdolls: description bodies and joints into a World; poses in and out (see ragdoll.h).
#include "anima/physics_bullet/ragdoll.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace anima::physics {

namespace {

// Rotation of q about `axis` (unit) in the swing-twist split q = swing * twist: (twist angle,
// swing angle), both in [0, pi] for the swing and [-pi, pi] for the twist.
std::pair<float, float> twist_and_swing(quat q, const vec3& axis) {
  if (q.w < 0.0f) q = -q;
  const vec3 v(q.x, q.y, q.z);
  const vec3 p = axis * glm::dot(v, axis);
  quat twist(q.w, p.x, p.y, p.z);
  const float len = glm::length(twist);
  twist = len > 1e-9f ? twist * (1.0f / len) : quat(1.0f, 0.0f, 0.0f, 0.0f);
  const float twist_angle = 2.0f * std::atan2(glm::dot(vec3(twist.x, twist.y, twist.z), axis), twist.w);
  quat swing = q * glm::conjugate(twist);
  const float swing_angle = 2.0f * std::acos(std::min(1.0f, std::abs(swing.w)));
  return {twist_angle, swing_angle};
}

quat rotation_of(const mat4& m) { return glm::normalize(glm::quat_cast(mat3(glm::normalize(vec3(m[0])), glm::normalize(vec3(m[1])), glm::normalize(vec3(m[2]))))); }

mat4 rigid(const vec3& position, const quat& rotation) {
  mat4 m = glm::mat4_cast(rotation);
  m[3] = vec4(position, 1.0f);
  return m;
}

}  // namespace

Result<Ragdoll> Ragdoll::create(World& world, const Skeleton& skeleton, const RagdollDesc& desc, std::span<const mat4> model,
                                const PhysicsMaterial& material) {
  const std::size_t n = skeleton.joint_count();
  if (desc.body_of_joint.size() != n) return make_error("ragdoll: the description was built for another skeleton");
  if (!model.empty() && model.size() != n)
    return make_error("ragdoll: " + std::to_string(model.size()) + " model matrices for " + std::to_string(n) + " joints");
  Ragdoll r(world, skeleton, desc);
  std::vector<mat4> rest(n);
  ANIMA_CHECK(skeleton::local_to_model(skeleton, skeleton.rest_pose(), rest));
  // Bodies at the rest placement, then each one's frame relative to its joint.
  for (const RagdollBody& b : desc.bodies) {
    Result<int> id = b.shape == BodyShape::kCapsule ? world.add_capsule(b.capsule(), b.mass, material) : world.add_box(b.box, b.mass, material);
    if (!id) return make_error("ragdoll: body '" + std::string(body_part_name(b.part)) + "': " + id.error().what);
    // Its own bodies overlap at the joints: they must not collide with each other (other
    // ragdolls and the level they do collide with). The owner is the pelvis body's index.
    world.set_collision_owner(*id, r.bodies_.empty() ? *id : r.bodies_.front());
    // Bullet's ragdoll settings: a little air drag, strong angular damping against the jitter of
    // light bodies on heavy ones, and sleep once slow.
    world.set_damping(*id, 0.05f, 0.85f);
    world.set_sleeping(*id, 1.6f, 2.5f);
    const BodyState s = world.state(*id);
    r.bodies_.push_back(*id);
    r.rest_rotation_.push_back(s.rotation);
    r.joint_to_body_.push_back(glm::inverse(rest[std::size_t(b.joint)]) * rigid(s.position, s.rotation));
  }
  for (const RagdollJoint& j : desc.joints) {
    const int a = r.bodies_[std::size_t(j.parent)], b = r.bodies_[std::size_t(j.child)];
    Result<int> id = j.type == RagdollJointType::kHinge ? world.add_hinge(a, b, j.pivot, j.frame, j.min_angle, j.max_angle)
                                                         : world.add_cone_twist(a, b, j.pivot, j.frame, j.swing1, j.swing2, j.twist);
    if (!id) return make_error("ragdoll: joint to '" + std::string(body_part_name(desc.bodies[std::size_t(j.child)].part)) + "': " + id.error().what);
    r.world_joints_.push_back(*id);
    const quat frame = glm::normalize(glm::quat_cast(j.frame));
    const quat qa = world.state(a).rotation, qb = world.state(b).rotation;
    r.joints_.push_back({j, glm::conjugate(qa) * frame, glm::conjugate(qb) * frame});
  }
  r.rest_pelvis_ = vec3(rest[std::size_t(desc.bodies[0].joint)][3]);
  if (!model.empty()) ANIMA_CHECK(r.set_pose(model));
  return r;
}

Status Ragdoll::set_pose(std::span<const mat4> model, std::span<const mat4> previous, float dt) {
  const std::size_t n = skeleton_->joint_count();
  if (model.size() != n || (!previous.empty() && previous.size() != n))
    return make_error("ragdoll: poses need " + std::to_string(n) + " model matrices");
  const bool moving = !previous.empty() && dt > 0.0f;
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const auto j = std::size_t(desc_.bodies[i].joint);
    const mat4 t = body_transform(i, model[j]);
    const vec3 p(t[3]);
    const quat q = rotation_of(t);
    world_->set_transform(bodies_[i], p, q);
    vec3 v(0.0f), w(0.0f);
    if (moving) {
      const mat4 t0 = body_transform(i, previous[j]);
      v = (p - vec3(t0[3])) / dt;
      quat d = q * glm::conjugate(rotation_of(t0));
      if (d.w < 0.0f) d = -d;
      const float angle = 2.0f * std::acos(std::min(1.0f, d.w));
      const vec3 axis(d.x, d.y, d.z);
      if (glm::length(axis) > 1e-9f) w = glm::normalize(axis) * (angle / dt);
    }
    world_->set_velocity(bodies_[i], v, w);
  }
  return ok();
}

Status Ragdoll::write_pose(std::span<const Transform> local, std::span<mat4> model) const {
  const std::size_t n = skeleton_->joint_count();
  if (local.size() != n || model.size() != n) return make_error("ragdoll: write_pose needs " + std::to_string(n) + " locals and model matrices");
  // Joints with bodies from their bodies; the pelvis's ancestors back from it; the rest forward
  // from their parents. Parents come before children, so one pass after the first two does it.
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const BodyState s = world_->state(bodies_[i]);
    model[std::size_t(desc_.bodies[i].joint)] = rigid(s.position, s.rotation) * glm::inverse(joint_to_body_[i]);
  }
  const int pelvis = desc_.bodies[0].joint;
  for (int c = pelvis, a = skeleton_->parent(std::size_t(pelvis)); a >= 0; c = a, a = skeleton_->parent(std::size_t(a)))
    model[std::size_t(a)] = model[std::size_t(c)] * glm::inverse(local[std::size_t(c)].to_matrix());
  for (std::size_t j = 0; j < n; ++j) {
    const int p = skeleton_->parent(j);
    if (p < 0 || desc_.parts.part_of(int(j)) != BodyPart::kCount) continue;
    // Ancestors of the pelvis are done already.
    bool ancestor = false;
    for (int a = skeleton_->parent(std::size_t(pelvis)); a >= 0 && !ancestor; a = skeleton_->parent(std::size_t(a))) ancestor = a == int(j);
    if (ancestor) continue;
    model[j] = model[std::size_t(p)] * local[j].to_matrix();
  }
  return ok();
}

quat Ragdoll::relative(std::size_t i, const quat& parent_rotation, const quat& child_rotation) const {
  const Joint& j = joints_[i];
  return glm::conjugate(parent_rotation * j.frame_in_parent) * (child_rotation * j.frame_in_child);
}

quat Ragdoll::pose_rotation(std::size_t body, std::span<const mat4> model) const {
  return rotation_of(body_transform(body, model[std::size_t(desc_.bodies[body].joint)]));
}

Status Ragdoll::drive(std::span<const mat4> target, std::span<const float> strength) {
  const std::size_t n = skeleton_->joint_count();
  if (target.size() != n) return make_error("ragdoll: drive needs " + std::to_string(n) + " model matrices");
  if (!strength.empty() && strength.size() != bodies_.size())
    return make_error("ragdoll: " + std::to_string(strength.size()) + " strengths for " + std::to_string(bodies_.size()) + " bodies");
  for (std::size_t i = 0; i < joints_.size(); ++i) {
    const Joint& j = joints_[i];
    const float s = strength.empty() ? 10.0f : strength[std::size_t(j.desc.child)];
    const quat rel = relative(i, pose_rotation(std::size_t(j.desc.parent), target), pose_rotation(std::size_t(j.desc.child), target));
    if (j.desc.type == RagdollJointType::kHinge) {
      // The hinge's impulse is absolute: the child's inertia about the hinge (a rod about its
      // end, m L^2 / 3) times the allowed change of angular speed.
      const RagdollBody& b = desc_.bodies[std::size_t(j.desc.child)];
      const float len = 2.0f * b.box.half_extents.x;
      const float angle = twist_and_swing(rel, vec3(0.0f, 0.0f, 1.0f)).first;
      world_->set_hinge_motor(world_joints_[i], std::clamp(angle, j.desc.min_angle, j.desc.max_angle), s * b.mass * len * len / 3.0f);
    } else {
      world_->set_cone_twist_motor(world_joints_[i], rel, s);
    }
  }
  return ok();
}

float Ragdoll::tracking_error(std::size_t i, std::span<const mat4> target) const {
  if (i >= joints_.size() || target.size() != skeleton_->joint_count()) return 0.0f;
  const Joint& j = joints_[i];
  const quat now = relative(i, world_->state(bodies_[std::size_t(j.desc.parent)]).rotation, world_->state(bodies_[std::size_t(j.desc.child)]).rotation);
  const quat want = relative(i, pose_rotation(std::size_t(j.desc.parent), target), pose_rotation(std::size_t(j.desc.child), target));
  return 2.0f * std::acos(std::min(1.0f, std::abs(glm::dot(now, want))));
}

float Ragdoll::tracking_error(std::span<const mat4> target) const {
  if (joints_.empty()) return 0.0f;
  double sum = 0.0;
  for (std::size_t i = 0; i < joints_.size(); ++i) sum += tracking_error(i, target);
  return float(sum / double(joints_.size()));
}

Facing Ragdoll::facing() const {
  std::size_t chest = 0;
  for (std::size_t i = 0; i < desc_.bodies.size(); ++i)
    if (desc_.bodies[i].part == BodyPart::kChest) chest = i;
  const quat turn = world_->state(bodies_[chest]).rotation * glm::conjugate(rest_rotation_[chest]);
  return glm::dot(turn * desc_.parts.forward, desc_.parts.up) >= 0.0f ? Facing::kUp : Facing::kDown;
}

mat4 Ragdoll::get_up_root(float ground_height) const {
  // Heading, on the ground: from the pelvis toward the head when face down (a character pushes
  // up and rises facing the way its head lies), toward the feet when face up (it sits up and
  // rises facing the way its feet lie).
  std::size_t head = 0;
  for (std::size_t i = 0; i < desc_.bodies.size(); ++i)
    if (desc_.bodies[i].part == BodyPart::kHead) head = i;
  const vec3 pelvis = world_->state(bodies_[0]).position, top = world_->state(bodies_[head]).position;
  const vec3 up = desc_.parts.up;
  vec3 heading = (top - pelvis) - up * glm::dot(top - pelvis, up);
  if (glm::length(heading) < 1e-4f) heading = desc_.parts.forward;
  heading = glm::normalize(heading);
  if (facing() == Facing::kUp) heading = -heading;
  // Turn the rest pose's forward onto the heading about up.
  const vec3 f = desc_.parts.forward;
  const float angle = std::atan2(glm::dot(glm::cross(f, heading), up), glm::dot(f, heading));
  mat4 root = glm::mat4_cast(glm::angleAxis(angle, up));
  // Pelvis over the ragdoll's pelvis: the rest pelvis's horizontal offset, turned, subtracted.
  const vec3 rest_pelvis = vec3(root * vec4(rest_pelvis_, 1.0f));
  vec3 at = pelvis - (rest_pelvis - up * glm::dot(rest_pelvis, up));
  at = at - up * glm::dot(at, up) + up * ground_height;
  root[3] = vec4(at, 1.0f);
  return root;
}

float Ragdoll::limit_violation(std::size_t i) const {
  const Joint& j = joints_[i];
  const quat rel = relative(i, world_->state(bodies_[std::size_t(j.desc.parent)]).rotation, world_->state(bodies_[std::size_t(j.desc.child)]).rotation);
  if (j.desc.type == RagdollJointType::kHinge) {
    const auto [angle, off_axis] = twist_and_swing(rel, vec3(0.0f, 0.0f, 1.0f));
    return std::max({0.0f, angle - j.desc.max_angle, j.desc.min_angle - angle, off_axis});
  }
  const auto [twist, swing] = twist_and_swing(rel, vec3(1.0f, 0.0f, 0.0f));
  return std::max({0.0f, std::abs(twist) - j.desc.twist, swing - std::max(j.desc.swing1, j.desc.swing2)});
}

}  // namespace anima::physics
