#include "anima/skin/wrinkles.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace anima::skin {

float bend_angle_deg(const quat& rest, const quat& current) {
  const quat a = glm::normalize(rest), b = glm::normalize(current);
  const float d = std::min(1.0f, std::abs(glm::dot(a, b)));  // q and -q are the same rotation
  return 2.0f * std::acos(d) * 180.0f / std::numbers::pi_v<float>;
}

Status wrinkle_weights(std::span<const WrinkleDriver> drivers, const SkinnedMesh& mesh, std::span<const float> morph_weights,
                       const Skeleton& skeleton, std::span<const Transform> local_pose, std::span<float, 4> out) {
  if (drivers.size() > kWrinkleRegions)
    return make_error("wrinkle_weights: " + std::to_string(drivers.size()) + " drivers, at most 4 regions");
  std::fill(out.begin(), out.end(), 0.0f);
  for (std::size_t r = 0; r < drivers.size(); ++r) {
    const WrinkleDriver& d = drivers[r];
    const std::string where = "wrinkle region " + std::to_string(r);
    float w = 0.0f;
    if (d.kind == WrinkleDriver::Kind::kMorphTarget) {
      if (morph_weights.size() != mesh.morph_targets.size())
        return make_error(std::to_string(morph_weights.size()) + " morph weights for " +
                              std::to_string(mesh.morph_targets.size()) + " targets", where);
      std::size_t t = 0;
      while (t < mesh.morph_targets.size() && mesh.morph_targets[t].name != d.morph_target) ++t;
      if (t == mesh.morph_targets.size())
        return make_error("mesh '" + mesh.name + "' has no morph target '" + d.morph_target + "'", where);
      w = d.scale * morph_weights[t];
    } else if (d.kind == WrinkleDriver::Kind::kJointBend) {
      if (d.joint < 0 || static_cast<std::size_t>(d.joint) >= skeleton.joint_count())
        return make_error("joint " + std::to_string(d.joint) + " is not in the skeleton", where);
      if (local_pose.size() != skeleton.joint_count())
        return make_error(std::to_string(local_pose.size()) + " local transforms for " +
                              std::to_string(skeleton.joint_count()) + " joints", where);
      const std::size_t j = static_cast<std::size_t>(d.joint);
      const float angle = bend_angle_deg(skeleton.rest_pose()[j].rotation, local_pose[j].rotation);
      const float span = d.full_deg - d.start_deg;
      w = span != 0.0f ? (angle - d.start_deg) / span : (angle >= d.full_deg ? 1.0f : 0.0f);
    }
    out[r] = std::isfinite(w) ? std::clamp(w, 0.0f, 1.0f) : 0.0f;
  }
  return ok();
}

}  // namespace anima::skin
