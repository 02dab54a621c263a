// Procedural get-up clips: key poses of a few body angles (torso, thigh, shin, foot, arm pitch
// about the side axis, arm adduction, neck), interpolated by Catmull-Rom so the motion flows
// through the key poses instead of stopping at each, sampled at 30 Hz into joint rotations.
//
// Angles are pitches about +x (the character's left) in model space, in degrees: for the torso
// a positive angle tips the head forward (+z); for a limb segment, hanging straight down at 0,
// a positive angle swings its far end backward (-z). All rest rotations are identity, so each
// joint's local rotation is its segment's pitch minus its parent segment's.
#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <vector>

#include "anima/procedural/humanoid.h"
#include "rig.h"

namespace anima::procedural {

namespace {

using namespace detail;

constexpr float kFree = 1e9f;  // a foot or hand position that is not planted

struct KeyPose {
  float t;                   // seconds (for 1.8 m; scaled by sqrt(height / 1.8))
  float root_z, hips_y;      // metres for 1.8 m: where the root has moved, the hips' height
  float torso, thigh, shin, foot;
  float arm, arm_adduct;     // arm pitch; 0 the A-pose's 45 degrees out, 1 alongside the body
  float neck;
  // Planted feet: the toes flat on the ground with the toe joints (the balls of the feet) at this
  // z (root frame, metres for 1.8 m), each foot pivoting there at the pitch above (0: flat,
  // > 0: heel up); the leg angles are then solved (two-bone, knees forward). kFree: the angles
  // above.
  float feet_z = kFree;
  // Planted hands: -1 ahead of the shoulders, +1 behind, fingertips on the ground; the arm pitch
  // is then solved. 0: the angle above.
  float hands = 0.0f;
};

// Lying on the front, head toward +z, arms out past the head: hands pushed in beside the chest,
// up onto all fours with the toes tucked under, hips pushed back over the feet into a squat on
// the toes, heels down, stand.
constexpr std::array<KeyPose, 7> kFromFront = {{
    {0.0f, 0.0f, 0.12f, 90.0f, 90.0f, 90.0f, 130.0f, -90.0f, 0.0f, 0.0f},
    {0.5f, 0.0f, 0.14f, 78.0f, 88.0f, 90.0f, 130.0f, -70.0f, 0.8f, -20.0f, kFree, -1.0f},
    {0.8f, 0.0f, 0.35f, 79.0f, 59.0f, 90.0f, 110.0f, -30.0f, 0.9f, -25.0f, kFree, -1.0f},  // the knees stay down
    {1.1f, 0.0f, 0.55f, 80.0f, 0.0f, 90.0f, 87.0f, -5.0f, 1.0f, -30.0f, -0.48f, -1.0f},
    {1.7f, -0.42f, 0.45f, 45.0f, 0.0f, 0.0f, 40.0f, -30.0f, 0.7f, -10.0f, -0.48f},
    {2.3f, -0.57f, 0.75f, 20.0f, 0.0f, 0.0f, 0.0f, -10.0f, 0.3f, 0.0f, -0.48f},
    {2.9f, -0.615f, 0.955f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, -0.48f},  // ankles under the hips
}};

// Lying on the back, head toward -z, arms out past the head: sit up onto the hands behind with
// the knees drawn in, rock forward over the feet into a squat, stand facing +z (the way the
// feet lay).
constexpr std::array<KeyPose, 5> kFromBack = {{
    {0.0f, 0.0f, 0.13f, -90.0f, -90.0f, -90.0f, -60.0f, 90.0f, 0.0f, 0.0f},
    {0.7f, 0.0f, 0.13f, -20.0f, 0.0f, 0.0f, 0.0f, 30.0f, 0.7f, 10.0f, 0.585f, 1.0f},
    {1.3f, 0.12f, 0.40f, 40.0f, 0.0f, 0.0f, 0.0f, -40.0f, 0.5f, -10.0f, 0.285f},
    {1.9f, 0.12f, 0.75f, 20.0f, 0.0f, 0.0f, 0.0f, -20.0f, 0.4f, 0.0f, 0.255f},
    {2.5f, 0.12f, 0.955f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.255f},
}};

enum Channel { kRootZ, kHipsY, kTorso, kThigh, kShin, kFoot, kArm, kAdduct, kNeckPitch, kFeetZ, kToeBend, kChannels };

// Monotone cubic interpolation (Fritsch-Butland tangents): through every key, no overshoot
// between them (the hips never dip below where they start), zero slope at the ends.
float interpolate(const std::vector<std::array<float, kChannels>>& v, std::span<const KeyPose> keys, int c, float t) {
  const std::size_t n = keys.size();
  std::size_t i = 0;
  while (i + 2 < n && t > keys[i + 1].t) ++i;
  const float h = keys[i + 1].t - keys[i].t;
  const float u = std::clamp((t - keys[i].t) / h, 0.0f, 1.0f);
  auto slope = [&](std::size_t k) { return (v[k + 1][c] - v[k][c]) / (keys[k + 1].t - keys[k].t); };
  auto tangent = [&](std::size_t k) {
    if (k == 0 || k + 1 >= n) return 0.0f;
    const float a = slope(k - 1), b = slope(k);
    return a * b <= 0.0f ? 0.0f : 2.0f * a * b / (a + b);
  };
  const float p1 = v[i][c], p2 = v[i + 1][c], m1 = tangent(i) * h, m2 = tangent(i + 1) * h;
  const float u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * p1 + (u3 - 2 * u2 + u) * m1 + (-2 * u3 + 3 * u2) * p2 + (u3 - u2) * m2;
}

quat pitch(float degrees) { return glm::angleAxis(glm::radians(degrees), vec3(1.0f, 0.0f, 0.0f)); }
// Where a segment of pitch a points: straight down at 0, backward (-z) for a > 0.
vec3 pitched_down(float degrees) { return pitch(degrees) * vec3(0.0f, -1.0f, 0.0f); }

// The body's angles at one instant, with planted feet and hands solved.
struct Solver {
  const Rig& rig;
  float scale;

