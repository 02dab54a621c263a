// CCD and FABRIK on joint chains with limits. Both run on a compact model-space copy of the chain
// (positions and rotations, updated in O(chain) per joint turn) and write the local rotations
// back at the end.
#include <algorithm>
#include <cmath>
#include <string>

#include "common.h"

namespace anima::ik {

namespace {

// The solvers iterate until half the tolerance on their compact copy, so that the pose written
// back (whose rounding differs) is within the tolerance.
constexpr float kInternalTolerance = 0.5f;

struct ChainState {
  std::size_t n = 0;
  std::array<vec3, kMaxChainJoints> pos;
  std::array<quat, kMaxChainJoints> rot;    // model rotations
  std::array<quat, kMaxChainJoints> local;  // local rotations
  std::array<quat, kMaxChainJoints> rest;   // rest local rotations (the limits' default reference)
  std::array<quat, kMaxChainJoints> input;  // local rotations before the solve (for the weight)
  quat parent_rot{1.0f, 0.0f, 0.0f, 0.0f};  // model rotation of the chain root's parent
  vec3 offset{0.0f};                        // tip offset, scaled to model units, in the tip's frame
  std::array<vec3, kMaxChainJoints> bone;   // joint i + 1's offset in joint i's frame, model units
  // Positions are kept relative to the chain root (small numbers: little rounding), and the
  // rotations and positions rebuilt from the local rotations and bones after every sweep, so
  // nothing drifts over hundreds of iterations.
  vec3 origin{0.0f};
  vec3 target{0.0f};  // relative to origin
  std::span<const JointLimit> limits;

  void resync() {
    for (std::size_t k = 0; k < n; ++k) rot[k] = glm::normalize(parent_of(k) * local[k]);
    for (std::size_t k = 1; k < n; ++k) pos[k] = pos[k - 1] + rot[k - 1] * bone[k - 1];
  }

  vec3 effector() const { return pos[n - 1] + rot[n - 1] * offset; }

  // Whether every bone (and the tip offset) lies on one line: then a target on that line gives
  // every joint a zero turn, and both solvers would stall.
  bool collinear() const {
    const vec3 line = effector() - pos[0];
    const float ll = glm::length(line);
    if (!(ll > 0.0f)) return false;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const vec3 bone = pos[i + 1] - pos[i];
      const float lb = glm::length(bone);
      if (lb > 0.0f && glm::length(glm::cross(bone / lb, line / ll)) > 1e-4f) return false;
    }
    return true;
  }
  // Curls the chain a little (each joint 0.1 rad about one axis across the line) so that the
  // solvers have a bend to work with.
  void bend() {
    const vec3 line = glm::normalize(effector() - pos[0]);
    vec3 axis = glm::cross(line, parent_rot * vec3(1.0f, 0.0f, 0.0f));
    if (glm::dot(axis, axis) < 1e-6f) axis = glm::cross(line, parent_rot * vec3(0.0f, 0.0f, 1.0f));
    const quat q = glm::angleAxis(0.1f, glm::normalize(axis));
    for (std::size_t i = 0; i + 1 < n; ++i) turn(i, q);
  }
  const quat& parent_of(std::size_t i) const { return i == 0 ? parent_rot : rot[i - 1]; }

