#include "anima/mixer/pose_ops.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace anima::mixer {
namespace {

Status check_size(std::size_t got, std::size_t want, const char* job, const char* what) {
  if (got != want)
    return make_error(std::string(job) + ": " + what + " has " + std::to_string(got) + " elements, expected " +
                      std::to_string(want));
  return ok();
}

Status check_mask(std::span<const float> mask, std::size_t n, const char* job) {
  if (!mask.empty()) ANIMA_CHECK(check_size(mask.size(), n, job, "the joint mask"));
  return ok();
}

float mask_at(std::span<const float> mask, std::size_t j) { return mask.empty() ? 1.0f : mask[j]; }

}  // namespace

Status blend(std::span<const BlendInput> inputs, std::span<const Transform> fill, std::span<Transform> out) {
  const std::size_t n = out.size();
  ANIMA_CHECK(check_size(fill.size(), n, "mixer::blend", "the fill pose"));
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    ANIMA_CHECK(check_size(inputs[i].pose.size(), n, "mixer::blend", "an input pose"));
    ANIMA_CHECK(check_mask(inputs[i].joint_weights, n, "mixer::blend"));
    if (!std::isfinite(inputs[i].weight))
      return make_error("mixer::blend: input " + std::to_string(i) + " has a non-finite weight");
  }
  // Joint-major so that no accumulator storage is needed and out may alias fill.
  for (std::size_t j = 0; j < n; ++j) {
    float total = 0.0f;
    vec3 t(0.0f), s(0.0f);
    quat q(0.0f, 0.0f, 0.0f, 0.0f);
    const quat* first = nullptr;
    const Transform* only = nullptr;
    int contributors = 0;
    for (const BlendInput& in : inputs) {
      const float w = std::max(0.0f, in.weight * mask_at(in.joint_weights, j));
      if (!(w > 0.0f)) continue;
      const Transform& p = in.pose[j];
      ++contributors;
      only = &p;
      if (!first) first = &p.rotation;
      const float sign = glm::dot(*first, p.rotation) < 0.0f ? -1.0f : 1.0f;
      total += w;
      t += w * p.translation;
      s += w * p.scale;
      q = q + (w * sign) * p.rotation;
    }
    if (total <= 0.0f) {
      out[j] = fill[j];
      continue;
    }
    if (contributors == 1 && total >= 1.0f) {
      out[j] = *only;  // a lone full-weight input passes through exactly (and cheaply)
      continue;
    }
    if (total < 1.0f) {
      const float w = 1.0f - total;
      const Transform& f = fill[j];
      const float sign = glm::dot(*first, f.rotation) < 0.0f ? -1.0f : 1.0f;
      t += w * f.translation;
      s += w * f.scale;
      q = q + (w * sign) * f.rotation;
      total = 1.0f;
    }
    const float inv = 1.0f / total;
    Transform r;
    r.translation = t * inv;
    r.scale = s * inv;
    const float len2 = glm::dot(q, q);
    // Opposite rotations of equal weight cancel: keep the first one rather than divide by 0.
    r.rotation = len2 > 1e-20f ? q * (1.0f / std::sqrt(len2)) : *first;
    out[j] = r;
  }
  return ok();
}

Status blend_layer(std::span<const Transform> base, std::span<const Transform> layer, float weight,
                   std::span<const float> mask, std::span<Transform> out) {
  const std::size_t n = out.size();
  ANIMA_CHECK(check_size(base.size(), n, "mixer::blend_layer", "the base pose"));
  ANIMA_CHECK(check_size(layer.size(), n, "mixer::blend_layer", "the layer pose"));
  ANIMA_CHECK(check_mask(mask, n, "mixer::blend_layer"));
  if (!std::isfinite(weight)) return make_error("mixer::blend_layer: the weight is not finite");
  for (std::size_t j = 0; j < n; ++j) {
    const float w = std::clamp(weight * mask_at(mask, j), 0.0f, 1.0f);
    if (!(w > 0.0f)) {
      out[j] = base[j];  // exact copy: masked-out joints stay bit-identical
    } else if (w >= 1.0f) {
      out[j] = layer[j];
    } else {
      Transform r;
      r.translation = glm::mix(base[j].translation, layer[j].translation, w);
      r.scale = glm::mix(base[j].scale, layer[j].scale, w);
      r.rotation = nlerp_shortest(base[j].rotation, layer[j].rotation, w);
      out[j] = r;
    }
  }
  return ok();
}

