// Look-at / aim over a chain of joints, and eyes.
#include <algorithm>
#include <cmath>
#include <string>

#include "common.h"

namespace anima::ik {

namespace {

constexpr int kMaxOffsetSteps = 16;

struct AimFrame {
  vec3 forward, up, side, origin;
};

AimFrame aim_frame(const Pose& pose, int joint, const AimRequest& r) {
  const mat4& m = pose.model[std::size_t(joint)];
  const quat q = rotation_of(m);
  AimFrame f;
  f.forward = glm::normalize(q * r.aim_axis);
  const vec3 up = q * r.up_axis;
  f.up = glm::normalize(up - f.forward * glm::dot(up, f.forward));
  f.side = glm::cross(f.up, f.forward);
  f.origin = vec3(m * vec4(r.offset, 1.0f));
  return f;
}

}  // namespace

Result<AimResult> solve_aim(Pose& pose, const AimRequest& r) {
  constexpr const char* kSolver = "aim IK";
  ANIMA_CHECK(detail::check_pose(pose, kSolver));
  const std::size_t n = r.chain.size();
  if (n == 0 || n > kMaxAimJoints)
    return make_error(std::string(kSolver) + ": the chain has " + std::to_string(n) + " joints (1.." +
                      std::to_string(kMaxAimJoints) + ")");
  for (std::size_t i = 0; i < n; ++i) {
    ANIMA_CHECK(detail::check_joint(pose, r.chain[i].joint, kSolver, "chain"));
    if (i > 0 && !detail::is_ancestor(*pose.skeleton, r.chain[i - 1].joint, r.chain[i].joint))
      return make_error(std::string(kSolver) + ": chain joint " + std::to_string(i - 1) + " ('" +
                        pose.skeleton->name(std::size_t(r.chain[i - 1].joint)) + "') is not an ancestor of joint " +
                        std::to_string(i) + " ('" + pose.skeleton->name(std::size_t(r.chain[i].joint)) + "')");
    if (!(r.chain[i].share >= 0.0f) || !std::isfinite(r.chain[i].share))
      return make_error(std::string(kSolver) + ": chain joint " + std::to_string(i) + " has a negative or non-finite share");
  }
  const float la = glm::length(r.aim_axis), lu = glm::length(r.up_axis);
  if (!(la > 0.0f) || !(lu > 0.0f) || !std::isfinite(la) || !std::isfinite(lu) ||
      glm::length(glm::cross(r.aim_axis / la, r.up_axis / lu)) < 1e-3f)
    return make_error(std::string(kSolver) + ": aim and up axes must be non-zero, finite and not parallel");
  if (!detail::finite(r.target) || !detail::finite(r.offset)) return make_error(std::string(kSolver) + ": target and offset must be finite");
  if (!(r.min_yaw <= r.max_yaw) || !(r.min_pitch <= r.max_pitch))
    return make_error(std::string(kSolver) + ": yaw and pitch limits must be ordered ranges");
  AimRequest req = r;
  req.aim_axis = r.aim_axis / la;
  req.up_axis = r.up_axis / lu;
  const float weight = std::clamp(std::isfinite(r.weight) ? r.weight : 0.0f, 0.0f, 1.0f);
  const int last = r.chain[n - 1].joint;

  // The goal, in the aiming joint's input frame: yaw and pitch of the target, clamped.
  const AimFrame in = aim_frame(pose, last, req);
  const vec3 to_target = r.target - in.origin;
  AimResult out;
  if (weight <= 0.0f || !(glm::dot(to_target, to_target) > 1e-20f)) return out;
  const float fwd = glm::dot(to_target, in.forward), side = glm::dot(to_target, in.side), up = glm::dot(to_target, in.up);
  const float yaw = std::atan2(side, fwd), pitch = std::atan2(up, std::sqrt(fwd * fwd + side * side));
  out.yaw = std::clamp(yaw, r.min_yaw, r.max_yaw);
  out.pitch = std::clamp(pitch, r.min_pitch, r.max_pitch);
  out.clamped = out.yaw != yaw || out.pitch != pitch;
  const vec3 goal_dir = std::cos(out.pitch) * (std::cos(out.yaw) * in.forward + std::sin(out.yaw) * in.side) + std::sin(out.pitch) * in.up;

  std::array<quat, kMaxAimJoints> input;
  for (std::size_t i = 0; i < n; ++i) input[i] = pose.local[std::size_t(r.chain[i].joint)].rotation;

  // Each joint takes its share of what is left, pivoting about itself; the aiming joint takes
  // the rest. Inside the limits the goal is the target point, seen from wherever the aim origin
  // has moved (a few fixed-point steps when the origin is offset); outside, the clamped direction.
  float remaining = 0.0f;
  for (std::size_t i = 0; i < n; ++i) remaining += r.chain[i].share;
  for (std::size_t i = 0; i < n; ++i) {
    const bool last_joint = i + 1 == n;
    const float fraction = last_joint ? 1.0f : (remaining > 0.0f ? r.chain[i].share / remaining : 0.0f);
    remaining -= r.chain[i].share;
    if (fraction <= 0.0f) continue;
    // With an offset origin, turning moves the origin: repeat until the turn is below 1e-6 rad
    // (a few steps for targets a few offsets away; closer than about the offset's length the
    // fixed point may not exist, and the result's error says how far off the aim is).
    const int steps = last_joint && !out.clamped && glm::dot(r.offset, r.offset) > 0.0f ? kMaxOffsetSteps : 1;
    for (int s = 0; s < steps; ++s) {
      const AimFrame now = aim_frame(pose, last, req);
      vec3 goal = goal_dir;
      if (!out.clamped) {
        const vec3 d = r.target - now.origin;
        if (!(glm::dot(d, d) > 1e-20f)) break;
        goal = glm::normalize(d);
      }
      const quat turn = rotation_between(now.forward, goal);
      detail::rotate_joint(pose, r.chain[i].joint, detail::scaled_rotation(turn, fraction));
      detail::update_path(pose, r.chain[i].joint, last);
      if (std::abs(turn.w) > 1.0f - 1e-12f || glm::length(vec3(turn.x, turn.y, turn.z)) < 5e-7f) break;
    }
  }
  if (weight < 1.0f)
    for (std::size_t i = 0; i < n; ++i) {
      Transform& l = pose.local[std::size_t(r.chain[i].joint)];
      l.rotation = glm::normalize(glm::slerp(input[i], glm::dot(input[i], l.rotation) < 0.0f ? -l.rotation : l.rotation, weight));
    }
  update_subtree(pose, r.chain[0].joint);

  const AimFrame fin = aim_frame(pose, last, req);
  const vec3 goal = out.clamped ? goal_dir : glm::normalize(r.target - fin.origin);
  out.error = std::acos(std::clamp(glm::dot(fin.forward, goal), -1.0f, 1.0f));
  return out;
}

Result<EyesResult> solve_eyes(Pose& pose, int left_eye, int right_eye, const AimRequest& request) {
  AimRequest r = request;
  EyesResult out;
  const AimJoint left{left_eye, 1.0f}, right{right_eye, 1.0f};
  r.chain = std::span<const AimJoint>(&left, 1);
  ANIMA_TRY(out.left, solve_aim(pose, r));
  r.chain = std::span<const AimJoint>(&right, 1);
  ANIMA_TRY(out.right, solve_aim(pose, r));
  return out;
}

}  // namespace anima::ik