  // From the ankle to the ground under the ball of the foot, at rest.
  vec3 ball() const { return rig.model[kToeL] - rig.model[kFootL] - vec3(0.0f, rig.model[kToeL].y, 0.0f); }

  // Thigh and shin pitches that put the toe joint at its rest height at `feet_z` along z (root
  // frame) with the foot at its pitch about it, knee forward.
  void solve_legs(float v[kChannels]) const {
    const vec3 hips(0.0f, v[kHipsY] * scale, v[kRootZ] * scale);
    const vec3 hip = hips + pitch(v[kTorso]) * (rig.model[kUpperLegL] - rig.model[kHips]);
    const vec3 ankle = vec3(0.0f, rig.model[kToeL].y, v[kFeetZ] * scale) - pitch(v[kFoot]) * (rig.model[kToeL] - rig.model[kFootL]);
    const float l1 = rig.thigh_m, l2 = rig.shin_m;
    const vec3 d = ankle - hip;
    const float dist = std::clamp(std::hypot(d.y, d.z), std::abs(l1 - l2) + 1e-4f, l1 + l2 - 1e-5f);
    const float along = glm::degrees(std::atan2(-d.z, -d.y));
    if (dist >= l1 + l2 - 1e-4f) {  // straight (standing): exactly along, so the last frame is the rest pose
      v[kThigh] = v[kShin] = along;
      return;
    }
    const float at_hip = glm::degrees(std::acos(std::clamp((l1 * l1 + dist * dist - l2 * l2) / (2 * l1 * dist), -1.0f, 1.0f)));
    const float at_ankle = glm::degrees(std::acos(std::clamp((l2 * l2 + dist * dist - l1 * l1) / (2 * l2 * dist), -1.0f, 1.0f)));
    v[kThigh] = along - at_hip;
    v[kShin] = along + at_ankle;
  }