Status additive_delta(std::span<const Transform> pose, std::span<const Transform> reference,
                      std::span<Transform> out_delta) {
  const std::size_t n = out_delta.size();
  ANIMA_CHECK(check_size(pose.size(), n, "mixer::additive_delta", "the pose"));
  ANIMA_CHECK(check_size(reference.size(), n, "mixer::additive_delta", "the reference pose"));
  for (std::size_t j = 0; j < n; ++j) {
    const Transform& p = pose[j];
    const Transform& r = reference[j];
    Transform d;
    d.translation = p.translation - r.translation;
    d.rotation = glm::normalize(glm::conjugate(r.rotation) * p.rotation);
    if (d.rotation.w < 0.0f) d.rotation = -d.rotation;  // shortest arc when weighted later
    for (int c = 0; c < 3; ++c) d.scale[c] = r.scale[c] != 0.0f ? p.scale[c] / r.scale[c] : 1.0f;
    out_delta[j] = d;
  }
  return ok();
}

Status apply_additive(std::span<const Transform> base, std::span<const Transform> delta, float weight,
                      std::span<const float> mask, std::span<Transform> out) {
  const std::size_t n = out.size();
  ANIMA_CHECK(check_size(base.size(), n, "mixer::apply_additive", "the base pose"));
  ANIMA_CHECK(check_size(delta.size(), n, "mixer::apply_additive", "the delta"));
  ANIMA_CHECK(check_mask(mask, n, "mixer::apply_additive"));
  if (!std::isfinite(weight)) return make_error("mixer::apply_additive: the weight is not finite");
  const quat identity(1.0f, 0.0f, 0.0f, 0.0f);
  for (std::size_t j = 0; j < n; ++j) {
    const float w = std::max(0.0f, weight * mask_at(mask, j));
    if (!(w > 0.0f)) {
      out[j] = base[j];
      continue;
    }
    const Transform& d = delta[j];
    quat r = identity;
    float rem = w;
    for (; rem >= 1.0f; rem -= 1.0f) r = r * d.rotation;
    if (rem > 0.0f) r = r * nlerp_shortest(identity, d.rotation, rem);
    Transform o;
    o.translation = base[j].translation + w * d.translation;
    o.rotation = glm::normalize(base[j].rotation * r);
    o.scale = base[j].scale * glm::mix(vec3(1.0f), d.scale, w);
    out[j] = o;
  }
  return ok();
}

Result<std::vector<float>> joint_subtree_mask(const Skeleton& skeleton, std::string_view joint, float inside,
                                              float outside) {
  const int root = skeleton.find(joint);
  if (root < 0) return make_error("no joint named '" + std::string(joint) + "'", "joint_subtree_mask");
  if (!std::isfinite(inside) || !std::isfinite(outside) || inside < 0.0f || outside < 0.0f)
    return make_error("mask weights must be finite and non-negative", "joint_subtree_mask");
  std::vector<float> mask(skeleton.joint_count(), outside);
  std::vector<char> in(skeleton.joint_count(), 0);
  // Parents come before children, so one forward pass marks the whole subtree.
  for (std::size_t j = static_cast<std::size_t>(root); j < skeleton.joint_count(); ++j) {
    const int p = skeleton.parent(j);
    if (static_cast<int>(j) == root || (p >= 0 && in[static_cast<std::size_t>(p)])) {
      in[j] = 1;
      mask[j] = inside;
    }
  }
  return mask;
}

float yaw_of(const quat& q) {
  float a = 2.0f * std::atan2(q.y, q.w);
  if (a > std::numbers::pi_v<float>) a -= 2.0f * std::numbers::pi_v<float>;
  if (a <= -std::numbers::pi_v<float>) a += 2.0f * std::numbers::pi_v<float>;
  return a;
}

quat remove_yaw(const quat& q) {
  // Projecting q onto the y axis gives the twist for q = twist * swing.
  const float len = std::sqrt(q.w * q.w + q.y * q.y);
  if (len < 1e-12f) return q;  // a pure 180-degree swing: no defined twist
  const quat twist(q.w / len, 0.0f, q.y / len, 0.0f);
  return glm::normalize(glm::conjugate(twist) * q);
}

}  // namespace anima::mixer
