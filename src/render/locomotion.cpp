#include "anima/render/locomotion.h"

#include <algorithm>
#include <cmath>

namespace anima::render {

LocomotionMixer::LocomotionMixer(const Skeleton& skeleton, const Clip& a, const Clip& b, int root_joint)
    : skeleton_(&skeleton), a_(&a), b_(&b), root_(root_joint),
      pose_a_(skeleton.joint_count()), pose_b_(skeleton.joint_count()) {}

Result<LocomotionMixer> LocomotionMixer::create(const Skeleton& skeleton, const Clip& a, const Clip& b, int root_joint) {
  if (root_joint < 0 || static_cast<std::size_t>(root_joint) >= skeleton.joint_count())
    return make_error("root joint " + std::to_string(root_joint) + " is out of range (" +
                      std::to_string(skeleton.joint_count()) + " joints)");
  for (const Clip* c : {&a, &b}) {
    if (auto s = c->validate(skeleton); !s) return s.error();
    if (!(c->duration_s > 0.0f) || !std::isfinite(c->duration_s))
      return make_error("a looping clip needs a positive duration, it has " + std::to_string(c->duration_s),
                        "clip '" + c->name + "'");
  }
  LocomotionMixer mixer(skeleton, a, b, root_joint);
  const vec3 start = mixer.root_at(a, 0.0f);
  mixer.root_offset_ = vec3(start.x, 0.0f, start.z);
  return mixer;
}

vec3 LocomotionMixer::root_at(const Clip& clip, float phase) const {
  const Keyframes<vec3>& keys = clip.joints[static_cast<std::size_t>(root_)].translation;
  if (keys.empty()) return skeleton_->rest_pose()[static_cast<std::size_t>(root_)].translation;
  return clip::sample(keys, std::clamp(phase, 0.0f, 1.0f) * clip.duration_s);
}

void LocomotionMixer::advance(float dt_s, float weight_b) {
  weight_ = std::isfinite(weight_b) ? std::clamp(weight_b, 0.0f, 1.0f) : 0.0f;
  if (!(dt_s > 0.0f) || !std::isfinite(dt_s)) return;
  const float cycle_s = a_->duration_s + (b_->duration_s - a_->duration_s) * weight_;
  const float p0 = phase_;
  const float p1 = p0 + dt_s / cycle_s;
  const float loops = std::floor(p1);
  const float p1_wrapped = p1 - loops;
  // Root position as a function of unwrapped phase p: floor(p) full-cycle displacements plus the
  // position within the cycle. The step is that function's difference, per clip, then blended.
  auto displacement = [&](const Clip& c) {
    const vec3 cycle = root_at(c, 1.0f) - root_at(c, 0.0f);
    return cycle * loops + root_at(c, p1_wrapped) - root_at(c, p0);
  };
  const vec3 step = glm::mix(displacement(*a_), displacement(*b_), weight_);
  root_offset_ += vec3(step.x, 0.0f, step.z);
  phase_ = std::clamp(p1_wrapped, 0.0f, std::nextafter(1.0f, 0.0f));
}

Status LocomotionMixer::pose(std::span<Transform> out_local) {
  if (out_local.size() != skeleton_->joint_count())
    return make_error("LocomotionMixer::pose: output has " + std::to_string(out_local.size()) + " transforms for " +
                      std::to_string(skeleton_->joint_count()) + " joints");
  ANIMA_CHECK(clip::sample(*a_, *skeleton_, phase_ * a_->duration_s, pose_a_));
  ANIMA_CHECK(clip::sample(*b_, *skeleton_, phase_ * b_->duration_s, pose_b_));
  const float w = weight_;
  for (std::size_t j = 0; j < out_local.size(); ++j) {
    out_local[j].translation = glm::mix(pose_a_[j].translation, pose_b_[j].translation, w);
    out_local[j].rotation = nlerp_shortest(pose_a_[j].rotation, pose_b_[j].rotation, w);
    out_local[j].scale = glm::mix(pose_a_[j].scale, pose_b_[j].scale, w);
  }
  Transform& root = out_local[static_cast<std::size_t>(root_)];
  root.translation.x = root_offset_.x;
  root.translation.z = root_offset_.z;
  return ok();
}

}  // namespace anima::render
