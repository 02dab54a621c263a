// Walk and run cycles. Each key is designed in model space: a foot trajectory per leg (heel
// strike, flat stance, toe roll, swing), a pelvis path, counter-rotating spine and swinging arms;
// the legs are then fitted to the feet by analytic two-bone IK, so stance feet stay planted
// in world space exactly at the keys. Since every rest rotation is identity, a joint's local
// rotation is just inverse(global of parent) * global.

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "anima/procedural/humanoid.h"
#include "rig.h"

namespace anima::procedural {
namespace {
using namespace detail;

constexpr float kPi = std::numbers::pi_v<float>;

struct GaitParams {
  const char* name;
  float speed_mps, cycle_s;  // for the 1.8 m reference
  float stance;              // fraction of the cycle each foot is down
  float heel_strike_end;     // foot phase where the heel pivot ends (foot flat)
  float roll_start;          // foot phase where the heel starts to rise (toe roll)
  float pitch_land_rad;      // foot pitch at touchdown (negative: toes up)
  float pitch_off_rad;       // foot pitch at lift-off (heel up)
  float lift_m, lift_peak;   // swing clearance of the ball and where in the swing it peaks
  float hip_drop_m, bob_m, bob_sign;  // bob_sign +1: highest at mid-stance (walk), -1 (run)
  float sway_m, pelvis_yaw_rad, pelvis_roll_rad, chest_counter;
  float lean_rad;
  float arm_swing_rad, arm_bias_rad, arm_abduct_rad, elbow_rad, elbow_swing_rad, finger_curl_rad;
  float foot_inset_m;        // feet placed this much closer to the midline than the hip joints
  float keys_per_s;
};

GaitParams walk_params() {
  return {"walk", 1.4f, 1.1f, 0.6f, 0.08f, 0.36f, glm::radians(-14.0f), glm::radians(50.0f), 0.07f, 0.45f,
          0.015f, 0.018f, 1.0f, 0.025f, glm::radians(5.0f), glm::radians(4.0f), 1.0f, glm::radians(3.0f),
          glm::radians(18.0f), glm::radians(2.0f), glm::radians(7.0f), glm::radians(14.0f), glm::radians(12.0f),
          glm::radians(15.0f), 0.01f, 30.0f};
}

GaitParams run_params() {
  return {"run", 3.5f, 0.7f, 0.38f, 0.03f, 0.17f, glm::radians(-6.0f), glm::radians(45.0f), 0.20f, 0.38f,
          0.05f, 0.03f, -1.0f, 0.012f, glm::radians(8.0f), glm::radians(3.0f), 1.0f, glm::radians(10.0f),
          glm::radians(35.0f), glm::radians(5.0f), glm::radians(8.0f), glm::radians(85.0f), glm::radians(15.0f),
          glm::radians(55.0f), 0.035f, 60.0f};
}

// Lengths and times of one gait for one rig.
struct GaitSetup {
  GaitParams p;
  const Rig* rig = nullptr;
  float speed = 0, cycle = 0, stride = 0;
  float plant_offset = 0;  // ball position along z at mid-stance, relative to its rest position
};

float smooth(float x) {
  x = std::clamp(x, 0.0f, 1.0f);
  return x * x * (3.0f - 2.0f * x);
}

float frac(float x) { return x - std::floor(x); }

quat pitch(float a) { return glm::angleAxis(a, vec3(1, 0, 0)); }
quat yaw(float a) { return glm::angleAxis(a, vec3(0, 1, 0)); }
quat roll(float a) { return glm::angleAxis(a, vec3(0, 0, 1)); }
const vec3& at(const Rig& rig, int j) { return rig.model[static_cast<std::size_t>(j)]; }

struct FootTarget {
  vec3 ankle;        // root-relative
  float pitch = 0;   // foot rotation about +x (positive: heel up)
  float toe_follow = 1;  // 0: toe segment flat on the ground, 1: aligned with the foot
  bool stance = true;
};

// Foot trajectory at foot phase s in [0, 1) (0 = touchdown). Designed in a world frame where the
// root is at z = stride * s, so "planted" means constant world z; returned relative to the root.
FootTarget foot_target(const GaitSetup& g, const Limb& limb, float s) {
  const Rig& rig = *g.rig;
  const GaitParams& p = g.p;
  const vec3 ankle_rest = at(rig, limb.foot);
  const vec3 ball_rest = at(rig, limb.toe);
  const vec3 heel_rest = ankle_rest + rig.heel_offset;
  const vec3 heel_to_ball = ball_rest - heel_rest;
  const float x = ball_rest.x - limb.side * p.foot_inset_m * rig.scale;
  const float plant_z = g.stride * p.stance * 0.5f + ball_rest.z + g.plant_offset;
  const float heel_z = plant_z - heel_to_ball.z;
  const vec3 planted(x, ball_rest.y, plant_z);

  FootTarget t;
  vec3 ball;
  if (s < p.heel_strike_end) {  // pivot about the heel until the sole is flat
    t.pitch = p.pitch_land_rad * (1.0f - smooth(s / p.heel_strike_end));
    ball = vec3(x, heel_rest.y, heel_z) + pitch(t.pitch) * heel_to_ball;
  } else if (s < p.roll_start) {  // flat
    ball = planted;
  } else if (s < p.stance) {  // pivot about the ball, heel rising
    const float e = (s - p.roll_start) / (p.stance - p.roll_start);
    t.pitch = p.pitch_off_rad * e * e;
    t.toe_follow = 0.0f;
    ball = planted;
  } else {  // swing to the next touchdown, one stride ahead
    const float u = (s - p.stance) / (1.0f - p.stance);
    const float e = smooth(u);
    t.stance = false;
    const vec3 land = vec3(x, heel_rest.y, heel_z + g.stride) + pitch(p.pitch_land_rad) * heel_to_ball;
    ball = glm::mix(planted, land, e);
    const float shape = std::log(0.5f) / std::log(p.lift_peak);  // sin(pi u^shape) peaks at lift_peak
    ball.y += p.lift_m * rig.scale * std::sin(kPi * std::pow(u, shape));
    t.pitch = glm::mix(p.pitch_off_rad, p.pitch_land_rad, e);
    t.toe_follow = e;
  }
  t.ankle = ball - pitch(t.pitch) * (ball_rest - ankle_rest);
  t.ankle.z -= g.stride * s;
  return t;
}

struct Pelvis {
  vec3 position;  // root-relative
  quat rotation;
  float yaw = 0;
};

Pelvis pelvis_design(const GaitSetup& g, float phase) {
  const GaitParams& p = g.p;
  const Rig& rig = *g.rig;
  const float mid_stance = p.stance * 0.5f;  // of the left foot
  Pelvis pel;
  const float y = at(rig, kHips).y - p.hip_drop_m * rig.scale +
                  p.bob_sign * p.bob_m * rig.scale * std::cos(4.0f * kPi * (phase - mid_stance));
  const float side = std::cos(2.0f * kPi * (phase - mid_stance));  // +1: over the left foot
  pel.position = vec3(p.sway_m * rig.scale * side, y, 0.0f);
  pel.yaw = -p.pelvis_yaw_rad * std::cos(2.0f * kPi * phase);  // left hip forward at left touchdown
  pel.rotation = yaw(pel.yaw) * roll(p.pelvis_roll_rad * side) * pitch(p.lean_rad * 0.4f);
  return pel;
}

// Highest pelvis height at which the legs on the ground still reach their ankle targets with a
// slightly bent knee. Swing legs do not limit it: in the air the IK may pull the foot along the
// leg (the run's flight phase lifts the pelvis above what the trailing and leading feet allow).
float reachable_hips_y(const GaitSetup& g, const Pelvis& pel, const std::array<FootTarget, 2>& feet) {
  const Rig& rig = *g.rig;
  const float reach = (rig.thigh_m + rig.shin_m) * 0.996f;
  float best = pel.position.y;
  for (std::size_t k = 0; k < 2; ++k) {
    if (!feet[k].stance) continue;
    const vec3 offset = pel.rotation * (at(rig, kLimbs[k].upper_leg) - at(rig, kHips));
    const vec3 a = feet[k].ankle;
    const vec2 h(a.x - (pel.position.x + offset.x), a.z - (pel.position.z + offset.z));
    const float h2 = glm::dot(h, h);
    const float dy = h2 < reach * reach ? std::sqrt(reach * reach - h2) : 0.0f;
    best = std::min(best, a.y + dy - offset.y);
  }
  return best;
}

std::array<FootTarget, 2> feet_at(const GaitSetup& g, float phase) {
  return {foot_target(g, kLimbs[0], frac(phase)), foot_target(g, kLimbs[1], frac(phase + 0.5f))};
}

// Places the stance so that the pelvis needs to drop least below its designed path.
float best_plant_offset(GaitSetup g) {
  float best_offset = 0.0f, best_drop = 1e9f;
  for (int i = -40; i <= 40; ++i) {
    g.plant_offset = static_cast<float>(i) * 0.005f * g.rig->scale;
    float worst = 0.0f;
    for (int k = 0; k < 64; ++k) {
      const float phase = static_cast<float>(k) / 64.0f;
      const Pelvis pel = pelvis_design(g, phase);
      worst = std::max(worst, pel.position.y - reachable_hips_y(g, pel, feet_at(g, phase)));
    }
    if (worst < best_drop) best_drop = worst, best_offset = g.plant_offset;
  }
  return best_offset;
}

// Rotation taking direction a to direction b (both unit) about their common normal.
quat rotation_between(const vec3& a, const vec3& b) {
  const vec3 axis = glm::cross(a, b);
  const float s = glm::length(axis);
  if (s < 1e-7f) return quat(1, 0, 0, 0);
  return glm::angleAxis(std::atan2(s, glm::dot(a, b)), axis / s);
}

// Rotation taking the orthonormal frame (rest_axis, rest_ref) onto (axis, ref); refs need not be
// orthogonal to their axes.
quat frame_rotation(vec3 rest_axis, vec3 rest_ref, vec3 axis, vec3 ref) {
  auto frame = [](vec3 a, vec3 r) {
    a = glm::normalize(a);
    r = glm::normalize(r - glm::dot(r, a) * a);
    return glm::mat3(a, r, glm::cross(a, r));
  };
  return glm::normalize(glm::quat_cast(frame(axis, ref) * glm::transpose(frame(rest_axis, rest_ref))));
}

struct LegRotations {
  quat thigh, shin;
};

// Two-bone IK with the knee bending towards `pole`; legs point along -y in the rest pose.
LegRotations solve_leg(vec3 hip, vec3 ankle, vec3 pole, float l1, float l2) {
  const vec3 d = ankle - hip;
  const float len = glm::length(d);
  const vec3 u = len > 1e-6f ? d / len : vec3(0, -1, 0);
  const float dist = std::clamp(len, std::abs(l1 - l2) + 1e-4f, (l1 + l2) * 0.9999f);
  const float cos_a = std::clamp((l1 * l1 + dist * dist - l2 * l2) / (2.0f * l1 * dist), -1.0f, 1.0f);
  const float sin_a = std::sqrt(1.0f - cos_a * cos_a);
  vec3 p = pole - glm::dot(pole, u) * u;
  if (glm::length(p) < 1e-4f) p = glm::cross(u, vec3(1, 0, 0));
  p = glm::normalize(p);
  const vec3 knee = hip + l1 * (cos_a * u + sin_a * p);
  const vec3 b1 = glm::normalize(knee - hip);
  const vec3 b2 = glm::normalize(hip + dist * u - knee);
  LegRotations r;
  r.thigh = frame_rotation(vec3(0, -1, 0), vec3(0, 0, 1), b1, p);
  r.shin = glm::normalize(rotation_between(b1, b2) * r.thigh);
  return r;
}

struct Key {
  std::array<quat, kJointCount> global;
  vec3 root, hips;
};

Key pose_at(const GaitSetup& g, float phase, float hips_y) {
  const GaitParams& p = g.p;
  const Rig& rig = *g.rig;
  Key key;
  key.global.fill(quat(1, 0, 0, 0));
  key.root = vec3(0.0f, 0.0f, g.stride * phase);
  phase = frac(phase);
  Pelvis pel = pelvis_design(g, phase);
  pel.position.y = hips_y;
  key.hips = pel.position;
  const float counter = -pel.yaw * p.chest_counter;
  auto& G = key.global;
  G[kHips] = pel.rotation;
  G[kSpine] = yaw(pel.yaw * 0.3f) * pitch(p.lean_rad * 0.7f);
  G[kChest] = yaw(counter) * pitch(p.lean_rad);
  G[kNeck] = yaw(counter * 0.4f) * pitch(p.lean_rad * 0.5f);
  G[kHead] = pitch(-p.lean_rad * 0.2f);
  G[kHeadEnd] = G[kHead];

  const auto feet = feet_at(g, phase);
  const vec3 hips_model = pel.position;  // root-relative == model space minus root motion
  for (std::size_t k = 0; k < 2; ++k) {
    const Limb& l = kLimbs[k];
    const float s = frac(phase + 0.5f * static_cast<float>(k));
    // Legs.
    const vec3 hip = hips_model + pel.rotation * (at(rig, l.upper_leg) - at(rig, kHips));
    const LegRotations leg = solve_leg(hip, feet[k].ankle, pel.rotation * vec3(0, 0, 1), rig.thigh_m, rig.shin_m);
    G[static_cast<std::size_t>(l.upper_leg)] = leg.thigh;
    G[static_cast<std::size_t>(l.lower_leg)] = leg.shin;
    const quat foot = pitch(feet[k].pitch);
    G[static_cast<std::size_t>(l.foot)] = foot;
    G[static_cast<std::size_t>(l.toe)] = glm::slerp(quat(1, 0, 0, 0), foot, feet[k].toe_follow);
    // Arms swing opposite to the leg of the same side (back when that leg is forward at s = 0).
    const float swing = -std::cos(2.0f * kPi * s);
    const float arm_forward = p.arm_bias_rad + p.arm_swing_rad * swing;
    const quat hang = roll(l.side * (p.arm_abduct_rad - (kPi * 0.5f - rig.arm_angle_rad)));
    const quat upper = G[kChest] * pitch(-arm_forward) * hang;
    const vec3 hinge = glm::normalize(glm::cross(rig.arm_dir(l.side), vec3(0, 0, 1)));
    const float elbow = p.elbow_rad + p.elbow_swing_rad * (0.5f + 0.5f * swing);
    G[static_cast<std::size_t>(l.shoulder)] = G[kChest];
    G[static_cast<std::size_t>(l.upper_arm)] = upper;
    G[static_cast<std::size_t>(l.lower_arm)] = upper * glm::angleAxis(elbow, hinge);
    const quat hand = G[static_cast<std::size_t>(l.lower_arm)] * glm::angleAxis(glm::radians(8.0f), hinge);
    G[static_cast<std::size_t>(l.hand)] = hand;
    G[static_cast<std::size_t>(l.fingers)] = hand * glm::angleAxis(p.finger_curl_rad, hinge);
    G[static_cast<std::size_t>(l.thumb)] = hand * glm::angleAxis(p.finger_curl_rad * 0.5f, hinge);
  }
  return key;
}

// Pelvis height per key of a cycle of n keys: the designed bob, lowered where a leg could not
// reach its foot. Lowering uses a cyclic min filter followed by a box filter of the same width,
// which stays at or below the reachable height everywhere while removing the kinks of a plain min.
std::vector<float> cycle_hips_heights(const GaitSetup& g, int n) {
  const auto nu = static_cast<std::size_t>(n);
  std::vector<float> reach(nu), eroded(nu), hips_y(nu);
  for (std::size_t i = 0; i < nu; ++i) {
    const float phase = static_cast<float>(i) / static_cast<float>(n);
    reach[i] = reachable_hips_y(g, pelvis_design(g, phase), feet_at(g, phase));
  }
  const int w = std::max(1, n / 16);
  auto wrap = [&](int i) { return static_cast<std::size_t>(((i % n) + n) % n); };
  for (int i = 0; i < n; ++i) {
    float m = reach[wrap(i)];
    for (int k = -w; k <= w; ++k) m = std::min(m, reach[wrap(i + k)]);
    eroded[static_cast<std::size_t>(i)] = m;
  }
  for (int i = 0; i < n; ++i) {
    float sum = 0.0f;
    for (int k = -w; k <= w; ++k) sum += eroded[wrap(i + k)];
    hips_y[static_cast<std::size_t>(i)] = sum / static_cast<float>(2 * w + 1);
  }
  return hips_y;
}

GaitSetup gait_setup(Gait gait, const Rig& rig) {
  GaitSetup g;
  g.p = gait == Gait::kWalk ? walk_params() : run_params();
  g.rig = &rig;
  // Dynamic similarity (equal Froude number): time scales with sqrt(size), lengths with size.
  const float time_scale = std::sqrt(rig.scale);
  g.speed = g.p.speed_mps * time_scale;
  g.cycle = g.p.cycle_s * time_scale;
  g.stride = g.speed * g.cycle;
  g.plant_offset = best_plant_offset(g);
  return g;
}

// Appends a key (global rotations, root and hips translations) to a clip at `time`.
void append_key(Clip& clip, const Key& key, float time) {
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const int parent = kJointParents[j];
    quat local = parent < 0 ? key.global[j] : glm::inverse(key.global[static_cast<std::size_t>(parent)]) * key.global[j];
    local = glm::normalize(local);
    auto& values = clip.joints[j].rotation.values;
    if (!values.empty() && glm::dot(values.back(), local) < 0.0f) local = -local;  // keep the hemisphere
    clip.joints[j].rotation.times.push_back(time);
    values.push_back(local);
  }
  for (auto [joint, value] : {std::pair{kRoot, key.root}, std::pair{kHips, key.hips}}) {
    auto& track = clip.joints[static_cast<std::size_t>(joint)].translation;
    track.times.push_back(time);
    track.values.push_back(value);
  }
}

// A foot of a start or stop key: the ankle in world space (the clip's frame at its first key),
// its pitch, how far the toe follows, whether it bears weight.
struct StepFoot {
  vec3 ankle;
  float pitch = 0.0f, toe_follow = 1.0f;
  bool stance = true;
};

// A key between the rest pose (w = 0) and a cycle key (w = 1, root-relative): the upper body and
// pelvis blended, the legs fitted to the feet by IK, the pelvis lowered where a stance leg could
// not reach.
Key step_key(const GaitSetup& g, const Key& cycle, float w, const vec3& root, const std::array<StepFoot, 2>& feet) {
  const Rig& rig = *g.rig;
  Key key;
  for (std::size_t j = 0; j < kJointCount; ++j) key.global[j] = glm::slerp(quat(1, 0, 0, 0), cycle.global[j], w);
  key.root = root;
  Pelvis pel;
  pel.rotation = key.global[kHips];
  pel.position = glm::mix(at(rig, kHips), cycle.hips, w);
  std::array<FootTarget, 2> targets;
  for (std::size_t k = 0; k < 2; ++k) {
    targets[k].ankle = feet[k].ankle - root;
    targets[k].stance = feet[k].stance;
  }
  // Lowered where a stance leg could not reach, fading out toward the cycle's own key (whose
  // height already is the cycle's reachable one), so that the ends meet the cycle exactly.
  const float designed = pel.position.y;
  pel.position.y = glm::mix(std::min(designed, reachable_hips_y(g, pel, targets)), designed, w);
  key.hips = pel.position;
  for (std::size_t k = 0; k < 2; ++k) {
    const Limb& l = kLimbs[k];
    const vec3 hip = pel.position + pel.rotation * (at(rig, l.upper_leg) - at(rig, kHips));
    const LegRotations leg = solve_leg(hip, targets[k].ankle, pel.rotation * vec3(0, 0, 1), rig.thigh_m, rig.shin_m);
    key.global[static_cast<std::size_t>(l.upper_leg)] = leg.thigh;
    key.global[static_cast<std::size_t>(l.lower_leg)] = leg.shin;
    const quat foot = pitch(feet[k].pitch);
    key.global[static_cast<std::size_t>(l.foot)] = foot;
    key.global[static_cast<std::size_t>(l.toe)] = glm::slerp(quat(1, 0, 0, 0), foot, feet[k].toe_follow);
  }
  return key;
}

Clip new_clip(const char* name, float duration) {
  Clip clip;
  clip.name = name;
  clip.duration_s = duration;
  clip.joints.resize(kJointCount);
  for (JointTrack& t : clip.joints) t.rotation.interpolation = Interpolation::kLinear;
  return clip;
}

}  // namespace

