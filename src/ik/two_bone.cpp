// Analytic two-bone IK: bend the mid joint to the distance the law of cosines asks for, turn the
// root so the tip lies on the line to the target, then twist about that line so the mid joint
// points at the pole.
#include <algorithm>
#include <cmath>
#include <string>

#include "common.h"

namespace anima::ik {

using detail::position;

Result<TwoBoneResult> solve_two_bone(Pose& pose, const TwoBoneRequest& r) {
  constexpr const char* kSolver = "two-bone IK";
  ANIMA_CHECK(detail::check_pose(pose, kSolver));
  ANIMA_CHECK(detail::check_joint(pose, r.root, kSolver, "root"));
  ANIMA_CHECK(detail::check_joint(pose, r.mid, kSolver, "mid"));
  ANIMA_CHECK(detail::check_joint(pose, r.tip, kSolver, "tip"));
  const Skeleton& sk = *pose.skeleton;
  if (!detail::is_ancestor(sk, r.root, r.mid) || !detail::is_ancestor(sk, r.mid, r.tip))
    return make_error(std::string(kSolver) + ": '" + sk.name(std::size_t(r.root)) + "' -> '" + sk.name(std::size_t(r.mid)) +
                      "' -> '" + sk.name(std::size_t(r.tip)) + "' is not a chain (each must be an ancestor of the next)");
  if (!detail::finite(r.target) || !detail::finite(r.pole) || !detail::finite(r.mid_axis))
    return make_error(std::string(kSolver) + ": target, pole and mid axis must be finite");
  if (!(r.soften >= 0.0f && r.soften < 1.0f)) return make_error(std::string(kSolver) + ": soften must be in [0, 1)");
  if (!(r.max_stretch >= 1.0f)) return make_error(std::string(kSolver) + ": max_stretch must be >= 1");
  const float weight = std::clamp(std::isfinite(r.weight) ? r.weight : 0.0f, 0.0f, 1.0f);

  // Few roots and divisions, and those independent where possible: the solve is a latency
  // chain. Vectors stay unnormalized; rotations between them use |x||y| in one root.
  const vec3 a = position(pose, r.root), b = position(pose, r.mid), c = position(pose, r.tip);
  const vec3 ab = b - a, bc = c - b, at = r.target - a;
  const float at2 = glm::dot(at, at);
  const float l1 = std::sqrt(glm::dot(ab, ab)), l2 = std::sqrt(glm::dot(bc, bc)), dt = std::sqrt(at2);
  if (!(l1 > 1e-9f && l2 > 1e-9f))
    return make_error(std::string(kSolver) + ": a bone of '" + sk.name(std::size_t(r.mid)) + "' has zero length");
  TwoBoneResult out;
  if (weight <= 0.0f || !(dt > 1e-9f * (l1 + l2))) {  // off, or the target sits on the root
    out.distance = glm::length(c - r.target);
    out.reached = out.distance <= 1e-4f * (l1 + l2);
    return out;
  }

  // The distance the limb will span: softened near full reach, then stretched toward the target.
  const float reach = l1 + l2;
  float d = dt;
  if (r.soften > 0.0f) {
    const float start = reach * (1.0f - r.soften), soft = reach - start;
    if (d > start) d = start + soft * (1.0f - std::exp(-(d - start) / soft));
  }
  d = std::min(d, reach);
  float stretch = 1.0f;
  if (r.max_stretch > 1.0f && dt > d) stretch = std::min(dt / d, r.max_stretch);
  const float s1 = l1 * stretch, s2 = l2 * stretch;
  d = std::clamp(std::min(d * stretch, dt), std::abs(s1 - s2) * (1.0f + 1e-6f), s1 + s2);

  // 1. The mid joint: interior angle from the law of cosines, about the hinge. The rotation by
  // (interior now - interior wanted) comes from the two cosines alone (no trigonometry).
  const float inv_want = 1.0f / (2.0f * s1 * s2), inv_now = 1.0f / (l1 * l2);
  const float cos_want = std::clamp((s1 * s1 + s2 * s2 - d * d) * inv_want, -1.0f, 1.0f);
  const float cos_now = std::clamp(glm::dot(-ab, bc) * inv_now, -1.0f, 1.0f);
  // Sines from areas, not from 1 - cos^2 (which loses half the digits near a straight limb):
  // |ab x bc| now, Heron's formula for the wanted triangle.
  const float heron = (s1 + s2 + d) * (s2 - s1 + d) * (s1 - s2 + d) * (s1 + s2 - d);
  const float sin_want = std::clamp(std::sqrt(std::max(0.0f, heron)) * inv_want, 0.0f, 1.0f);
  const vec3 bend = glm::cross(ab, bc);  // positive rotations about it bend the limb further
  const float bend2 = glm::dot(bend, bend), bend_len = std::sqrt(bend2);
  const float sin_now = std::min(1.0f, bend_len * inv_now);
  const float cos_turn = std::clamp(cos_now * cos_want + sin_now * sin_want, -1.0f, 1.0f);  // cos(now - want)
  const float sin_turn = sin_now * cos_want - cos_now * sin_want;                           // sin(now - want)
  vec3 axis = bend;  // the hinge, of length axis_len
  float axis_len = bend_len;
  if (glm::dot(r.mid_axis, r.mid_axis) > 0.0f) {
    axis = detail::out_of_frame(pose.model[std::size_t(r.mid)], r.mid_axis);
    if (glm::dot(axis, bend) < 0.0f) axis = -axis;  // bent already: keep bending the way it does
    axis_len = glm::length(axis);
  } else if (!(bend2 > 1e-12f * l1 * l1 * l2 * l2)) {
    // Straight: bend in the plane of the pole (the knee toward it); the twist below settles it.
    const vec3 u = ab / l1;
    vec3 knee = (r.pole - a) - u * glm::dot(r.pole - a, u);
    if (glm::dot(knee, knee) < 1e-12f) knee = glm::cross(u, std::abs(u.x) < 0.9f ? vec3(1, 0, 0) : vec3(0, 1, 0));
    axis = glm::cross(knee, u);
    axis_len = glm::length(axis);
  }
  // (cos t/2, sin t/2) is proportional to (1 + cos t, sin t), or to (sin t, 1 - cos t) near a
  // half turn: exact for small and large turns alike. The axis' length goes on w instead. The
  // turns stay unnormalized (detail::rotate and rotate_joint take any length).
  const float qw = cos_turn >= 0.0f ? 1.0f + cos_turn : sin_turn, qs = cos_turn >= 0.0f ? sin_turn : 1.0f - cos_turn;
  const quat q_mid(qw * axis_len, axis.x * qs, axis.y * qs, axis.z * qs);

  // 2. The root: the (stretched) tip onto the line to the target. Half-angle form of the
  // rotation between unnormalized vectors: (|e||at| + e.at, e x at).
  const vec3 b1 = ab * stretch;  // relative to a from here on
  const vec3 e = b1 + detail::rotate(q_mid, bc) * stretch;
  const float e_at = glm::dot(e, at), e_len_dt = std::sqrt(glm::dot(e, e) * at2);
  quat q_aim;
  if (e_at > -0.999999f * e_len_dt) {
    const vec3 x = glm::cross(e, at);
    q_aim = quat(e_len_dt + e_at, x.x, x.y, x.z);
  } else {
    q_aim = rotation_between(glm::normalize(e), at / dt);
  }

  // 3. Twist about the root-target line so that the mid joint lies toward the pole: the shortest
  // rotation between the two projections (both orthogonal to the line, so it turns about it).
  quat q_root = q_aim;
  const float inv_at2 = 1.0f / at2;
  const vec3 b2 = detail::rotate(q_aim, b1), pa = r.pole - a;
  const vec3 from = b2 - at * (glm::dot(b2, at) * inv_at2), to = pa - at * (glm::dot(pa, at) * inv_at2);
  const float lf2 = glm::dot(from, from), lt2 = glm::dot(to, to);
  if (lf2 > 1e-12f * s1 * s1 && lt2 > 1e-12f) {
    const float f_t = glm::dot(from, to), lf_lt = std::sqrt(lf2 * lt2);
    quat twist;
    if (f_t < -0.99999f * lf_lt) {
      const vec3 u = at / dt;
      twist = quat(0.0f, u.x, u.y, u.z);
    } else {
      const vec3 x = glm::cross(from, to);
      twist = quat(lf_lt + f_t, x.x, x.y, x.z);
    }
    q_root = twist * q_aim;
  }

  // Apply (weighted): stretch the bones below the root, bend the mid joint, turn the root. Both
  // turns read the parents' model transforms from before the solve, as the turns were measured.
  const float applied_stretch = 1.0f + (stretch - 1.0f) * weight;
  if (applied_stretch != 1.0f)
    for (int j = r.tip; j != r.root; j = sk.parent(std::size_t(j))) pose.local[std::size_t(j)].translation *= applied_stretch;
  if (weight >= 1.0f) {
    detail::rotate_joint(pose, r.mid, q_mid);
    detail::rotate_joint(pose, r.root, q_root);
  } else {
    detail::rotate_joint(pose, r.mid, detail::scaled_rotation(glm::normalize(q_mid), weight));
    detail::rotate_joint(pose, r.root, detail::scaled_rotation(glm::normalize(q_root), weight));
  }
  update_subtree(pose, r.root);

  out.stretch = applied_stretch;
  out.distance = glm::length(position(pose, r.tip) - r.target);
  out.reached = out.distance <= 1e-4f * reach * applied_stretch;
  return out;
}

}  // namespace anima::ik