  // The arm pitch that puts the fingertips on the ground, ahead (side < 0) or behind.
  void solve_arms(float v[kChannels], float side) const {
    const quat torso = pitch(v[kTorso]);
    const vec3 hips(0.0f, v[kHipsY] * scale, v[kRootZ] * scale);
    const vec3 shoulder = hips + torso * (rig.model[kUpperArmL] - rig.model[kHips]);
    const quat in = glm::angleAxis(-glm::radians(90.0f - glm::degrees(rig.arm_angle_rad)) * v[kAdduct], vec3(0.0f, 0.0f, 1.0f));
    const vec3 reach = in * (rig.model[kFingersL] - rig.model[kUpperArmL]);
    const float ground = 0.05f * scale;  // the fingertip joint, inside the hand's skin
    // Fingertip height falls monotonically as the pitch nears 0 from either side: bisect.
    float lo = 0.0f, hi = 90.0f;
    for (int k = 0; k < 30; ++k) {
      const float mid = 0.5f * (lo + hi);
      const float y = shoulder.y + (pitch(side * mid) * reach).y;
      (y < ground ? lo : hi) = mid;
    }
    v[kArm] = side * hi;
  }

  vec3 ankle_of(const float v[kChannels]) const {
    const vec3 hips(0.0f, v[kHipsY] * scale, v[kRootZ] * scale);
    const vec3 hip = hips + pitch(v[kTorso]) * (rig.model[kUpperLegL] - rig.model[kHips]);
    return hip + rig.thigh_m * pitched_down(v[kThigh]) + rig.shin_m * pitched_down(v[kShin]);
  }

  // Free feet roll on the ground instead of going through it: the smallest change of the foot's
  // pitch that keeps its heel and ball out of the ground (within 1 cm), and the toes' joint 3 cm
  // above it (pointed feet touch with the toes' top).
  void lift_feet(float v[kChannels]) const {
    const vec3 ankle = ankle_of(v);
    const float floor = -0.01f * scale;
    auto fits = [&](float f) {
      const quat q = pitch(f);
      return ankle.y + (q * rig.heel_offset).y >= floor && ankle.y + (q * ball()).y >= floor &&
             ankle.y + (q * (rig.model[kToeL] - rig.model[kFootL])).y >= 0.03f * scale;  // the toe joint, inside the shoe
    };
    for (float d = 0.0f; d <= 180.0f; d += 1.0f) {
      if (fits(v[kFoot] + d)) { v[kFoot] += d; return; }
      if (fits(v[kFoot] - d)) { v[kFoot] -= d; return; }
    }
  }

  // Toes bend up at the ball when the heel is up and the ball is on the ground (tucked toes,
  // rising onto them): flat on the ground with the toe joint at its rest height, fading out as
  // the ball lifts 5 cm above that.
  void bend_toes(float v[kChannels]) const {
    const float toe_y = (ankle_of(v) + pitch(v[kFoot]) * (rig.model[kToeL] - rig.model[kFootL])).y;
    const float lift = (toe_y - rig.model[kToeL].y) / (0.05f * scale);
    const float w = 1.0f - std::clamp(lift, 0.0f, 1.0f);
    v[kToeBend] = -std::max(0.0f, v[kFoot]) * w * w * (3.0f - 2.0f * w);
  }

