// Foot locking: lock where the foot lands, two-bone IK to hold it, release with a blend.
#include "anima/character/foot_lock.h"

#include <algorithm>
#include <cmath>

namespace anima::character {

namespace {

float ground_under(const ik::Ground* ground, const vec3& p) {
  if (!ground) return 0.0f;
  ik::RayHit hit;
  if (!ground->raycast(p + vec3(0.0f, 1.0f, 0.0f), vec3(0.0f, -1.0f, 0.0f), 1e4f, hit)) return std::nanf("");
  return hit.point.y;
}

quat rotation_of(const mat4& m) {
  return glm::normalize(glm::quat_cast(glm::mat3(glm::normalize(vec3(m[0])), glm::normalize(vec3(m[1])), glm::normalize(vec3(m[2])))));
}

// Model transforms of `joint` and everything below it, from their locals (parents come before
// children, so one pass in order does it).
void update_below(ik::Pose& pose, int joint) {
  const Skeleton& sk = *pose.skeleton;
  for (std::size_t j = static_cast<std::size_t>(joint); j < sk.joint_count(); ++j) {
    int p = static_cast<int>(j);
    while (p > joint) p = sk.parent(static_cast<std::size_t>(p));
    if (p != joint) continue;  // not below it
    const int parent = sk.parent(j);
    const mat4& pm = parent < 0 ? pose.root : pose.model[static_cast<std::size_t>(parent)];
    pose.model[j] = pm * pose.local[j].to_matrix();
  }
}

}  // namespace

Status lock_feet(ik::Pose& pose, const std::array<FootLockLeg, 2>& legs, const ik::Ground* ground,
                 const FootLockSettings& s, std::array<FootLockState, 2>& state, const vec3& forward, float dt) {
  using Hold = FootLockState::Hold;
  if (!s.enabled) return ok();
  for (int f = 0; f < 2; ++f) {
    const FootLockLeg& leg = legs[static_cast<std::size_t>(f)];
    FootLockState& st = state[static_cast<std::size_t>(f)];
    const mat4& ankle_m = pose.model[static_cast<std::size_t>(leg.ankle)];
    const vec3 ankle = vec3(ankle_m[3]);
    const vec3 toe = leg.toe >= 0 ? vec3(pose.model[static_cast<std::size_t>(leg.toe)][3]) : ankle;
    const vec3 foot = toe - ankle;  // the animated foot, ankle to toe (rigid: its orientation is kept)
    // Which points of the animated foot are down (a held point stays down up to release_height).
    const float ankle_above = ankle.y - ground_under(ground, ankle) - leg.planted_height;
    const float toe_above = leg.toe >= 0 ? toe.y - ground_under(ground, toe) - leg.toe_planted_height : 1e9f;
    const bool heel_down = ankle_above <= (st.hold == Hold::kHeel ? s.release_height : s.engage_height);
    const bool toe_down = toe_above <= (st.hold == Hold::kToe ? s.release_height : s.engage_height);
    switch (st.hold) {
      case Hold::kFree:
        if (st.weight > 0.0f) break;  // still blending back: land anew once free
        if (heel_down) {
          st.hold = Hold::kHeel;
          st.heel = ankle;
        } else if (toe_down) {
          st.hold = Hold::kToe;
          st.toe = toe;
        }
        break;
      case Hold::kHeel:
        if (!heel_down) {
          // The heel lifts: hold the toe where the held foot has it now.
          st.hold = toe_down && leg.toe >= 0 ? Hold::kToe : Hold::kFree;
          st.toe = st.heel + foot;
        }
        break;
      case Hold::kToe:
        if (!toe_down) st.hold = Hold::kFree;
        break;
    }
    // Too far from the animation: let go.
    if (st.hold == Hold::kHeel && std::hypot(ankle.x - st.heel.x, ankle.z - st.heel.z) > s.max_drift) st.hold = Hold::kFree;
    if (st.hold == Hold::kToe && std::hypot(toe.x - st.toe.x, toe.z - st.toe.z) > s.max_drift) st.hold = Hold::kFree;
    if (st.hold == Hold::kHeel) st.target = st.heel;
    if (st.hold == Hold::kToe) st.target = st.toe - foot;
    if (st.hold != Hold::kFree)
      st.weight = 1.0f;
    else if (st.weight > 0.0f)
      st.weight = s.release_s > 0.0f ? std::max(0.0f, st.weight - dt / s.release_s) : 0.0f;
    if (!(st.weight > 0.0f)) continue;
    // Hold it: the leg's IK to the target (the knee toward the facing), the foot's animated
    // orientation kept.
    const quat foot_world = rotation_of(ankle_m);
    ik::TwoBoneRequest r;
    r.root = leg.hip;
    r.mid = leg.knee;
    r.tip = leg.ankle;
    r.target = st.target;
    r.pole = vec3(pose.model[static_cast<std::size_t>(leg.knee)][3]) + forward;
    r.soften = 0.01f;
    r.weight = st.weight;
    ANIMA_TRY(const ik::TwoBoneResult solved, ik::solve_two_bone(pose, r));
    (void)solved;
    const int parent = pose.skeleton->parent(static_cast<std::size_t>(leg.ankle));
    const mat4& pm = parent < 0 ? pose.root : pose.model[static_cast<std::size_t>(parent)];
    Transform& local = pose.local[static_cast<std::size_t>(leg.ankle)];
    local.rotation = glm::normalize(glm::conjugate(rotation_of(pm)) * foot_world);
    update_below(pose, leg.ankle);
  }
  return ok();
}

}  // namespace anima::character
