// What the IK solvers share: pose checks, model-space rotations of joints, subtree updates,
// joint limits (swing-twist decomposition).
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "common.h"

namespace anima::ik {

JointLimit JointLimit::hinge(vec3 axis, float min_angle, float max_angle) {
  JointLimit l;
  l.kind = Kind::kHinge;
  l.axis = glm::normalize(axis);
  l.min_angle = min_angle;
  l.max_angle = max_angle;
  return l;
}

JointLimit JointLimit::cone_twist(vec3 axis, float cone, float min_twist, float max_twist) {
  JointLimit l;
  l.kind = Kind::kConeTwist;
  l.axis = glm::normalize(axis);
  l.cone = cone;
  l.min_angle = min_twist;
  l.max_angle = max_twist;
  return l;
}

namespace {

// q's rotation about `axis` (unit): the twist of the swing-twist decomposition q = swing * twist.
quat twist_about(const quat& q, const vec3& axis) {
  const vec3 p = glm::dot(vec3(q.x, q.y, q.z), axis) * axis;
  const quat t(q.w, p.x, p.y, p.z);
  const float len = std::sqrt(t.w * t.w + glm::dot(p, p));
  if (!(len > 1e-12f)) return quat(1.0f, 0.0f, 0.0f, 0.0f);  // a half turn off the axis: no twist
  return t * (1.0f / len);
}

// Signed angle of a rotation about `axis` (unit), in [-pi, pi].
float twist_angle(const quat& twist, const vec3& axis) {
  quat t = twist;
  if (t.w < 0.0f) t = -t;
  return 2.0f * std::atan2(glm::dot(vec3(t.x, t.y, t.z), axis), t.w);
}

// Angle of a rotation, in [0, pi].
float rotation_angle(const quat& q) { return 2.0f * std::acos(std::min(1.0f, std::abs(q.w))); }

quat relative(const JointLimit& limit, const quat& local, const quat& rest) {
  quat rel = glm::normalize(glm::conjugate(limit.has_reference ? limit.reference : rest) * local);
  if (rel.w < 0.0f) rel = -rel;
  return rel;
}

}  // namespace

quat apply_limit(const JointLimit& limit, const quat& local, const quat& rest) {
  if (limit.kind == JointLimit::Kind::kNone) return local;
  const quat ref = limit.has_reference ? limit.reference : rest;
  const quat rel = relative(limit, local, rest);
  const quat twist = twist_about(rel, limit.axis);
  const float angle = std::clamp(twist_angle(twist, limit.axis), limit.min_angle, limit.max_angle);
  const quat twist_c = glm::angleAxis(angle, limit.axis);
  quat rel_c = twist_c;
  if (limit.kind == JointLimit::Kind::kConeTwist) {
    quat swing = glm::normalize(rel * glm::conjugate(twist));
    if (swing.w < 0.0f) swing = -swing;
    const float swing_angle = rotation_angle(swing);
    const vec3 swing_axis(swing.x, swing.y, swing.z);
    if (swing_angle > limit.cone && glm::dot(swing_axis, swing_axis) > 0.0f)
      swing = glm::angleAxis(limit.cone, glm::normalize(swing_axis));
    rel_c = swing * twist_c;
  }
  return glm::normalize(ref * rel_c);
}

float limit_violation(const JointLimit& limit, const quat& local, const quat& rest) {
  if (limit.kind == JointLimit::Kind::kNone) return 0.0f;
  const quat rel = relative(limit, local, rest);
  const quat twist = twist_about(rel, limit.axis);
  const float angle = twist_angle(twist, limit.axis);
  const float twist_excess = std::max({0.0f, angle - limit.max_angle, limit.min_angle - angle});
  const float swing = rotation_angle(glm::normalize(rel * glm::conjugate(twist)));
  if (limit.kind == JointLimit::Kind::kHinge) return std::max(twist_excess, swing);
  return std::max(twist_excess, swing - limit.cone);
}

quat rotation_between(const vec3& a, const vec3& b) {
  const float d = glm::dot(a, b);
  if (d > -0.999999f) {
    // Half-angle form: (1 + d, a x b), normalized.
    const vec3 c = glm::cross(a, b);
    return glm::normalize(quat(1.0f + d, c.x, c.y, c.z));
  }
  // Opposite: a half turn about any axis orthogonal to a.
  vec3 axis = glm::cross(vec3(1.0f, 0.0f, 0.0f), a);
  if (glm::dot(axis, axis) < 1e-6f) axis = glm::cross(vec3(0.0f, 1.0f, 0.0f), a);
  axis = glm::normalize(axis);
  return quat(0.0f, axis.x, axis.y, axis.z);
}

quat rotation_of(const mat4& m) {
  const glm::mat3 r(glm::normalize(vec3(m[0])), glm::normalize(vec3(m[1])), glm::normalize(vec3(m[2])));
  return glm::normalize(glm::quat_cast(r));
}

void update_subtree(Pose& pose, int first) {
  // Parents come before children, so one pass in index order finds the subtree. dirty[] needs no
  // clearing: every entry from `first` on is written before any child reads it.
  const auto parents = pose.skeleton->parents();
  const std::size_t n = parents.size(), f = static_cast<std::size_t>(first);
  std::array<bool, Skeleton::kMaxJoints> dirty;
  dirty[f] = true;
  const int p0 = parents[f];
  detail::model_of(p0 < 0 ? pose.root : pose.model[static_cast<std::size_t>(p0)], pose.local[f], pose.model[f]);
  for (std::size_t j = f + 1; j < n; ++j) {
    const int p = parents[j];
    dirty[j] = p >= first && dirty[static_cast<std::size_t>(p)];
    if (dirty[j]) detail::model_of(pose.model[static_cast<std::size_t>(p)], pose.local[j], pose.model[j]);
  }
}

namespace detail {

Status check_pose(const Pose& pose, const char* solver) {
  if (!pose.skeleton) return make_error(std::string(solver) + ": the pose has no skeleton");
  const std::size_t n = pose.skeleton->joint_count();
  if (pose.local.size() != n || pose.model.size() != n)
    return make_error(std::string(solver) + ": the pose has " + std::to_string(pose.local.size()) + " locals and " +
                      std::to_string(pose.model.size()) + " model transforms for " + std::to_string(n) + " joints");
  return ok();
}

Status check_joint(const Pose& pose, int joint, const char* solver, const char* what) {
  if (joint < 0 || static_cast<std::size_t>(joint) >= pose.skeleton->joint_count())
    return make_error(std::string(solver) + ": " + what + " joint " + std::to_string(joint) + " is not in the skeleton (" +
                      std::to_string(pose.skeleton->joint_count()) + " joints)");
  return ok();
}

bool is_ancestor(const Skeleton& skeleton, int ancestor, int joint) {
  for (int j = skeleton.parent(static_cast<std::size_t>(joint)); j >= 0; j = skeleton.parent(static_cast<std::size_t>(j)))
    if (j == ancestor) return true;
  return false;
}

bool finite(const vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

quat parent_rotation(const Pose& pose, int joint) {
  const int p = pose.skeleton->parent(static_cast<std::size_t>(joint));
  return rotation_of(p < 0 ? pose.root : pose.model[static_cast<std::size_t>(p)]);
}

void update_path(Pose& pose, int from, int to) {
  std::array<int, Skeleton::kMaxJoints> path;
  std::size_t count = 0;
  for (int j = to; j >= 0; j = pose.skeleton->parent(static_cast<std::size_t>(j))) {
    path[count++] = j;
    if (j == from) break;
  }
  for (std::size_t i = count; i-- > 0;) {
    const auto j = static_cast<std::size_t>(path[i]);
    const int p = pose.skeleton->parent(j);
    model_of(p < 0 ? pose.root : pose.model[static_cast<std::size_t>(p)], pose.local[j], pose.model[j]);
  }
}

}  // namespace detail
}  // namespace anima::ik
