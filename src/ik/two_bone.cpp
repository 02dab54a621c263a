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

  const vec3 a = position(pose, r.root), b = position(pose, r.mid), c = position(pose, r.tip);
  const vec3 ab = b - a, bc = c - b, at = r.target - a;
  const float l1 = glm::length(ab), l2 = glm::length(bc), dt = glm::length(at);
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
  const float cos_want = std::clamp((s1 * s1 + s2 * s2 - d * d) / (2.0f * s1 * s2), -1.0f, 1.0f);
  const float cos_now = std::clamp(glm::dot(-ab, bc) / (l1 * l2), -1.0f, 1.0f);
  // Sines from areas, not from 1 - cos^2 (which loses half the digits near a straight limb):
  // |ab x bc| now, Heron's formula for the wanted triangle.
  const float heron = (s1 + s2 + d) * (s2 - s1 + d) * (s1 - s2 + d) * (s1 + s2 - d);
  const float sin_want = std::clamp(std::sqrt(std::max(0.0f, heron)) / (2.0f * s1 * s2), 0.0f, 1.0f);
  const float sin_now = std::min(1.0f, glm::length(glm::cross(ab, bc)) / (l1 * l2));
  const float cos_turn = std::clamp(cos_now * cos_want + sin_now * sin_want, -1.0f, 1.0f);  // cos(now - want)
  const float sin_turn = sin_now * cos_want - cos_now * sin_want;                           // sin(now - want)
  const vec3 bend = glm::cross(ab, bc);  // positive rotations about it bend the limb further
  vec3 axis;
  if (glm::dot(r.mid_axis, r.mid_axis) > 0.0f) {
    axis = glm::normalize(rotation_of(pose.model[std::size_t(r.mid)]) * r.mid_axis);
    if (glm::dot(axis, bend) < 0.0f) axis = -axis;  // bent already: keep bending the way it does
  } else if (glm::dot(bend, bend) > 1e-12f * l1 * l1 * l2 * l2) {
    axis = glm::normalize(bend);
  } else {
    // Straight: bend in the plane of the pole (the knee toward it); the twist below settles it.
    const vec3 u = ab / l1;
    vec3 knee = (r.pole - a) - u * glm::dot(r.pole - a, u);
    if (glm::dot(knee, knee) < 1e-12f) knee = glm::cross(u, std::abs(u.x) < 0.9f ? vec3(1, 0, 0) : vec3(0, 1, 0));
    axis = glm::normalize(glm::cross(knee, u));
  }
  // (cos t/2, sin t/2) is proportional to (1 + cos t, sin t), or to (sin t, 1 - cos t) near a
  // half turn: exact for small and large turns alike.
  const float qw = cos_turn >= 0.0f ? 1.0f + cos_turn : sin_turn, qs = cos_turn >= 0.0f ? sin_turn : 1.0f - cos_turn;
  const quat q_mid = glm::normalize(quat(qw, axis.x * qs, axis.y * qs, axis.z * qs));

  // 2. The root: the (stretched) tip onto the line to the target.
  const vec3 b1 = a + ab * stretch;
  const vec3 c1 = b1 + (q_mid * bc) * stretch;
  const vec3 u = at / dt;
  const quat q_aim = rotation_between(glm::normalize(c1 - a), u);

  // 3. Twist about the root-target line so that the mid joint lies toward the pole: the shortest
  // rotation between the two projections (both orthogonal to the line, so it turns about it).
  quat q_root = q_aim;
  const vec3 b2 = q_aim * (b1 - a);
  const vec3 from = b2 - u * glm::dot(b2, u), to = (r.pole - a) - u * glm::dot(r.pole - a, u);
  const float lf = glm::length(from), lt = glm::length(to);
  if (lf > 1e-6f * s1 && lt > 1e-6f) {
    const vec3 f = from / lf, t = to / lt;
    const quat twist = glm::dot(f, t) < -0.99999f ? quat(0.0f, u.x, u.y, u.z) : rotation_between(f, t);
    q_root = twist * q_aim;
  }

  // Apply (weighted): stretch the bones below the root, bend the mid joint, turn the root.
  const float applied_stretch = 1.0f + (stretch - 1.0f) * weight;
  if (applied_stretch != 1.0f)
    for (int j = r.tip; j != r.root; j = sk.parent(std::size_t(j))) pose.local[std::size_t(j)].translation *= applied_stretch;
  // The parents' model rotations, with one matrix decomposition: the root's model rotation is
  // its parent's times its local rotation (uniform scales).
  const quat root_model = rotation_of(pose.model[std::size_t(r.root)]);
  const Transform& root_local = pose.local[std::size_t(r.root)];
  const bool uniform = root_local.scale.x == root_local.scale.y && root_local.scale.y == root_local.scale.z && root_local.scale.x > 0.0f;
  const quat root_parent = uniform ? glm::normalize(root_model * glm::conjugate(glm::normalize(root_local.rotation)))
                                   : detail::parent_rotation(pose, r.root);
  const int mid_parent = sk.parent(std::size_t(r.mid));
  detail::rotate_joint(pose, r.mid, detail::scaled_rotation(q_mid, weight),
                       mid_parent == r.root ? root_model : detail::parent_rotation(pose, r.mid));
  detail::rotate_joint(pose, r.root, detail::scaled_rotation(q_root, weight), root_parent);
  update_subtree(pose, r.root);

  out.stretch = applied_stretch;
  out.distance = glm::length(position(pose, r.tip) - r.target);
  out.reached = out.distance <= 1e-4f * reach * applied_stretch;
  return out;
}

}  // namespace anima::ik