  // Turns joint i by the model-space rotation q about its origin, within its limit; carries the
  // joints below along. Returns the rotation applied.
  quat turn(std::size_t i, const quat& q) {
    quat next_local = glm::normalize(glm::conjugate(parent_of(i)) * (q * rot[i]));
    if (!limits.empty()) next_local = apply_limit(limits[i], next_local, rest[i]);
    const quat next_rot = glm::normalize(parent_of(i) * next_local);
    const quat applied = glm::normalize(next_rot * glm::conjugate(rot[i]));
    local[i] = next_local;
    rot[i] = next_rot;
    for (std::size_t k = i + 1; k < n; ++k) {
      pos[k] = pos[i] + applied * (pos[k] - pos[i]);
      rot[k] = glm::normalize(applied * rot[k]);
    }
    return applied;
  }
};

Status load_chain(const Pose& pose, const ChainRequest& r, const char* solver, ChainState& st) {
  ANIMA_CHECK(detail::check_pose(pose, solver));
  const std::size_t n = r.joints.size();
  if (n < 2 || n > kMaxChainJoints)
    return make_error(std::string(solver) + ": the chain has " + std::to_string(n) + " joints (2.." +
                      std::to_string(kMaxChainJoints) + ")");
  if (!r.limits.empty() && r.limits.size() != n)
    return make_error(std::string(solver) + ": " + std::to_string(r.limits.size()) + " limits for " + std::to_string(n) +
                      " chain joints (give one per joint, or none)");
  if (!detail::finite(r.target) || !detail::finite(r.tip_offset)) return make_error(std::string(solver) + ": target and tip offset must be finite");
  if (r.max_iterations < 1) return make_error(std::string(solver) + ": max_iterations must be at least 1");
  if (!(r.tolerance >= 0.0f)) return make_error(std::string(solver) + ": tolerance must be >= 0");
  const Skeleton& sk = *pose.skeleton;
  for (std::size_t i = 0; i < n; ++i) {
    ANIMA_CHECK(detail::check_joint(pose, r.joints[i], solver, "chain"));
    if (i > 0 && sk.parent(std::size_t(r.joints[i])) != r.joints[i - 1])
      return make_error(std::string(solver) + ": chain joint " + std::to_string(i) + " ('" + sk.name(std::size_t(r.joints[i])) +
                        "') is not a child of joint " + std::to_string(i - 1) + " ('" + sk.name(std::size_t(r.joints[i - 1])) + "')");
  }
  st.n = n;
  st.limits = r.limits;
  st.parent_rot = detail::parent_rotation(pose, r.joints[0]);
  for (std::size_t i = 0; i < n; ++i) {
    const auto j = std::size_t(r.joints[i]);
    st.pos[i] = vec3(pose.model[j][3]);
    st.rot[i] = rotation_of(pose.model[j]);
    st.local[i] = st.input[i] = glm::normalize(pose.local[j].rotation);
    st.rest[i] = sk.rest_pose()[j].rotation;
  }
  const mat4& tip = pose.model[std::size_t(r.joints[n - 1])];
  st.offset = r.tip_offset * glm::length(vec3(tip[0]));
  st.origin = st.pos[0];
  for (std::size_t i = 0; i < n; ++i) st.pos[i] -= st.origin;
  for (std::size_t i = 0; i + 1 < n; ++i) st.bone[i] = glm::conjugate(st.rot[i]) * (st.pos[i + 1] - st.pos[i]);
  st.target = r.target - st.origin;
  // Start inside the limits.
  if (!st.limits.empty())
    for (std::size_t i = 0; i < n; ++i) st.turn(i, quat(1.0f, 0.0f, 0.0f, 0.0f));
  return ok();
}

void store_chain(Pose& pose, const ChainRequest& r, const ChainState& st) {
  const float weight = std::clamp(std::isfinite(r.weight) ? r.weight : 0.0f, 0.0f, 1.0f);
  for (std::size_t i = 0; i < st.n; ++i) {
    quat q = st.local[i];
    if (weight < 1.0f) q = glm::normalize(glm::slerp(st.input[i], glm::dot(st.input[i], q) < 0.0f ? -q : q, weight));
    pose.local[std::size_t(r.joints[i])].rotation = q;
  }
  update_subtree(pose, r.joints[0]);
}

float chain_length(const ChainState& st) {
  float len = glm::length(st.offset);
  for (std::size_t i = 0; i + 1 < st.n; ++i) len += glm::length(st.pos[i + 1] - st.pos[i]);
  return len;
}

// Out of reach and free: point every bone (and the tip offset) straight at the target.
bool straighten_if_unreachable(ChainState& st, const vec3& target, float tolerance) {
  if (!st.limits.empty()) return false;
  const vec3 to = target - st.pos[0];
  const float dist = glm::length(to);
  if (!(dist > chain_length(st) + tolerance)) return false;
  const vec3 u = to / dist;
  for (std::size_t i = 0; i < st.n; ++i) {
    const vec3 bone = i + 1 < st.n ? st.pos[i + 1] - st.pos[i] : st.rot[i] * st.offset;
    const float len = glm::length(bone);
    if (len > 0.0f) st.turn(i, rotation_between(bone / len, u));
  }
  return true;
}

// A straight chain and a reachable target off its tip: bend it first (see ChainState::bend).
void unbend_collinear(ChainState& st, const ChainRequest& r) {
  if (glm::length(st.effector() - st.target) > r.tolerance && st.collinear()) st.bend();
}

// One CCD sweep, tip to root: each of the joints [0, top) turns the effector toward the target.
void ccd_sweep(ChainState& st, const vec3& target, std::size_t top) {
  for (std::size_t i = top; i-- > 0;) {
    const vec3 e = st.effector() - st.pos[i], t = target - st.pos[i];
    const float le = glm::length(e), lt = glm::length(t);
    if (!(le > 1e-12f && lt > 1e-12f)) continue;
    st.turn(i, rotation_between(e / le, t / lt));
  }
  st.resync();
}

ChainResult finish(Pose& pose, const ChainRequest& r, const ChainState& st, int iterations) {
  store_chain(pose, r, st);
  ChainResult out;
  out.iterations = iterations;
  const mat4& tip = pose.model[std::size_t(r.joints.back())];
  out.distance = glm::length(vec3(tip * vec4(r.tip_offset, 1.0f)) - r.target);
  out.reached = out.distance <= r.tolerance;
  return out;
}

// One solve from the pose; `converged`: the solver's own copy reached the tolerance.
Result<ChainResult> ccd_pass(Pose& pose, const ChainRequest& r, bool& converged) {
  converged = false;
  ChainState st;
  ANIMA_CHECK(load_chain(pose, r, "CCD IK", st));
  if (!(r.weight > 0.0f)) return finish(pose, r, st, 0);
  if (straighten_if_unreachable(st, st.target, r.tolerance)) return finish(pose, r, st, 1);
  unbend_collinear(st, r);
  // The tip joint turns too when it carries an offset effector.
  const std::size_t top = glm::dot(st.offset, st.offset) > 0.0f ? st.n : st.n - 1;
  int it = 0;
  while (it < r.max_iterations && glm::length(st.effector() - st.target) > kInternalTolerance * r.tolerance) {
    ++it;
    ccd_sweep(st, st.target, top);
  }
  converged = glm::length(st.effector() - st.target) <= kInternalTolerance * r.tolerance;
  return finish(pose, r, st, it);
}

Result<ChainResult> fabrik_pass(Pose& pose, const ChainRequest& r, bool& converged) {
  converged = false;
  ChainState st;
  ANIMA_CHECK(load_chain(pose, r, "FABRIK IK", st));
  if (!(r.weight > 0.0f)) return finish(pose, r, st, 0);
  if (straighten_if_unreachable(st, st.target, r.tolerance)) return finish(pose, r, st, 1);
  unbend_collinear(st, r);
  // Points: the chain joints, plus the effector when the tip carries an offset.
  const bool has_offset = glm::dot(st.offset, st.offset) > 0.0f;
  const std::size_t m = st.n + (has_offset ? 1 : 0);
  std::array<vec3, kMaxChainJoints + 1> p;
  std::array<float, kMaxChainJoints> len;
  for (std::size_t k = 0; k + 1 < m; ++k) len[k] = glm::length((k + 1 < st.n ? st.pos[k + 1] : st.effector()) - st.pos[k]);
  int it = 0;
  float last = glm::length(st.effector() - st.target);
  bool stalled = false;
  while (it < r.max_iterations && last > kInternalTolerance * r.tolerance) {
    ++it;
    if (stalled) {
      // Against limits the position passes keep proposing what the limits undo: finish with CCD
      // sweeps, which respect them joint by joint.
      ccd_sweep(st, st.target, st.n - (has_offset ? 0 : 1));
      last = glm::length(st.effector() - st.target);
      continue;
    }
    for (std::size_t k = 0; k < st.n; ++k) p[k] = st.pos[k];
    if (has_offset) p[st.n] = st.effector();
    const vec3 base = p[0];
    // Backward from the target, forward from the root.
    p[m - 1] = st.target;
    for (std::size_t k = m - 1; k-- > 0;) {
      const vec3 d = p[k] - p[k + 1];
      const float l = glm::length(d);
      if (l > 1e-12f) p[k] = p[k + 1] + d * (len[k] / l);
    }
    p[0] = base;
    for (std::size_t k = 1; k < m; ++k) {
      const vec3 d = p[k] - p[k - 1];
      const float l = glm::length(d);
      if (l > 1e-12f) p[k] = p[k - 1] + d * (len[k - 1] / l);
    }
    // Back to rotations, root first: each joint turns its bone toward its solved next point.
    for (std::size_t i = 0; i + 1 < m; ++i) {
      const vec3 bone = (i + 1 < st.n ? st.pos[i + 1] : st.effector()) - st.pos[i];
      const vec3 want = p[i + 1] - st.pos[i];
      const float lb = glm::length(bone), lw = glm::length(want);
      if (!(lb > 1e-12f && lw > 1e-12f)) continue;
      st.turn(i, rotation_between(bone / lb, want / lw));
    }
    st.resync();
    const float now = glm::length(st.effector() - st.target);
    stalled = !st.limits.empty() && now > 0.99f * last;
    last = now;
  }
  converged = last <= kInternalTolerance * r.tolerance;
  return finish(pose, r, st, it);
}

// The pose written back rounds differently from the solver's copy (a deep hierarchy far from the
// origin loses more than the tolerance): when the copy converged but the pose did not, a few more
// passes from the written pose close the gap (not with weight < 1, which would apply twice).
template <class Pass>
Result<ChainResult> solve_with_refinement(Pose& pose, const ChainRequest& r, Pass pass) {
  bool converged = false;
  ANIMA_TRY(ChainResult result, pass(pose, r, converged));
  for (int extra = 0; extra < 3 && converged && !result.reached && r.weight >= 1.0f && result.iterations < r.max_iterations; ++extra) {
    ChainRequest more = r;
    more.max_iterations = r.max_iterations - result.iterations;
    ANIMA_TRY(ChainResult next, pass(pose, more, converged));
    next.iterations += result.iterations;
    result = next;
  }
  return result;
}

}  // namespace

Result<ChainResult> solve_ccd(Pose& pose, const ChainRequest& r) { return solve_with_refinement(pose, r, ccd_pass); }
Result<ChainResult> solve_fabrik(Pose& pose, const ChainRequest& r) { return solve_with_refinement(pose, r, fabrik_pass); }

}  // namespace anima::ik
