#include "anima/offline/mirror_clip.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "anima/skeleton/skeleton.h"

namespace anima::offline {

namespace {

// The name with its side swapped, or empty when it has no side.
std::string swapped(const std::string& n) {
  struct Pair {
    const char* a;
    const char* b;
    bool prefix;
  };
  static const Pair pairs[] = {{"_l", "_r", false}, {"_L", "_R", false}, {"Left", "Right", true}, {"left", "right", true},
                               {"L ", "R ", true},  {"Left", "Right", false}, {".L", ".R", false}};
  for (const Pair& p : pairs)
    for (int dir = 0; dir < 2; ++dir) {
      const std::string from = dir == 0 ? p.a : p.b, to = dir == 0 ? p.b : p.a;
      if (p.prefix) {
        const std::size_t at = n.find(from);
        if (at != std::string::npos && (at == 0 || n[at - 1] == ' ' || n[at - 1] == ':' || n[at - 1] == '_'))
          return n.substr(0, at) + to + n.substr(at + from.size());
      } else if (n.size() > from.size() && n.compare(n.size() - from.size(), from.size(), from) == 0) {
        return n.substr(0, n.size() - from.size()) + to;
      }
    }
  return {};
}

mat4 reflect(const mat4& m, int axis) {
  mat4 s(1.0f);
  s[axis][axis] = -1.0f;
  return s * m * s;
}

}  // namespace

std::vector<int> mirror_partners(const Skeleton& sk) {
  std::vector<int> p(sk.joint_count());
  for (std::size_t j = 0; j < sk.joint_count(); ++j) {
    const std::string other = swapped(sk.name(j));
    const int k = other.empty() ? -1 : sk.find(other);
    p[j] = k >= 0 ? k : static_cast<int>(j);
  }
  return p;
}

Result<Clip> mirror_clip(const Clip& clip, const Skeleton& sk, std::span<const int> partners, const MirrorOptions& o) {
  const std::size_t n = sk.joint_count();
  if (partners.size() != n) return make_error("one partner per joint is needed", "offline::mirror_clip");
  for (int p : partners)
    if (p < 0 || p >= static_cast<int>(n)) return make_error("a partner is not a joint of the skeleton", "offline::mirror_clip");
  if (o.axis < 0 || o.axis > 2 || !(o.sample_rate_hz >= 1.0f && o.sample_rate_hz <= 1000.0f))
    return make_error("axis must be 0, 1 or 2 and the rate in [1, 1000] Hz", "offline::mirror_clip");
  ANIMA_CHECK(clip.validate(sk));
  std::vector<mat4> rest(n);
  ANIMA_CHECK(skeleton::local_to_model(sk, sk.rest_pose(), rest));
  std::vector<mat4> rest_inv(n);
  for (std::size_t j = 0; j < n; ++j) rest_inv[j] = glm::inverse(rest[j]);
  const int frames = std::max(2, static_cast<int>(std::ceil(clip.duration_s * o.sample_rate_hz)) + 1);
  Clip out;
  out.name = clip.name + "_mirrored";
  out.duration_s = clip.duration_s;
  out.events = clip.events;
  out.joints.resize(n);
  std::vector<Transform> local(n), mirrored_local(n);
  std::vector<mat4> model(n), mirrored(n);
  for (int f = 0; f < frames; ++f) {
    const float t = f == frames - 1 ? clip.duration_s : clip.duration_s * static_cast<float>(f) / static_cast<float>(frames - 1);
    ANIMA_CHECK(clip::sample(clip, sk, t, local));
    ANIMA_CHECK(skeleton::local_to_model(sk, local, model));
    // Each joint: its partner's motion away from the partner's rest, mirrored, on its own rest.
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t p = static_cast<std::size_t>(partners[j]);
      mirrored[j] = reflect(model[p] * rest_inv[p], o.axis) * rest[j];
    }
    ANIMA_CHECK(skeleton::model_to_local(sk, mirrored, mirrored_local));
    for (std::size_t j = 0; j < n; ++j) {
      JointTrack& track = out.joints[j];
      const JointTrack& src = clip.joints[j];
      const JointTrack& src_p = clip.joints[static_cast<std::size_t>(partners[j])];
      // Keys where the source animates (either side); the others hold the rest pose.
      if (!src.rotation.empty() || !src_p.rotation.empty()) {
        quat q = glm::normalize(mirrored_local[j].rotation);
        if (!track.rotation.values.empty() && glm::dot(q, track.rotation.values.back()) < 0.0f) q = -q;
        track.rotation.times.push_back(t);
        track.rotation.values.push_back(q);
      }
      if (!src.translation.empty() || !src_p.translation.empty()) {
        track.translation.times.push_back(t);
        track.translation.values.push_back(mirrored_local[j].translation);
      }
      if (!src.scale.empty() || !src_p.scale.empty()) {
        track.scale.times.push_back(t);
        track.scale.values.push_back(mirrored_local[j].scale);
      }
    }
  }
  ANIMA_CHECK(out.validate(sk));
  return out;
}

}  // namespace anima::offline