Result<LocomotionCycle> make_locomotion_cycle(Gait gait, const HumanoidOptions& options) {
  ANIMA_CHECK(validate(options));
  const Rig rig = make_rig(options.height_m);
  const GaitSetup g = gait_setup(gait, rig);

  const int n = std::max(8, static_cast<int>(std::lround(g.cycle * g.p.keys_per_s)));
  const auto nu = static_cast<std::size_t>(n);
  const std::vector<float> hips_y = cycle_hips_heights(g, n);

  LocomotionCycle out;
  out.speed_mps = g.speed;
  out.stride_m = g.stride;
  out.stance_fraction = g.p.stance;
  out.clip = new_clip(g.p.name, g.cycle);
  Clip& clip = out.clip;
  for (std::size_t i = 0; i <= nu; ++i) {
    const float phase = static_cast<float>(i) / static_cast<float>(n);
    const float time = i == nu ? g.cycle : g.cycle * phase;
    append_key(clip, pose_at(g, phase, hips_y[i % nu]), time);
  }
  // The root's last key is exactly one stride ahead of its first.
  clip.joints[kRoot].translation.values.back() = clip.joints[kRoot].translation.values.front() + vec3(0, 0, g.stride);
  return out;
}

Result<Clip> make_locomotion_start(const HumanoidOptions& options) {
  ANIMA_CHECK(validate(options));
  const Rig rig = make_rig(options.height_m);
  const GaitSetup g = gait_setup(Gait::kWalk, rig);
  const GaitParams& p = g.p;
  const int n = std::max(8, static_cast<int>(std::lround(g.cycle * p.keys_per_s)));
  // The cycle at phase 0 (left touchdown), root-relative.
  Key end = pose_at(g, 0.0f, cycle_hips_heights(g, n)[0]);
  const auto cyc = feet_at(g, 0.0f);
  const Limb& L = kLimbs[0];
  const Limb& R = kLimbs[1];
  // The right foot stays planted on its ball, where it stands at rest, rolling up to its pitch
  // in the cycle; the root travels so that the cycle has the ball there at the end.
  const vec3 ball_rest_r = at(rig, R.toe), ankle_rest_r = at(rig, R.foot);
  const float pitch_r = cyc[1].pitch;
  const vec3 ball_end_rel = cyc[1].ankle + pitch(pitch_r) * (ball_rest_r - ankle_rest_r);
  const vec3 root_end(ball_rest_r.x - ball_end_rel.x, 0.0f, ball_rest_r.z - ball_end_rel.z);
  // Uniform acceleration from rest to the cycle's speed: the root covers root_end.z in 2 z / v.
  const float duration = std::clamp(2.0f * root_end.z / g.speed, 0.3f, 1.2f);
  Clip clip = new_clip("walk_start", duration);
  const int keys = std::max(8, static_cast<int>(std::lround(duration * p.keys_per_s)));
  const vec3 left_from = at(rig, L.foot), left_to = cyc[0].ankle + root_end;
  for (int i = 0; i <= keys; ++i) {
    const float u = static_cast<float>(i) / static_cast<float>(keys);
    const float e = smooth(u);
    const vec3 root(root_end.x * u * u, 0.0f, root_end.z * u * u);
    std::array<StepFoot, 2> feet;
    // Left: lifted from rest and put down where the cycle lands it, heel first.
    feet[0].ankle = glm::mix(left_from, left_to, e) + vec3(0.0f, p.lift_m * rig.scale * std::sin(kPi * u), 0.0f);
    feet[0].pitch = glm::mix(0.0f, cyc[0].pitch, e);
    feet[0].toe_follow = 1.0f;
    feet[0].stance = u <= 0.0f || u >= 1.0f;
    // Right: on its ball, the heel rising.
    feet[1].pitch = pitch_r * e;
    feet[1].ankle = ball_rest_r - pitch(feet[1].pitch) * (ball_rest_r - ankle_rest_r);
    feet[1].toe_follow = 0.0f;
    append_key(clip, step_key(g, end, e, root, feet), duration * u);
  }
  return clip;
}

