#pragma once
// Internal helpers of the IK solvers.
#include <array>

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
// Turns the joint by the model-space rotation `delta` about its own origin: changes its local
// rotation only (the model transforms are updated by update_path / update_subtree).
void rotate_joint(Pose& pose, int joint, const quat& delta);
// The same with the parent's model rotation known.
inline void rotate_joint(Pose& pose, int joint, const quat& delta, const quat& parent) {
  Transform& l = pose.local[static_cast<std::size_t>(joint)];
  l.rotation = glm::normalize(glm::conjugate(parent) * delta * parent * l.rotation);
}
// Recomputes the model transforms on the path from `from` down to its descendant `to`.
void update_path(Pose& pose, int from, int to);

inline quat scaled_rotation(const quat& q, float t) {
  return t >= 1.0f ? q : glm::slerp(quat(1.0f, 0.0f, 0.0f, 0.0f), q.w < 0.0f ? -q : q, t);
}

}  // namespace anima::ik::detail
