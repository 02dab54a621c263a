#include "anima/procedural/humanoid.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "rig.h"
#include "material.h"

namespace anima::procedural {
namespace detail {

vec3 Rig::arm_dir(float side) const {
  return vec3(side * std::cos(arm_angle_rad), -std::sin(arm_angle_rad), 0.0f);
}

Rig make_rig(float height_m) {
  Rig rig;
  rig.height_m = height_m;
  rig.scale = height_m / 1.8f;
  rig.arm_angle_rad = glm::radians(45.0f);
  const float s = rig.scale;
  auto at = [&](int j, float x, float y, float z) { rig.model[static_cast<std::size_t>(j)] = vec3(x, y, z) * s; };
  // Reference measurements for a 1.8 m adult (anthropometric ratios: hip joint ~0.51 H,
  // knee ~0.285 H, ankle ~0.045 H, shoulder ~0.82 H, top of head = H).
  at(kRoot, 0, 0, 0);
  at(kHips, 0, 0.955f, 0);
  at(kSpine, 0, 1.05f, -0.01f);
  at(kChest, 0, 1.24f, -0.01f);
  at(kNeck, 0, 1.49f, -0.02f);
  at(kHead, 0, 1.60f, -0.005f);
  at(kHeadEnd, 0, 1.80f, -0.005f);
  for (const Limb& l : kLimbs) {
    const float x = l.side;
    at(l.shoulder, 0.025f * x, 1.45f, -0.01f);
    at(l.upper_arm, 0.185f * x, 1.475f, -0.02f);
    const vec3 shoulder = rig.model[static_cast<std::size_t>(l.upper_arm)];
    const vec3 dir = rig.arm_dir(x);
    rig.model[static_cast<std::size_t>(l.lower_arm)] = shoulder + dir * (0.30f * s);
    rig.model[static_cast<std::size_t>(l.hand)] = shoulder + dir * (0.56f * s);
    rig.model[static_cast<std::size_t>(l.fingers)] = shoulder + dir * (0.655f * s);
    // Thumb base: along the hand a little, towards the front.
    rig.model[static_cast<std::size_t>(l.thumb)] = shoulder + dir * (0.585f * s) + vec3(0, 0, 0.025f * s);
    at(l.upper_leg, 0.095f * x, 0.918f, 0);
    at(l.lower_leg, 0.095f * x, 0.508f, 0);
    at(l.foot, 0.095f * x, 0.08f, 0);
    at(l.toe, 0.095f * x, 0.022f, 0.135f);
  }
  rig.heel_offset = vec3(0, -0.08f, -0.06f) * s;
  rig.thigh_m = (0.918f - 0.508f) * s;
  rig.shin_m = (0.508f - 0.08f) * s;
  return rig;
}

}  // namespace detail

Status validate(const HumanoidOptions& options) {
  if (!std::isfinite(options.height_m) || options.height_m < 0.3f || options.height_m > 5.0f)
    return make_error("height_m is " + std::to_string(options.height_m) + ", expected a value in [0.3, 5] metres",
                      "HumanoidOptions::height_m");
  if (options.mesh_detail < 1 || options.mesh_detail > 3)
    return make_error("mesh_detail is " + std::to_string(options.mesh_detail) + ", expected 1, 2 or 3",
                      "HumanoidOptions::mesh_detail");
  return ok();
}

namespace {
float clamped_height(const HumanoidOptions& options) {
  return std::isfinite(options.height_m) ? std::clamp(options.height_m, 0.3f, 5.0f) : 1.8f;
}
}  // namespace

Skeleton make_humanoid_skeleton(const HumanoidOptions& options) {
  using namespace detail;
  const Rig rig = make_rig(clamped_height(options));
  std::vector<std::string> names(kJointNames.begin(), kJointNames.end());
  std::vector<int> parents(kJointParents.begin(), kJointParents.end());
  std::vector<Transform> rest(kJointCount);
  for (int j = 0; j < kJointCount; ++j) {
    const auto ju = static_cast<std::size_t>(j);
    const int p = kJointParents[ju];
    rest[ju].translation = p < 0 ? rig.model[ju] : rig.model[ju] - rig.model[static_cast<std::size_t>(p)];
  }
  // The layout is fixed and valid by construction (parents precede children, names unique).
  return Skeleton::create(std::move(names), std::move(parents), std::move(rest)).value();
}

Result<Asset> make_humanoid(const HumanoidOptions& options) {
  ANIMA_CHECK(validate(options));
  Asset asset;
  asset.source = "procedural humanoid";
  asset.skeleton = make_humanoid_skeleton(options);
  ANIMA_TRY(SkinnedMesh mesh, make_humanoid_mesh(options));
  asset.meshes.push_back(std::move(mesh));

  asset.materials.push_back(detail::plain_material("skin", vec3(0.86f, 0.64f, 0.52f), 0.6f));
  asset.materials.push_back(detail::plain_material("shirt", vec3(0.20f, 0.42f, 0.70f), 0.8f));
  asset.materials.push_back(detail::plain_material("trousers", vec3(0.22f, 0.22f, 0.27f), 0.85f));
  asset.materials.push_back(detail::plain_material("shoes", vec3(0.35f, 0.22f, 0.14f), 0.5f));
  ANIMA_TRY(LocomotionCycle walk, make_locomotion_cycle(Gait::kWalk, options));
  ANIMA_TRY(LocomotionCycle run, make_locomotion_cycle(Gait::kRun, options));
  asset.clips.push_back(std::move(walk.clip));
  asset.clips.push_back(std::move(run.clip));
  ANIMA_CHECK(asset.validate());
  return asset;
}

}  // namespace anima::procedural
