#pragma once
// Internal helpers of the IK solvers.
#include <array>
#include <cmath>

#include "anima/ik/ik.h"

namespace anima::ik::detail {

Status check_pose(const Pose& pose, const char* solver);
Status check_joint(const Pose& pose, int joint, const char* solver, const char* what);
// Whether `ancestor` is a proper ancestor of `joint`.
bool is_ancestor(const Skeleton& skeleton, int ancestor, int joint);
bool finite(const vec3& v);

inline vec3 position(const Pose& pose, int joint) { return vec3(pose.model[static_cast<std::size_t>(joint)][3]); }
// Rotation part of the joint's parent's model transform (the root transform for roots).
quat parent_rotation(const Pose& pose, int joint);
inline const mat4& parent_model(const Pose& pose, int joint) {
  const int p = pose.skeleton->parent(static_cast<std::size_t>(joint));
  return p < 0 ? pose.root : pose.model[static_cast<std::size_t>(p)];
}
// R^T v for R the rotation of model matrix m (its columns normalized): v from model space into
// m's frame. No matrix-to-quaternion conversion: three independent roots.
[[gnu::always_inline]] inline vec3 into_frame(const mat4& m, const vec3& v) {
  const vec3 c0(m[0]), c1(m[1]), c2(m[2]);
  return vec3(glm::dot(c0, v) / std::sqrt(glm::dot(c0, c0)), glm::dot(c1, v) / std::sqrt(glm::dot(c1, c1)),
              glm::dot(c2, v) / std::sqrt(glm::dot(c2, c2)));
}
// R v for the same R: v from m's frame into model space.
inline vec3 out_of_frame(const mat4& m, const vec3& v) {
  const vec3 c0(m[0]), c1(m[1]), c2(m[2]);
  return c0 * (v.x / std::sqrt(glm::dot(c0, c0))) + c1 * (v.y / std::sqrt(glm::dot(c1, c1))) +
         c2 * (v.z / std::sqrt(glm::dot(c2, c2)));
}
// v rotated by the rotation q stands for, q of any nonzero length: q v q* / |q|^2 (a division
// where normalizing q would take a root and a division).
[[gnu::always_inline]] inline vec3 rotate(const quat& q, const vec3& v) {
  const vec3 u(q.x, q.y, q.z);
  const vec3 uv = glm::cross(u, v), uuv = glm::cross(u, uv);
  return v + (q.w * uv + uuv) * (2.0f / glm::dot(q, q));
}
// Turns the joint by the model-space rotation `delta` about its own origin: changes its local
// rotation only (the model transforms are updated by update_path / update_subtree). In the
// parent's frame the turn is (w, R^T v): conj(P) (w, v) P without forming P. `delta` may have
// any nonzero length (the new local rotation is normalized).
[[gnu::always_inline]] inline void rotate_joint(Pose& pose, int joint, const quat& delta) {
  const vec3 v = into_frame(parent_model(pose, joint), vec3(delta.x, delta.y, delta.z));
  Transform& l = pose.local[static_cast<std::size_t>(joint)];
  l.rotation = glm::normalize(quat(delta.w, v.x, v.y, v.z) * l.rotation);
}
// model = parent * TRS(local), for affine parents (the bottom row 0 0 0 1): the local matrix is
// never formed, and the columns of a zero-translation matrix skip the parent's last column.
inline void model_of(const mat4& parent, const Transform& l, mat4& out) {
  const quat& q = l.rotation;
  const float xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z, xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z;
  const float wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
  const vec3 r0 = vec3(1.0f - 2.0f * (yy + zz), 2.0f * (xy + wz), 2.0f * (xz - wy)) * l.scale.x;
  const vec3 r1 = vec3(2.0f * (xy - wz), 1.0f - 2.0f * (xx + zz), 2.0f * (yz + wx)) * l.scale.y;
  const vec3 r2 = vec3(2.0f * (xz + wy), 2.0f * (yz - wx), 1.0f - 2.0f * (xx + yy)) * l.scale.z;
  const vec3& t = l.translation;
  const vec4 p0 = parent[0], p1 = parent[1], p2 = parent[2], p3 = parent[3];
  out[0] = p0 * r0.x + p1 * r0.y + p2 * r0.z;
  out[1] = p0 * r1.x + p1 * r1.y + p2 * r1.z;
  out[2] = p0 * r2.x + p1 * r2.y + p2 * r2.z;
  out[3] = p0 * t.x + p1 * t.y + p2 * t.z + p3;
}
// Recomputes the model transforms on the path from `from` down to its descendant `to`.
void update_path(Pose& pose, int from, int to);

[[gnu::always_inline]] inline quat scaled_rotation(const quat& q, float t) {
  return t >= 1.0f ? q : glm::slerp(quat(1.0f, 0.0f, 0.0f, 0.0f), q.w < 0.0f ? -q : q, t);
}

}  // namespace anima::ik::detail
