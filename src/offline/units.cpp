#include "anima/offline/units.h"

#include <cmath>
#include <string>
#include <vector>

namespace anima::offline {

Status scale_units(Asset& asset, float factor) {
  if (!std::isfinite(factor) || !(factor > 0.0f))
    return make_error("the unit factor must be finite and > 0 (it is " + std::to_string(factor) + ")", "offline::scale_units",
                      asset.source);
  if (factor == 1.0f) return ok();
  const Skeleton& sk = asset.skeleton;
  std::vector<Transform> rest(sk.rest_pose().begin(), sk.rest_pose().end());
  for (Transform& t : rest) t.translation *= factor;
  ANIMA_TRY(Skeleton scaled, Skeleton::create(std::vector<std::string>(sk.names().begin(), sk.names().end()),
                                              std::vector<int>(sk.parents().begin(), sk.parents().end()), std::move(rest)));
  asset.skeleton = std::move(scaled);
  for (SkinnedMesh& m : asset.meshes) {
    for (vec3& p : m.positions) p *= factor;
    for (MorphTarget& t : m.morph_targets)
      for (vec3& d : t.position_deltas) d *= factor;
    // inverse(S M S^-1) = S M^-1 S^-1: the linear part stays, the translation scales.
    for (mat4& b : m.inverse_bind) b[3] = vec4(vec3(b[3]) * factor, b[3].w);
  }
  for (Clip& c : asset.clips)
    for (JointTrack& t : c.joints)
      for (vec3& v : t.translation.values) v *= factor;
  asset.unit_m /= factor;
  return ok();
}

Status rotate_asset(Asset& asset, const quat& r_in) {
  const quat r = glm::normalize(r_in);
  if (!std::isfinite(r.w) || !std::isfinite(r.x) || !std::isfinite(r.y) || !std::isfinite(r.z))
    return make_error("the rotation is not finite", "offline::rotate_asset", asset.source);
  const Skeleton& sk = asset.skeleton;
  std::vector<Transform> rest(sk.rest_pose().begin(), sk.rest_pose().end());
  for (std::size_t j = 0; j < rest.size(); ++j)
    if (sk.parent(j) < 0) {
      rest[j].translation = r * rest[j].translation;
      rest[j].rotation = glm::normalize(r * rest[j].rotation);
    }
  ANIMA_TRY(Skeleton turned, Skeleton::create(std::vector<std::string>(sk.names().begin(), sk.names().end()),
                                              std::vector<int>(sk.parents().begin(), sk.parents().end()), std::move(rest)));
  asset.skeleton = std::move(turned);
  const mat4 inv = glm::mat4_cast(glm::conjugate(r));
  for (SkinnedMesh& m : asset.meshes) {
    for (vec3& p : m.positions) p = r * p;
    for (vec3& n : m.normals) n = r * n;
    for (vec4& t : m.tangents) t = vec4(r * vec3(t), t.w);
    for (MorphTarget& t : m.morph_targets) {
      for (vec3& d : t.position_deltas) d = r * d;
      for (vec3& d : t.normal_deltas) d = r * d;
      for (vec3& d : t.tangent_deltas) d = r * d;
    }
    for (mat4& b : m.inverse_bind) b = b * inv;  // skinned = R (model ib) R^-1 (R p)
  }
  for (Clip& c : asset.clips)
    for (std::size_t j = 0; j < c.joints.size() && j < asset.skeleton.joint_count(); ++j) {
      if (asset.skeleton.parent(j) >= 0) continue;
      for (vec3& v : c.joints[j].translation.values) v = r * v;
      const bool cubic = c.joints[j].rotation.interpolation == Interpolation::kCubicSpline;  // tangents: not unit
      for (quat& q : c.joints[j].rotation.values) q = cubic ? r * q : glm::normalize(r * q);
    }
  return ok();
}

}  // namespace anima::offline
