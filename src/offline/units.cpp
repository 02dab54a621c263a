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

}  // namespace anima::offline