  void solve(std::span<const KeyPose> keys, std::size_t k, float v[kChannels]) const {
    if (keys[k].feet_z != kFree) solve_legs(v);
    if (keys[k].hands != 0.0f) solve_arms(v, keys[k].hands);
  }
};

}  // namespace

Result<Clip> make_get_up_clip(GetUpFrom from, const HumanoidOptions& options) {
  ANIMA_CHECK(validate(options));
  const Rig rig = make_rig(options.height_m);
  const Solver solver{rig, rig.scale};
  const float time_scale = std::sqrt(rig.scale);
  const std::span<const KeyPose> keys = from == GetUpFrom::kFront ? std::span<const KeyPose>(kFromFront) : std::span<const KeyPose>(kFromBack);
  const std::size_t n = keys.size();
  const float duration = keys[n - 1].t * time_scale;

  // Every key's channels with its planted limbs solved; a planted foot's z is carried through
  // free keys by the nearest planted one, so it interpolates between plants only.
  std::vector<std::array<float, kChannels>> values(n);
  for (std::size_t k = 0; k < n; ++k) {
    const KeyPose& p = keys[k];
    values[k] = {p.root_z, p.hips_y, p.torso, p.thigh, p.shin, p.foot, p.arm, p.arm_adduct, p.neck, p.feet_z, 0.0f};
    solver.solve(keys, k, values[k].data());
  }
  for (std::size_t k = 0; k < n; ++k)
    if (keys[k].feet_z == kFree) {
      std::size_t next = k;
      while (next < n && keys[next].feet_z == kFree) ++next;
      values[k][kFeetZ] = next < n ? keys[next].feet_z : 0.0f;
    }

  Clip clip;
  clip.name = from == GetUpFrom::kFront ? "get_up_front" : "get_up_back";
  clip.duration_s = duration;
  clip.joints.resize(kJointCount);
  for (JointTrack& track : clip.joints) {
    track.rotation.interpolation = Interpolation::kLinear;
    track.translation.interpolation = Interpolation::kLinear;
  }
  const int samples = std::max(2, static_cast<int>(std::ceil(duration * 30.0f)) + 1);
  auto put = [&](int joint, float time, const quat& q) {
    auto& out = clip.joints[std::size_t(joint)].rotation.values;
    quat r = glm::normalize(q);
    if (!out.empty() && glm::dot(out.back(), r) < 0.0f) r = -r;  // keep the hemisphere
    out.push_back(r);
    clip.joints[std::size_t(joint)].rotation.times.push_back(time);
  };
  for (int s = 0; s < samples; ++s) {
    const float time = s + 1 == samples ? duration : duration * float(s) / float(samples - 1);
    const float key_time = time / time_scale;
    float v[kChannels];
    for (int c = 0; c < kChannels; ++c) v[c] = interpolate(values, keys, c, key_time);
    // Between two keys that plant the same limbs, solve at every sample (interpolated angles
    // would let a planted foot drift off its spot in between).
    std::size_t i = 0;
    while (i + 2 < n && key_time > keys[i + 1].t) ++i;
    if (keys[i].feet_z != kFree && keys[i + 1].feet_z != kFree)
      solver.solve_legs(v);
    else
      solver.lift_feet(v);
    if (keys[i].hands != 0.0f && keys[i].hands == keys[i + 1].hands) solver.solve_arms(v, keys[i].hands);
    solver.bend_toes(v);

    auto& root = clip.joints[kRoot].translation;
    root.times.push_back(time);
    root.values.push_back(vec3(0.0f, 0.0f, v[kRootZ] * rig.scale));
    auto& hips = clip.joints[kHips].translation;
    hips.times.push_back(time);
    const vec3 rest_hips = rig.model[kHips] - rig.model[kRoot];
    hips.values.push_back(vec3(rest_hips.x, v[kHipsY] * rig.scale, rest_hips.z));

    put(kHips, time, pitch(v[kTorso]));
    put(kNeck, time, pitch(v[kNeckPitch]));
    for (const Limb& limb : kLimbs) {
      put(limb.upper_leg, time, pitch(v[kThigh] - v[kTorso]));
      put(limb.lower_leg, time, pitch(v[kShin] - v[kThigh]));
      put(limb.foot, time, pitch(v[kFoot] - v[kShin]));
      put(limb.toe, time, pitch(v[kToeBend]));
      // Adduction first (in the body's frame: the A-pose arm swung in toward the side), then the
      // pitch relative to the chest.
      const float in = -limb.side * (90.0f - glm::degrees(rig.arm_angle_rad)) * v[kAdduct];
      put(limb.upper_arm, time, pitch(v[kArm] - v[kTorso]) * glm::angleAxis(glm::radians(in), vec3(0.0f, 0.0f, 1.0f)));
    }
  }
  return clip;
}

}  // namespace anima::procedural
