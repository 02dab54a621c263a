#include "anima/clip/clip.h"

#include <algorithm>
#include <cmath>

namespace anima {

const char* to_string(Interpolation i) {
  switch (i) {
    case Interpolation::kStep: return "STEP";
    case Interpolation::kLinear: return "LINEAR";
    case Interpolation::kCubicSpline: return "CUBICSPLINE";
  }
  return "?";
}

std::size_t Clip::key_count() const {
  std::size_t n = 0;
  for (const auto& j : joints) n += j.translation.key_count() + j.rotation.key_count() + j.scale.key_count();
  for (const auto& m : morph_weights) n += m.times.size();
  return n;
}

namespace {

Status validate_times(const std::vector<float>& times, float duration, const std::string& where) {
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (!std::isfinite(times[k]) || times[k] < 0.0f)
      return make_error("key " + std::to_string(k) + " has an invalid time", where);
    if (k > 0 && !(times[k] > times[k - 1]))
      return make_error("key times are not strictly increasing at key " + std::to_string(k), where);
    if (times[k] > duration * (1.0f + 1e-6f) + 1e-6f)
      return make_error("key " + std::to_string(k) + " lies after the clip's duration", where);
  }
  return ok();
}

template <class V>
Status validate_keys(const Keyframes<V>& k, float duration, const std::string& where) {
  ANIMA_CHECK(validate_times(k.times, duration, where));
  if (k.values.size() != k.times.size() * k.values_per_key())
    return make_error(std::to_string(k.values.size()) + " values for " + std::to_string(k.times.size()) +
                          " " + to_string(k.interpolation) + " keys",
                      where);
  for (const V& v : k.values)
    for (int i = 0; i < V::length(); ++i)
      if (!std::isfinite(v[i])) return make_error("value is not finite", where);
  return ok();
}

// Finds the key interval containing t: returns i with times[i] <= t < times[i+1] and the
// fraction u in [0,1). t before the first key gives (0, 0); after the last gives (last, 0).
struct Interval {
  std::size_t i;
  float u;
  float dt;
  bool single;  // t at/after the last key or before the first: just key i
};

Interval locate(const std::vector<float>& times, float t) {
  const std::size_t n = times.size();
  if (n == 1 || t <= times.front()) return {0, 0.0f, 0.0f, true};
  if (t >= times.back()) return {n - 1, 0.0f, 0.0f, true};
  const auto it = std::upper_bound(times.begin(), times.end(), t);
  const std::size_t i = static_cast<std::size_t>(it - times.begin()) - 1;
  const float dt = times[i + 1] - times[i];
  return {i, (t - times[i]) / dt, dt, false};
}

// glTF cubic Hermite: p0 value_k, m0 = dt*out_k, p1 value_k+1, m1 = dt*in_k+1.
template <class V>
V hermite(const V& p0, const V& m0, const V& p1, const V& m1, float u) {
  const float u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * p0 + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * p1 + (u3 - u2) * m1;
}

template <class V, class Lerp>
V sample_generic(const Keyframes<V>& k, float t, Lerp lerp) {
  const Interval iv = locate(k.times, t);
  const bool cubic = k.interpolation == Interpolation::kCubicSpline;
  if (iv.single) return cubic ? k.values[iv.i * 3 + 1] : k.values[iv.i];
  switch (k.interpolation) {
    case Interpolation::kStep: return k.values[iv.i];
    case Interpolation::kLinear: return lerp(k.values[iv.i], k.values[iv.i + 1], iv.u);
    case Interpolation::kCubicSpline: {
      const V& p0 = k.values[iv.i * 3 + 1];
      const V m0 = k.values[iv.i * 3 + 2] * iv.dt;
      const V& p1 = k.values[(iv.i + 1) * 3 + 1];
      const V m1 = k.values[(iv.i + 1) * 3 + 0] * iv.dt;
      return hermite(p0, m0, p1, m1, iv.u);
    }
  }
  return k.values[iv.i];
}

}  // namespace