Result<Clip> make_locomotion_stop(const HumanoidOptions& options) {
  ANIMA_CHECK(validate(options));
  const Rig rig = make_rig(options.height_m);
  const GaitSetup g = gait_setup(Gait::kWalk, rig);
  const GaitParams& p = g.p;
  const int n = std::max(8, static_cast<int>(std::lround(g.cycle * p.keys_per_s)));
  // The cycle at phase 0.5 (right touchdown), root-relative (its root back at 0).
  // The pelvis height at phase 0.5, between the cycle's keys as the clip plays it.
  const std::vector<float> hips_y = cycle_hips_heights(g, n);
  const float at_half = 0.5f * static_cast<float>(n);
  const auto k0 = static_cast<std::size_t>(std::floor(at_half));
  const float f = at_half - static_cast<float>(k0);
  Key start = pose_at(g, 0.5f, hips_y[k0 % hips_y.size()] * (1.0f - f) + hips_y[(k0 + 1) % hips_y.size()] * f);
  start.root = vec3(0.0f);
  const auto cyc = feet_at(g, 0.5f);
  const Limb& L = kLimbs[0];
  const Limb& R = kLimbs[1];
  // The right foot lands on its heel and stays there, rolling flat; the root travels on until
  // the rest pose has that heel under it.
  const vec3 heel = rig.heel_offset;
  const vec3 heel_w = cyc[1].ankle + pitch(cyc[1].pitch) * heel;
  const vec3 heel_rest_r = at(rig, R.foot) + heel;
  const vec3 root_end(heel_w.x - heel_rest_r.x, 0.0f, heel_w.z - heel_rest_r.z);
  // Uniform deceleration from the cycle's speed to rest.
  const float duration = std::clamp(2.0f * root_end.z / g.speed, 0.3f, 1.2f);
  Clip clip = new_clip("walk_stop", duration);
  const int keys = std::max(8, static_cast<int>(std::lround(duration * p.keys_per_s)));
  const float flat_s = p.heel_strike_end * g.cycle;  // the heel pivot's time in the cycle
  const vec3 left_from = cyc[0].ankle, left_to = at(rig, L.foot) + root_end;
  for (int i = 0; i <= keys; ++i) {
    const float u = static_cast<float>(i) / static_cast<float>(keys);
    const float e = smooth(u);
    const vec3 root(root_end.x * (2.0f * u - u * u), 0.0f, root_end.z * (2.0f * u - u * u));
    std::array<StepFoot, 2> feet;
    // Right: pivots about its heel until flat.
    feet[1].pitch = cyc[1].pitch * (1.0f - smooth(duration * u / flat_s));
    feet[1].ankle = heel_w - pitch(feet[1].pitch) * heel;
    // Left: leaves from its toe roll and comes down beside the right, flat.
    feet[0].ankle = glm::mix(left_from, left_to, e) + vec3(0.0f, p.lift_m * rig.scale * std::sin(kPi * u), 0.0f);
    feet[0].pitch = glm::mix(cyc[0].pitch, 0.0f, e);
    feet[0].toe_follow = e;
    feet[0].stance = u <= 0.0f || u >= 1.0f;
    append_key(clip, step_key(g, start, 1.0f - e, root, feet), duration * u);
  }
  return clip;
}

}  // namespace anima::procedural
