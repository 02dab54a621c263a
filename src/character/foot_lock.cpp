// Foot locking: lock where the foot lands, two-bone IK to hold it, release with a blend.
#include "anima/character/foot_lock.h"

#include <algorithm>
#include <cmath>

namespace anima::character {

namespace {

// A held ankle this much further from the hip than the animation's, and beyond the leg's
// length, is out of reach: the IK would leave it short and the foot would be dragged.
constexpr float kReachMargin = 0.02f;

// A heel-held foot whose toe the animation puts this far below its planted height rolls over
// the toe.
constexpr float kToeBelow = 0.003f;

// Letting go of a foot this far (horizontally) from its animation lifts it the full step height.
constexpr float kFullLiftGap = 0.1f;

// How high above the way back a foot being let go is carried now.
float release_lift(const FootLockState& st) { return st.lift * std::sin(3.14159265f * (1.0f - st.weight)); }

// Where a foot being let go is carried: from its last held target to the animated ankle along
// an arc st.lift high, by how far the release has come (1 - weight).
float release_along(float weight) {
  const float u = 1.0f - weight;
  return u * u * (3.0f - 2.0f * u);
}
vec3 release_point(const FootLockState& st, const vec3& ankle) {
  return glm::mix(st.target, ankle, release_along(st.weight)) + vec3(0.0f, release_lift(st), 0.0f);
}

// The foot's heading: the yaw of its ankle-to-toe direction (0 = +z).
float foot_yaw(const vec3& foot) {
  return std::abs(foot.x) + std::abs(foot.z) > 1e-6f ? std::atan2(foot.x, foot.z) : 0.0f;
}

float wrap_angle(float a) {
  constexpr float kTwoPi = 6.28318531f;
  a = std::fmod(a + 3.14159265f, kTwoPi);
  return (a < 0.0f ? a + kTwoPi : a) - 3.14159265f;
}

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
    const bool was_held = st.hold != Hold::kFree;
    const vec3 animated_foot = toe - ankle;  // ankle to toe (rigid: its animated shape is kept)
    const float animated_yaw = foot_yaw(animated_foot);
    // A held foot keeps the yaw it landed with while the body turns over it (the leg twists);
    // the release blends that twist away with the weight.
    if (st.hold != Hold::kFree) st.twist = wrap_angle(st.yaw - animated_yaw);
    const quat twist = glm::angleAxis(st.hold != Hold::kFree ? st.twist : st.twist * (1.0f - release_along(st.weight)), vec3(0.0f, 1.0f, 0.0f));
    const vec3 foot = twist * animated_foot;
    // Which points of the animated foot are down (a held point stays down up to release_height).
    const float ankle_above = ankle.y - ground_under(ground, ankle) - leg.planted_height;
    const float toe_above = leg.toe >= 0 ? toe.y - ground_under(ground, toe) - leg.toe_planted_height : 1e9f;
    const bool heel_down = ankle_above <= (st.hold == Hold::kHeel ? s.release_height : s.engage_height);
    const bool toe_down = toe_above <= (st.hold == Hold::kToe ? s.release_height : s.engage_height);
    switch (st.hold) {
      case Hold::kFree: {
        // Still on the way back: a step lands when it arrives; a foot let go because the
        // animation lifted it may land again on the way (a stop puts it down early), where it is
        // shown now.
        if (st.weight > 0.0f && st.stepping) break;
        const vec3 shown = st.weight > 0.0f ? release_point(st, ankle) - ankle : vec3(0.0f);
        if (heel_down) {
          st.hold = Hold::kHeel;
          st.heel = ankle + vec3(shown.x, 0.0f, shown.z);
        } else if (toe_down) {
          st.hold = Hold::kToe;
          st.toe = toe + vec3(shown.x, 0.0f, shown.z);
        }
        st.yaw = animated_yaw;
        st.twist = 0.0f;
        break;
      }
      case Hold::kHeel:
        if (!heel_down) {
          // The heel lifts: hold the toe where the held foot has it now.
          st.hold = toe_down && leg.toe >= 0 ? Hold::kToe : Hold::kFree;
          st.toe = st.heel + foot;
        } else if (leg.toe >= 0) {
          // The animation pitches the foot toe-down about the held heel (a blend into a stride):
          // the toe would go into the ground and sweep back. Roll over the toe instead: hold it
          // where it meets the ground, and let the heel rise.
          vec3 held_toe = st.heel + foot;
          const float floor = ground_under(ground, held_toe) + leg.toe_planted_height;
          if (held_toe.y < floor - kToeBelow) {
            held_toe.y = floor;
            st.hold = Hold::kToe;
            st.toe = held_toe;
          }
        }
        break;
      case Hold::kToe:
        if (!toe_down) st.hold = Hold::kFree;
        break;
    }
    // Too far from the animation, out of the leg's reach (the body moved on over it) or twisted
    // too far (the body turned over it): step.
    const vec3 hip = vec3(pose.model[static_cast<std::size_t>(leg.hip)][3]);
    const vec3 knee = vec3(pose.model[static_cast<std::size_t>(leg.knee)][3]);
    // (Out of reach counts where the animation itself keeps the leg shorter: a run's stance leg
    // straightens on its own.)
    const float reach = std::max(glm::length(knee - hip) + glm::length(ankle - knee), glm::length(ankle - hip) + kReachMargin);
    // One foot steps at a time (no hops): a drifted or twisted foot waits while the other is
    // on its way; one out of reach cannot be held, so it goes anyway.
    const FootLockState& other = state[static_cast<std::size_t>(1 - f)];
    const bool other_moving = other.hold == Hold::kFree && other.weight > 0.0f;
    const bool twisted = std::abs(st.twist) > s.max_twist_rad;
    const float from_animation = st.hold == Hold::kHeel ? std::hypot(ankle.x - st.heel.x, ankle.z - st.heel.z)
                                                       : std::hypot(toe.x - st.toe.x, toe.z - st.toe.z);
    const vec3 held_ankle = st.hold == Hold::kHeel ? st.heel : st.toe - foot;
    const bool drifted = st.hold != Hold::kFree && (glm::length(held_ankle - hip) > reach ||
                                                    (!other_moving && (from_animation > s.max_drift || twisted)));
    if (drifted) st.hold = Hold::kFree;
    if (was_held && st.hold == Hold::kFree) {
      // Let go: the foot is carried from where it was held to the animation's along an arc, as
      // high as the gap between them asks (a foot the animation lifts at once needs none; one
      // left far behind steps over the ground instead of sweeping it). A drift is a step.
      const float gap = std::hypot(ankle.x - st.target.x, ankle.z - st.target.z);
      st.lift = s.step_height * std::min(1.0f, gap / kFullLiftGap);
      st.stepping = drifted && s.step_s > 0.0f;
    }
    if (st.hold == Hold::kHeel) st.target = st.heel;
    if (st.hold == Hold::kToe) st.target = st.toe - foot;
    if (st.hold != Hold::kFree) {
      st.weight = 1.0f;
      st.stepping = false;
    } else if (st.weight > 0.0f) {
      const float duration = st.stepping ? s.step_s : s.release_s;
      st.weight = duration > 0.0f ? std::max(0.0f, st.weight - dt / duration) : 0.0f;
    }
    if (!(st.weight > 0.0f)) {
      st.stepping = false;
      continue;
    }
    // Held: the target. Letting go: the ankle carried from where it was held to the animation's
    // (which may be moving), at full IK weight until it arrives.
    vec3 target = st.hold == Hold::kFree ? release_point(st, ankle) : st.target;
    if (st.hold == Hold::kFree && leg.toe >= 0) {
      // The toe clears the ground by the arc's height too (the foot turning back to its
      // animated heading, or pitched toe-down, would drag it).
      const vec3 shown_toe = target + twist * animated_foot;
      const float clear = ground_under(ground, shown_toe) + leg.toe_planted_height + release_lift(st);
      if (shown_toe.y < clear) target.y += clear - shown_toe.y;
    }
    const float weight = 1.0f;
    // Hold it: the leg's IK to the target (the knee toward the facing), the foot's animated
    // orientation kept.
    const quat foot_world = (st.hold != Hold::kFree ? glm::angleAxis(st.twist, vec3(0.0f, 1.0f, 0.0f)) : twist) * rotation_of(ankle_m);
    ik::TwoBoneRequest r;
    r.root = leg.hip;
    r.mid = leg.knee;
    r.tip = leg.ankle;
    r.target = target;
    r.pole = vec3(pose.model[static_cast<std::size_t>(leg.knee)][3]) + forward;
    r.soften = 0.01f;
    r.weight = weight;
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