Status Clip::validate(const Skeleton& skeleton) const {
  if (!std::isfinite(duration_s) || duration_s < 0.0f)
    return make_error("clip duration is not a finite non-negative number", "clip '" + name + "'");
  if (joints.size() != skeleton.joint_count())
    return make_error("clip has " + std::to_string(joints.size()) + " joint tracks, skeleton has " +
                          std::to_string(skeleton.joint_count()) + " joints",
                      "clip '" + name + "'");
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const std::string base = "clip '" + name + "' joint '" + skeleton.name(j) + "' ";
    ANIMA_CHECK(validate_keys(joints[j].translation, duration_s, base + "translation"));
    ANIMA_CHECK(validate_keys(joints[j].rotation, duration_s, base + "rotation"));
    ANIMA_CHECK(validate_keys(joints[j].scale, duration_s, base + "scale"));
    for (const quat& q : joints[j].rotation.values)
      if (joints[j].rotation.interpolation != Interpolation::kCubicSpline && glm::dot(q, q) < 1e-12f)
        return make_error("zero-length rotation quaternion", base + "rotation");
  }
  for (std::size_t m = 0; m < morph_weights.size(); ++m) {
    const auto& w = morph_weights[m];
    const std::string where = "clip '" + name + "' morph weights " + std::to_string(m);
    ANIMA_CHECK(validate_times(w.times, duration_s, where));
    const std::size_t per_key = w.target_count * (w.interpolation == Interpolation::kCubicSpline ? 3 : 1);
    if (w.target_count == 0 || w.values.size() != w.times.size() * per_key)
      return make_error("weight count does not match keys x targets", where);
  }
  for (std::size_t e = 0; e < events.size(); ++e) {
    const ClipEvent& ev = events[e];
    const std::string where = "clip '" + name + "' event " + std::to_string(e) + " '" + ev.name + "'";
    if (ev.name.empty()) return make_error("event has an empty name", where);
    if (!std::isfinite(ev.time_s) || ev.time_s < 0.0f || ev.time_s > duration_s * (1.0f + 1e-6f) + 1e-6f)
      return make_error("event time " + std::to_string(ev.time_s) + " s is outside the clip [0, " +
                            std::to_string(duration_s) + "] s",
                        where);
    if (e > 0 && ev.time_s < events[e - 1].time_s)
      return make_error("events are not sorted by time", where);
  }
  return ok();
}

namespace clip {

vec3 sample(const Keyframes<vec3>& keys, float t) {
  return sample_generic(keys, t, [](const vec3& a, const vec3& b, float u) { return glm::mix(a, b, u); });
}

quat sample(const Keyframes<quat>& keys, float t) {
  const quat q = sample_generic(keys, t, [](const quat& a, const quat& b, float u) { return slerp_shortest(a, b, u); });
  return glm::normalize(q);
}

Status sample(const Clip& c, const Skeleton& skeleton, float time_s, std::span<Transform> out_local) {
  const std::size_t n = skeleton.joint_count();
  if (out_local.size() != n || c.joints.size() != n)
    return make_error("clip::sample: clip '" + c.name + "' has " + std::to_string(c.joints.size()) +
                      " tracks and the output " + std::to_string(out_local.size()) + " transforms; the skeleton has " +
                      std::to_string(n) + " joints");
  const float t = std::clamp(time_s, 0.0f, c.duration_s);
  const auto rest = skeleton.rest_pose();
  for (std::size_t j = 0; j < n; ++j) {
    const JointTrack& tr = c.joints[j];
    Transform& out = out_local[j];
    out.translation = tr.translation.empty() ? rest[j].translation : sample(tr.translation, t);
    out.rotation = tr.rotation.empty() ? rest[j].rotation : sample(tr.rotation, t);
    out.scale = tr.scale.empty() ? rest[j].scale : sample(tr.scale, t);
  }
  return ok();
}

Status sample_morph_weights(const Clip& c, std::uint32_t mesh, float time_s, std::span<float> out) {
  const float t = std::clamp(time_s, 0.0f, c.duration_s);
  for (const MorphWeightTrack& w : c.morph_weights) {
    if (w.mesh != mesh || w.times.empty()) continue;
    if (out.size() != w.target_count)
      return make_error("sample_morph_weights: output has " + std::to_string(out.size()) +
                        " weights, the track has " + std::to_string(w.target_count));
    const Interval iv = locate(w.times, t);
    const std::size_t n = w.target_count;
    const bool cubic = w.interpolation == Interpolation::kCubicSpline;
    const std::size_t stride = cubic ? 3 * n : n;
    for (std::size_t k = 0; k < n; ++k) {
      auto value = [&](std::size_t key, std::size_t group) { return w.values[key * stride + group * n + k]; };
      if (iv.single) { out[k] = cubic ? value(iv.i, 1) : value(iv.i, 0); continue; }
      switch (w.interpolation) {
        case Interpolation::kStep: out[k] = value(iv.i, 0); break;
        case Interpolation::kLinear: out[k] = value(iv.i, 0) + (value(iv.i + 1, 0) - value(iv.i, 0)) * iv.u; break;
        case Interpolation::kCubicSpline:
          out[k] = hermite(value(iv.i, 1), value(iv.i, 2) * iv.dt, value(iv.i + 1, 1), value(iv.i + 1, 0) * iv.dt, iv.u);
          break;
      }
    }
    return ok();
  }
  return ok();
}

}  // namespace clip
}  // namespace anima
