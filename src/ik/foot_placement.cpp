// Foot placement: rays, pelvis drop, two-bone legs, ankle alignment.
#include "anima/ik/foot_placement.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "common.h"

namespace anima::ik {

namespace {

constexpr vec3 kUp(0.0f, 1.0f, 0.0f);

// Height of a joint in the rest pose (the pose's root applied), without touching the pose.
float rest_height(const Pose& pose, int joint) {
  std::array<int, 64> path;
  std::size_t n = 0;
  for (int j = joint; j >= 0 && n < path.size(); j = pose.skeleton->parent(std::size_t(j))) path[n++] = j;
  mat4 m = pose.root;
  for (std::size_t i = n; i-- > 0;) m = m * pose.skeleton->rest_pose()[std::size_t(path[i])].to_matrix();
  return m[3].y;
}

float smoothstep(float a, float b, float x) {
  const float t = std::clamp((x - a) / (b - a), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

float smooth(float current, float& state, bool started, float time_constant, float dt) {
  if (!started || !(time_constant > 0.0f) || !(dt > 0.0f)) return state = current;
  state += (current - state) * (1.0f - std::exp(-dt / time_constant));
  return state;
}

}  // namespace

Result<FootPlacementResult> place_feet(Pose& pose, const FootPlacementRequest& r, FootPlacementContext* context, float dt) {
  constexpr const char* kSolver = "foot placement";
  ANIMA_CHECK(detail::check_pose(pose, kSolver));
  ANIMA_CHECK(detail::check_joint(pose, r.pelvis, kSolver, "pelvis"));
  const Skeleton& sk = *pose.skeleton;
  for (const Leg& leg : r.legs) {
    ANIMA_CHECK(detail::check_joint(pose, leg.hip, kSolver, "hip"));
    ANIMA_CHECK(detail::check_joint(pose, leg.knee, kSolver, "knee"));
    ANIMA_CHECK(detail::check_joint(pose, leg.ankle, kSolver, "ankle"));
    if (!detail::is_ancestor(sk, r.pelvis, leg.hip) || !detail::is_ancestor(sk, leg.hip, leg.knee) ||
        !detail::is_ancestor(sk, leg.knee, leg.ankle))
      return make_error(std::string(kSolver) + ": '" + sk.name(std::size_t(r.pelvis)) + "' -> '" + sk.name(std::size_t(leg.hip)) +
                        "' -> '" + sk.name(std::size_t(leg.knee)) + "' -> '" + sk.name(std::size_t(leg.ankle)) +
                        "' is not a leg (pelvis, hip, knee, ankle: each an ancestor of the next)");
  }
  if (!r.ground) return make_error(std::string(kSolver) + ": no ground");
  if (!(r.ray_above >= 0.0f && r.ray_below >= 0.0f && r.max_drop >= 0.0f && r.max_raise >= 0.0f))
    return make_error(std::string(kSolver) + ": ray lengths, max_drop and max_raise must be >= 0");
  if (!(r.max_slope >= 0.0f && r.max_slope <= 1.5707964f)) return make_error(std::string(kSolver) + ": max_slope must be in [0, pi/2]");
  if (!(r.lift_start < r.lift_end)) return make_error(std::string(kSolver) + ": lift_start must be below lift_end");
  if (!(r.soften >= 0.0f && r.soften < 1.0f)) return make_error(std::string(kSolver) + ": soften must be in [0, 1)");
  const float weight = std::clamp(std::isfinite(r.weight) ? r.weight : 0.0f, 0.0f, 1.0f);
  FootPlacementResult out;
  if (weight <= 0.0f) return out;

  // 1. The ground under each animated ankle, and where the ankle should go.
  std::array<vec3, 2> animated, normal;
  std::array<quat, 2> ankle_rotation;
  std::array<float, 2> offsets{{0.0f, 0.0f}};
  for (std::size_t i = 0; i < 2; ++i) {
    const Leg& leg = r.legs[i];
    FootResult& f = out.feet[i];
    const vec3 a = detail::position(pose, leg.ankle);
    animated[i] = a;
    ankle_rotation[i] = rotation_of(pose.model[std::size_t(leg.ankle)]);
    normal[i] = kUp;
    f.target = a;
    RayHit hit;
    if (!r.ground->raycast(a + kUp * r.ray_above, -kUp, r.ray_above + r.ray_below, hit)) continue;
    f.hit = true;
    f.ground_point = hit.point;
    f.ground_normal = hit.normal.y < 0.0f ? -hit.normal : hit.normal;
    const float slope = std::acos(std::clamp(f.ground_normal.y, -1.0f, 1.0f));
    f.too_steep = slope > r.max_slope;
    vec3 n = f.ground_normal;
    if (f.too_steep) n = glm::angleAxis(r.max_slope, glm::normalize(glm::cross(kUp, n))) * kUp;
    const float height = a.y - r.authored_ground;
    const float planted = std::isnan(r.planted_height[i]) ? rest_height(pose, leg.ankle) - r.authored_ground : r.planted_height[i];
    f.alignment = weight * (1.0f - smoothstep(r.lift_start, r.lift_end, height - planted));
    normal[i] = glm::normalize(glm::mix(kUp, n, f.alignment));
    // The ankle keeps its animated height above the real ground, along the (aligned) normal.
    const vec3 target = hit.point + normal[i] * height;
    offsets[i] = weight * std::min(target.y - a.y, r.max_raise);
    f.target = vec3(a.x + weight * (target.x - a.x), a.y, a.z + weight * (target.z - a.z));
  }
  // 2. The pelvis comes down by what the lower foot needs (smoothed like the offsets, each once).
  float drop = std::max(-r.max_drop, std::min({0.0f, offsets[0], offsets[1]}));
  if (context) {
    for (std::size_t i = 0; i < 2; ++i) offsets[i] = smooth(offsets[i], context->offsets[i], context->started, context->time_constant, dt);
    drop = smooth(drop, context->pelvis_drop, context->started, context->time_constant, dt);
    context->started = true;
  }
  for (std::size_t i = 0; i < 2; ++i) {
    out.feet[i].offset = offsets[i];
    out.feet[i].target.y = animated[i].y + offsets[i];
  }
  out.pelvis_drop = drop;
  if (drop != 0.0f) {
    const int parent = sk.parent(std::size_t(r.pelvis));
    const mat4& pm = parent < 0 ? pose.root : pose.model[std::size_t(parent)];
    pose.local[std::size_t(r.pelvis)].translation += glm::inverse(glm::mat3(pm)) * vec3(0.0f, drop, 0.0f);
    update_subtree(pose, r.pelvis);
  }

  // 3. Legs: two-bone IK to the targets, the knee kept in its animated plane.
  const quat pelvis_rotation = rotation_of(pose.model[std::size_t(r.pelvis)]);
  for (std::size_t i = 0; i < 2; ++i) {
    const Leg& leg = r.legs[i];
    const vec3 h = detail::position(pose, leg.hip), k = detail::position(pose, leg.knee), a = detail::position(pose, leg.ankle);
    const float length = glm::length(k - h) + glm::length(a - k);
    const vec3 line = a - h;
    const float ll = glm::dot(line, line);
    vec3 bend = k - h - (ll > 0.0f ? line * (glm::dot(k - h, line) / ll) : vec3(0.0f));
    if (!(glm::length(bend) > 1e-4f * length)) bend = pelvis_rotation * leg.knee_forward;
    TwoBoneRequest leg_ik;
    leg_ik.root = leg.hip, leg_ik.mid = leg.knee, leg_ik.tip = leg.ankle;
    leg_ik.target = out.feet[i].target;
    leg_ik.pole = k + glm::normalize(bend) * length;
    leg_ik.soften = r.soften;
    ANIMA_TRY(const TwoBoneResult solved, solve_two_bone(pose, leg_ik));
    out.feet[i].reached = solved.reached;
    // 4. The foot: its animated orientation, turned from up to the (aligned) ground normal.
    const quat want = rotation_between(kUp, normal[i]) * ankle_rotation[i];
    Transform& l = pose.local[std::size_t(leg.ankle)];
    l.rotation = glm::normalize(glm::conjugate(detail::parent_rotation(pose, leg.ankle)) * want);
    update_subtree(pose, leg.ankle);
  }
  return out;
}

}  // namespace anima::ik
