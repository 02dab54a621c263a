// The procedural head (head.h). The skin is one signed distance field: ellipsoids and round cones
// (cranium, jaw, chin, cheeks, brow, nose, lips, ears, neck) joined by smooth minimums, with the
// eye sockets and the mouth's cavity (a thin slit through the lips opening onto a rounder space
// behind them) carved out by smooth maximums, and the lids (shells round the sockets, open in an
// almond-shaped band) added after; marching tetrahedra make it a closed 2-manifold, as for the
// body. Eyeballs, teeth and the tongue are separate closed meshes inside it.
//
// The morph targets are displacement fields evaluated at every vertex, so they work at any mesh
// detail. The ones that would tear or fold as plain offsets are turns instead: the jaw turns the
// lower face about the hinge in front of the ears, and the lids turn about the eye's centre,
// sliding over the eyeball as real lids do (a lid keeps its distance from the centre, so it
// never goes into the eyeball): each lid turns as a whole down to a meeting line and the skin
// beyond it stretches, keeping the points' order, so nothing folds. Every other target is a
// smooth local offset small against its radius, so nothing folds either.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "anima/procedural/head.h"
#include "head_wrinkles.h"
#include "material.h"
#include "sdf_mesh.h"

namespace anima::procedural {
namespace {
using namespace detail;

enum HeadJoint : int { kNeckJoint, kHeadJoint, kEyeLJoint, kEyeRJoint, kHeadJointCount };
constexpr std::array<const char*, kHeadJointCount> kHeadJointNames = {"neck", "head", "eye_l", "eye_r"};
constexpr std::array<int, kHeadJointCount> kHeadJointParents = {-1, kNeckJoint, kHeadJoint, kHeadJoint};

// Measurements of an adult head (chin to crown about 23 cm), neck base at the origin.
const vec3 kNeckPosition(0.0f, 0.0f, -0.02f);
const vec3 kHeadPosition(0.0f, 0.105f, -0.015f);
const vec3 kEyeCentre(0.031f, 0.163f, 0.074f);  // the left eye (+x)
constexpr float kEyeRadius = 0.0122f;
constexpr float kCorneaBulge = 0.0006f;
// The socket is wider than the eyeball but round in every y-z section, so lids that turn about
// the eye's side axis stay on it.
const vec3 kSocketRadii(0.0142f, 0.0138f, 0.0138f);
const vec3 kJawHinge(0.0f, 0.142f, 0.0f);
constexpr float kSlitY = 0.0975f;       // where the lips part
constexpr float kMouthCornerX = 0.0235f;
constexpr float kJawOpenRad = 0.2793f;  // 16 degrees: about 2.5 cm between the incisors

enum VertexPart : int { kSkinPart, kEyeLPart, kEyeRPart, kUpperTeethPart, kLowerTeethPart, kTonguePart };

// The tongue at rest: on the mouth's floor behind the lower teeth; tongue_up bends its front
// part up about a point at its back, toward the palate (as for L, T, D, N).
const vec3 kTongueCentre(0.0f, 0.089f, 0.06f), kTongueRadii(0.016f, 0.005f, 0.015f), kTongueBend(0.0f, 0.089f, 0.047f);
constexpr float kTongueUpRad = 0.55f;

float ellipsoid(const vec3& p, const vec3& c, const vec3& r) { return ellipsoid_distance(p - c, r); }
float smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}
float gauss(const vec3& p, const vec3& c, const vec3& sigma) {
  const vec3 q = (p - c) / sigma;
  return std::exp(-0.5f * glm::dot(q, q));
}

// The lids' rims, as angles above the eye's centre about its side axis, at x from the centre:
// 18 degrees above and 22 below in the middle, crossing 14 mm out (closed beyond).
float rim_spread(float x) { return std::min(x * x / (0.015f * 0.015f), 1.0f); }
float upper_rim(float x) { return 0.31f - 0.36f * rim_spread(x); }
float lower_rim(float x) { return -0.38f + 0.44f * rim_spread(x); }

struct HeadField {
  // The head without its openings. Paired features are evaluated at |x|: exactly symmetric.
  float base(const vec3& p) const {
    const vec3 m(std::abs(p.x), p.y, p.z);
    float d = smooth_min(ellipsoid(p, {0, 0.19f, -0.005f}, {0.076f, 0.095f, 0.097f}),  // cranium
                         ellipsoid(p, {0, 0.118f, 0.022f}, {0.06f, 0.068f, 0.072f}), 0.03f);  // jaw
    d = smooth_min(d, ellipsoid(p, {0, 0.072f, 0.066f}, {0.024f, 0.02f, 0.02f}), 0.015f);  // chin
    d = smooth_min(d, ellipsoid(m, {0.042f, 0.138f, 0.058f}, {0.026f, 0.022f, 0.024f}), 0.02f);  // cheeks
    d = smooth_min(d, ellipsoid(p, {0, 0.184f, 0.072f}, {0.058f, 0.013f, 0.02f}), 0.015f);  // brow ridge
    d = smooth_min(d, round_cone_distance(p, {0, 0.168f, 0.086f}, {0, 0.128f, 0.108f}, 0.0065f, 0.01f), 0.008f);  // nose
    d = smooth_min(d, ellipsoid(p, {0, 0.124f, 0.098f}, {0.017f, 0.009f, 0.011f}), 0.008f);  // nostrils
    d = smooth_min(d, std::min(upper_lip(p), lower_lip(p)), 0.006f);
    d = smooth_min(d, ellipsoid(m, {0.036f, 0.163f, 0.068f}, {0.026f, 0.018f, 0.018f}), 0.008f);  // around the eyes
    d = smooth_min(d, ear(m), 0.006f);
    d = smooth_min(d, round_cone_distance(p, {0, -0.01f, -0.02f}, {0, 0.12f, -0.02f}, 0.056f, 0.05f), 0.03f);  // neck
    return std::max(d, -p.y);  // the neck cut flat at y = 0
  }
  // The lids: a shell 3.6 mm thick just outside the socket (thick enough for the coarsest grid), open in an almond-shaped band in
  // front of the eye (rims 18 degrees above and 22 below its centre in the middle, meeting
  // at the corners).
  static float lids(const vec3& m) {
    const vec3 q = m - kEyeCentre;
    const float shell = std::abs(ellipsoid_distance(q, vec3(kSocketRadii.x + 0.0055f, kSocketRadii.y + 0.0026f, kSocketRadii.z + 0.0026f))) - 0.0018f;
    const float r = std::sqrt(q.y * q.y + q.z * q.z), e = std::atan2(q.y, q.z);
    const float upper = smooth_max(shell, r * std::sin(std::clamp(upper_rim(q.x) - e, -1.5f, 1.5f)), 0.0025f);
    const float lower = smooth_max(shell, r * std::sin(std::clamp(e - lower_rim(q.x), -1.5f, 1.5f)), 0.0025f);
    return std::min(upper, lower);
  }
  static float upper_lip(const vec3& p) { return ellipsoid(p, {0, 0.104f, 0.088f}, {0.025f, 0.008f, 0.011f}); }
  static float lower_lip(const vec3& p) { return ellipsoid(p, {0, 0.091f, 0.086f}, {0.022f, 0.008f, 0.011f}); }
  static float ear(const vec3& m) { return ellipsoid(m, {0.076f, 0.158f, -0.008f}, {0.012f, 0.03f, 0.019f}); }
  // The mouth's cavity: the slit between the lips and the space behind them (teeth inside).
  static float mouth(const vec3& p) {
    return smooth_min(ellipsoid(p, {0, kSlitY, 0.09f}, {kMouthCornerX, 0.0024f, 0.03f}),
                      ellipsoid(p, {0, 0.097f, 0.062f}, {0.028f, 0.014f, 0.026f}), 0.006f);
  }
  static float socket(const vec3& m) { return ellipsoid(m, kEyeCentre, kSocketRadii); }

  float distance(const vec3& p) const {
    const vec3 m(std::abs(p.x), p.y, p.z);
    // The lids go on after the socket is carved, so it can not eat into them.
    const float orbit = smooth_max(base(p), -socket(m), 0.005f);
    return smooth_max(smooth_min(orbit, lids(m), 0.002f), -mouth(p), 0.003f);
  }
  vec3 gradient(const vec3& p, float eps) const {
    const vec3 dx(eps, 0, 0), dy(0, eps, 0), dz(0, 0, eps);
    const vec3 g(distance(p + dx) - distance(p - dx), distance(p + dy) - distance(p - dy), distance(p + dz) - distance(p - dz));
    const float len = glm::length(g);
    return len > 1e-12f ? g / len : vec3(0, 1, 0);
  }
};

// The lids of the left eye (q relative to its centre; the right eye is the mirror image). Lids
// turn about the eye's side axis, so they keep their distance from the centre and slide over the
// eyeball. Closing turns each lid as a whole until its rim reaches the meeting line (5 degrees
// below the centre in the middle, rising to where the rims cross at the corners), and the turn
// fades out over the 34 degrees beyond the rim: the skin there stretches. The skin of the
// corners, which lies between the rims' heights, is gathered towards the line (to 6% of its
// height when shut) rather than torn apart by the two turns. Every angle keeps its order, so
// nothing folds. In the middle the rims, rounded, go 3 degrees past the line and press together.
// (Gathering the whole lid onto the line instead stretched the skin above it 5.6 times and
// showed the rim's grid steps as streaks.)
// `close` in [0, 1] closes the upper lid; negative values open it wider (up to 9 degrees);
// `lower_up` raises the lower lid to the line.
vec3 turn_lids(const vec3& q, float close, float lower_up) {
  constexpr float kLowerShare = 0.425f;  // of the opening the lower lid covers
  constexpr float kFade = 0.6f;          // 34 degrees
  constexpr float kKeep = 0.06f;         // of the corners' skin between the rims
  const float r = std::sqrt(q.y * q.y + q.z * q.z);
  const float share = (1.0f - smoothstep(1.3f * kSocketRadii.y, 1.65f * kSocketRadii.y, r)) *
                      (1.0f - smoothstep(0.014f, 0.021f, std::abs(q.x)));
  if (share <= 0.0f) return q;
  const float opening = std::max(upper_rim(q.x) - lower_rim(q.x), 0.0f);
  const float meet = lower_rim(q.x) + kLowerShare * opening;
  // In the middle, where no skin joins the lids, a lid turns as a whole (its rounded rim, a little
  // inside the nominal one, too); towards the corners, the skin between the rims is gathered.
  const float middle = 1.0f - smoothstep(0.007f, 0.009f, std::abs(q.x));
  const float press = 0.05f * middle;
  // How far the lid's angle u from the line (rim at `rim`) turns towards it.
  auto towards_line = [&](float u, float rim) {
    if (rim <= 0.0f) return 0.0f;
    const float travel = (1.0f - kKeep) * rim + press;
    return u < rim ? travel * (middle + (1.0f - middle) * u / rim) : travel * (1.0f - smoothstep(rim, rim + kFade, u));
  };
  const float e = std::atan2(q.y, q.z);
  float turned = e;
  if (e >= meet) {
    const float u = e - meet;
    if (close >= 0.0f) turned = e - close * share * towards_line(u, (1.0f - kLowerShare) * opening);
    else turned = e - close * share * 0.157f * smoothstep(0.0f, 0.3f, u) * (1.0f - smoothstep(0.55f, 0.98f, u));
  } else {
    turned = e + lower_up * share * towards_line(meet - e, kLowerShare * opening);
  }
  return {q.x, r * std::sin(turned), r * std::cos(turned)};
}

// How much of the jaw's turn a skin point takes: everything below the line where the lips part
// (sharply between the lips, spread over 2 cm of cheek beyond the corners), fading out under the
// jaw and behind the hinge.
float jaw_share(const vec3& p) {
  const float split_y = kSlitY + (kJawHinge.y - kSlitY) * smoothstep(0.03f, -0.005f, p.z);
  // The split: sharp (1 mm) between the lips, whose parting is 2.4 mm; wider toward the corners
  // and behind the lips, where the cavity's walls take the turn over 14 mm (cut sharply, the
  // edges across the cut stretched 17 times into slivers that showed as streaks).
  const float band = std::max(0.001f + 0.019f * smoothstep(kMouthCornerX - 0.002f, kMouthCornerX + 0.02f, std::abs(p.x)),
                              0.014f * smoothstep(0.078f, 0.066f, p.z));
  const float below = smoothstep(-0.5f * band, 0.5f * band, split_y - p.y);
  const float jaw_line = 0.05f + 0.045f * smoothstep(0.07f, -0.01f, p.z);
  // Over 6 cm: the turn may change by less than the angle it spans seen from the hinge (about
  // 0.1 m away), or the skin under the chin would fold into the throat.
  const float above_neck = 1.0f - smoothstep(0.0f, 0.06f, jaw_line - p.y);
  return below * above_neck * smoothstep(-0.02f, 0.015f, p.z);
}

vec3 turn_about_x(const vec3& p, const vec3& pivot, float angle) {
  const vec3 q = p - pivot;
  const float c = std::cos(angle), s = std::sin(angle);
  return pivot + vec3(q.x, q.y * c - q.z * s, q.y * s + q.z * c);
}
vec3 turn_about_y(const vec3& p, const vec3& pivot, float angle) {
  const vec3 q = p - pivot;
  const float c = std::cos(angle), s = std::sin(angle);
  return pivot + vec3(q.x * c + q.z * s, q.y, -q.x * s + q.z * c);
}

// One morph target: where a vertex of `part` at rest position p goes at full weight.
enum class Target : int {
  kJawOpen, kLipsPressed, kLipsWide, kLipsRound, kLowerLipIn, kTongueUp,
  kSmileL, kSmileR, kFrownL, kFrownR, kNoseSneer,
  kBrowInnerUp, kBrowOuterUpL, kBrowOuterUpR, kBrowDownL, kBrowDownR,
  kEyeWideL, kEyeWideR, kSquintL, kSquintR, kBlinkL, kBlinkR,
  kLookUpL, kLookUpR, kLookDownL, kLookDownR, kLookLeftL, kLookLeftR, kLookRightL, kLookRightR,
  kCount
};
constexpr std::array<const char*, static_cast<std::size_t>(Target::kCount)> kTargetNames = {
    "jaw_open", "lips_pressed", "lips_wide", "lips_round", "lower_lip_in", "tongue_up",
    "smile_l", "smile_r", "frown_l", "frown_r", "nose_sneer",
    "brow_inner_up", "brow_outer_up_l", "brow_outer_up_r", "brow_down_l", "brow_down_r",
    "eye_wide_l", "eye_wide_r", "squint_l", "squint_r", "blink_l", "blink_r",
    "look_up_l", "look_up_r", "look_down_l", "look_down_r", "look_left_l", "look_left_r", "look_right_l", "look_right_r"};

// How much of a one-sided offset a point takes (side: +1 the head's left, +x; -1 its right):
// all of it on that side, fading to nothing at the middle, none on the other half.
float side_share(const vec3& p, float side) { return smoothstep(0.0f, 0.008f, side * p.x); }

vec3 lid_target(const vec3& p, float side, float close, float lower_up) {
  const vec3 centre(side * kEyeCentre.x, kEyeCentre.y, kEyeCentre.z);
  vec3 q = p - centre;
  q.x *= side;  // into the left eye's frame
  vec3 t = turn_lids(q, close, lower_up);
  t.x *= side;
  return centre + t;
}

vec3 displaced(Target target, const vec3& p, int part) {
  const bool skin = part == kSkinPart;
  const int eye_part_side = part == kEyeLPart ? 1 : (part == kEyeRPart ? -1 : 0);
  auto side_of = [](Target t, Target left) { return t == left ? 1.0f : -1.0f; };
  switch (target) {
    case Target::kJawOpen:
      if (part == kLowerTeethPart || part == kTonguePart) return turn_about_x(p, kJawHinge, kJawOpenRad);
      return skin ? turn_about_x(p, kJawHinge, kJawOpenRad * jaw_share(p)) : p;
    case Target::kLipsPressed: {
      if (!skin) return p;
      const float g = gauss(p, {0, kSlitY, 0.09f}, {0.02f, 0.009f, 0.012f});
      const float sign = std::clamp((p.y - kSlitY) / 0.002f, -1.0f, 1.0f);
      return p + g * vec3(0.0f, -0.0027f * sign, -0.0015f);
    }
    case Target::kLipsWide: {
      if (!skin) return p;
      vec3 d(0.0f);
      for (float s : {1.0f, -1.0f})
        d += side_share(p, s) * gauss(p, {s * kMouthCornerX, kSlitY, 0.084f}, vec3(0.014f)) * vec3(s * 0.007f, 0.0005f, -0.003f);
      return p + d;
    }
    case Target::kLipsRound: {
      if (!skin) return p;
      const float g = gauss(p, {0, kSlitY, 0.088f}, {0.02f, 0.013f, 0.02f});
      return p + g * vec3(-0.4f * p.x, 0.45f * (p.y - kSlitY), 0.007f);
    }
    case Target::kLowerLipIn: {
      if (!skin) return p;
      const float below = smoothstep(-0.0005f, 0.0005f, kSlitY - p.y);
      return p + below * gauss(p, {0, 0.09f, 0.09f}, {0.02f, 0.008f, 0.012f}) * vec3(0.0f, 0.0035f, -0.006f);
    }
    case Target::kTongueUp:
      // More of the turn toward the tip, so the tongue curls rather than tilts.
      return part == kTonguePart ? turn_about_x(p, kTongueBend, -kTongueUpRad * smoothstep(kTongueBend.z, kTongueCentre.z + kTongueRadii.z, p.z)) : p;
    case Target::kSmileL:
    case Target::kSmileR: {
      if (!skin) return p;
      const float s = side_of(target, Target::kSmileL);
      const float share = side_share(p, s);
      const vec3 corner = gauss(p, {s * kMouthCornerX, kSlitY, 0.085f}, vec3(0.012f)) * vec3(s * 0.006f, 0.008f, -0.004f);
      const vec3 cheek = gauss(p, {s * 0.035f, 0.125f, 0.075f}, vec3(0.015f)) * vec3(0.0f, 0.004f, 0.002f);
      return p + share * (corner + cheek);
    }
    case Target::kFrownL:
    case Target::kFrownR: {
      if (!skin) return p;
      const float s = side_of(target, Target::kFrownL);
      return p + side_share(p, s) * gauss(p, {s * kMouthCornerX, kSlitY - 0.002f, 0.085f}, vec3(0.012f)) * vec3(s * 0.002f, -0.0065f, 0.0f);
    }
    case Target::kNoseSneer: {
      if (!skin) return p;
      const vec3 m(std::abs(p.x), p.y, p.z);
      return p + gauss(m, {0.013f, 0.124f, 0.1f}, vec3(0.008f)) * vec3(0.0f, 0.003f, 0.0f);
    }
    case Target::kBrowInnerUp: {
      if (!skin) return p;
      const vec3 m(std::abs(p.x), p.y, p.z);
      return p + gauss(m, {0.013f, 0.19f, 0.09f}, vec3(0.012f)) * vec3(0.0f, 0.006f, 0.0f);
    }
    case Target::kBrowOuterUpL:
    case Target::kBrowOuterUpR: {
      if (!skin) return p;
      const float s = side_of(target, Target::kBrowOuterUpL);
      return p + side_share(p, s) * gauss(p, {s * 0.045f, 0.188f, 0.08f}, vec3(0.013f)) * vec3(0.0f, 0.006f, 0.0f);
    }
    case Target::kBrowDownL:
    case Target::kBrowDownR: {
      if (!skin) return p;
      const float s = side_of(target, Target::kBrowDownL);
      const float g = gauss(p, {s * 0.024f, 0.19f, 0.09f}, vec3(0.012f));
      return p + g * vec3(-s * 0.002f * side_share(p, s), -0.005f, 0.0015f);
    }
    case Target::kEyeWideL:
    case Target::kEyeWideR:
      return skin ? lid_target(p, side_of(target, Target::kEyeWideL), -1.0f, 0.0f) : p;
    case Target::kSquintL:
    case Target::kSquintR:
      return skin ? lid_target(p, side_of(target, Target::kSquintL), 0.0f, 0.6f) : p;
    case Target::kBlinkL:
    case Target::kBlinkR:
      return skin ? lid_target(p, side_of(target, Target::kBlinkL), 1.0f, 1.0f) : p;
    default: break;
  }
  // The look targets turn one eyeball about its centre.
  const int t = static_cast<int>(target) - static_cast<int>(Target::kLookUpL);
  const float s = (t % 2 == 0) ? 1.0f : -1.0f;  // _l, _r alternate
  if (eye_part_side != static_cast<int>(s)) return p;
  const vec3 centre(s * kEyeCentre.x, kEyeCentre.y, kEyeCentre.z);
  switch (t / 2) {
    case 0: return turn_about_x(p, centre, -glm::radians(25.0f));  // up
    case 1: return turn_about_x(p, centre, glm::radians(30.0f));   // down
    case 2: return turn_about_y(p, centre, glm::radians(35.0f));   // left (+x)
    default: return turn_about_y(p, centre, -glm::radians(35.0f)); // right
  }
}

// Closed meshes appended to positions / indices, triangles turned to face away from `inside`.
void add_triangle(std::vector<vec3>& pos, std::vector<std::uint32_t>& idx, std::uint32_t a, std::uint32_t b, std::uint32_t c,
                  const vec3& inside) {
  const vec3 n = glm::cross(pos[b] - pos[a], pos[c] - pos[a]);
  if (glm::dot(n, (pos[a] + pos[b] + pos[c]) / 3.0f - inside) < 0.0f) std::swap(b, c);
  idx.insert(idx.end(), {a, b, c});
}

// An eyeball looking along +z: rings closer together at the pupil's and the iris's edges so the
// colours stay sharp; the cornea bulges a little.
void add_eyeball(const vec3& centre, std::vector<vec3>& pos, std::vector<vec4>& colours, std::vector<std::uint32_t>& idx) {
  constexpr std::array<float, 20> kRingDeg = {0, 5, 10, 12.5f, 15, 22, 29, 31.5f, 34, 45, 60, 75, 90, 105, 120, 135, 150, 160, 170, 180};
  constexpr int kSegments = 28;
  const auto first = static_cast<std::uint32_t>(pos.size());
  const vec4 pupil(0.02f, 0.02f, 0.025f, 1), iris(0.22f, 0.33f, 0.45f, 1), iris_rim(0.1f, 0.15f, 0.2f, 1), sclera(0.93f, 0.91f, 0.88f, 1);
  for (std::size_t ring = 0; ring < kRingDeg.size(); ++ring) {
    const float th = glm::radians(kRingDeg[ring]);
    const float bulge = kRingDeg[ring] < 34.0f ? kCorneaBulge * std::cos(th * 90.0f / 34.0f) : 0.0f;
    const int count = (ring == 0 || ring + 1 == kRingDeg.size()) ? 1 : kSegments;
    vec4 c = sclera;
    if (kRingDeg[ring] <= 12.5f) c = pupil;
    else if (kRingDeg[ring] <= 29.0f) c = glm::mix(iris, iris_rim, (kRingDeg[ring] - 15.0f) / 14.0f);
    else if (kRingDeg[ring] <= 31.5f) c = iris_rim;
    for (int k = 0; k < count; ++k) {
      const float ph = 6.2831853f * static_cast<float>(k) / kSegments;
      const float r = kEyeRadius + bulge;
      pos.push_back(centre + r * vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
      colours.push_back(c);
    }
  }
  auto vertex = [&](std::size_t ring, int k) -> std::uint32_t {
    if (ring == 0) return first;
    if (ring + 1 == kRingDeg.size()) return first + 1 + static_cast<std::uint32_t>((kRingDeg.size() - 2) * kSegments);
    return first + 1 + static_cast<std::uint32_t>((ring - 1) * kSegments + static_cast<std::size_t>(k % kSegments));
  };
  for (std::size_t ring = 0; ring + 1 < kRingDeg.size(); ++ring)
    for (int k = 0; k < kSegments; ++k) {
      const std::uint32_t a = vertex(ring, k), b = vertex(ring, k + 1), c = vertex(ring + 1, k), d = vertex(ring + 1, k + 1);
      if (ring != 0) add_triangle(pos, idx, a, b, c, centre);
      if (ring + 2 != kRingDeg.size()) add_triangle(pos, idx, b, d, c, centre);
    }
}

// A row of teeth: a band along an arc (centre (0, *, z_centre), radius 2.4 cm, 140 degrees) from
// y0 to y1, 3 mm thick, closed at both ends.
void add_teeth(float y0, float y1, std::vector<vec3>& pos, std::vector<vec4>& colours, std::vector<std::uint32_t>& idx) {
  constexpr int kSteps = 20;
  constexpr float kRadius = 0.024f, kThick = 0.003f, kZCentre = 0.058f;
  const auto first = static_cast<std::uint32_t>(pos.size());
  std::vector<vec3> mids;
  for (int i = 0; i <= kSteps; ++i) {
    const float a = glm::radians(-70.0f + 140.0f * static_cast<float>(i) / kSteps);
    const vec3 dir(std::sin(a), 0.0f, std::cos(a));
    for (const float r : {kRadius - kThick, kRadius})
      for (const float y : {y0, y1}) {
        pos.push_back(vec3(0.0f, y, kZCentre) + r * dir);
        colours.push_back(vec4(0.95f, 0.93f, 0.86f, 1.0f));
      }
    mids.push_back(vec3(0.0f, 0.5f * (y0 + y1), kZCentre) + (kRadius - 0.5f * kThick) * dir);
  }
  auto v = [&](int i, int corner) { return first + static_cast<std::uint32_t>(4 * i + corner); };
  // Corners: 0 inner-bottom, 1 inner-top, 2 outer-bottom, 3 outer-top; the section's loop 0-1-3-2.
  constexpr std::array<int, 4> kLoop = {0, 1, 3, 2};
  for (int i = 0; i < kSteps; ++i)
    for (int e = 0; e < 4; ++e) {
      const int c0 = kLoop[static_cast<std::size_t>(e)], c1 = kLoop[static_cast<std::size_t>((e + 1) % 4)];
      const vec3 inside = 0.5f * (mids[static_cast<std::size_t>(i)] + mids[static_cast<std::size_t>(i + 1)]);
      add_triangle(pos, idx, v(i, c0), v(i, c1), v(i + 1, c1), inside);
      add_triangle(pos, idx, v(i, c0), v(i + 1, c1), v(i + 1, c0), inside);
    }
  for (const int i : {0, kSteps}) {
    // The end caps' "inside" is a point a little along the band, so they face out of its ends.
    const vec3 inside = mids[static_cast<std::size_t>(i == 0 ? 1 : kSteps - 1)];
    add_triangle(pos, idx, v(i, 0), v(i, 1), v(i, 3), inside);
    add_triangle(pos, idx, v(i, 0), v(i, 3), v(i, 2), inside);
  }
}

// A closed ellipsoid (rings x segments, a vertex at each pole on y), triangles facing out.
void add_ellipsoid(const vec3& centre, const vec3& radii, const vec4& colour, std::vector<vec3>& pos, std::vector<vec4>& colours,
                   std::vector<std::uint32_t>& idx) {
  constexpr int kRings = 12, kSegments = 24;
  const auto first = static_cast<std::uint32_t>(pos.size());
  for (int r = 0; r <= kRings; ++r) {
    const float th = 3.14159265f * static_cast<float>(r) / kRings;
    const int count = (r == 0 || r == kRings) ? 1 : kSegments;
    for (int k = 0; k < count; ++k) {
      const float ph = 6.2831853f * static_cast<float>(k) / kSegments;
      pos.push_back(centre + radii * vec3(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph)));
      colours.push_back(colour);
    }
  }
  auto v = [&](int r, int k) -> std::uint32_t {
    if (r == 0) return first;
    if (r == kRings) return first + 1 + static_cast<std::uint32_t>((kRings - 1) * kSegments);
    return first + 1 + static_cast<std::uint32_t>((r - 1) * kSegments + k % kSegments);
  };
  for (int r = 0; r < kRings; ++r)
    for (int k = 0; k < kSegments; ++k) {
      if (r != 0) add_triangle(pos, idx, v(r, k), v(r, k + 1), v(r + 1, k), centre);
      if (r + 1 != kRings) add_triangle(pos, idx, v(r, k + 1), v(r + 1, k + 1), v(r + 1, k), centre);
    }
}

// Area-weighted vertex normals of a triangle list.
std::vector<vec3> face_normals(const std::vector<vec3>& pos, const std::vector<std::uint32_t>& idx) {
  std::vector<vec3> n(pos.size(), vec3(0.0f));
  for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
    const vec3 f = glm::cross(pos[idx[t + 1]] - pos[idx[t]], pos[idx[t + 2]] - pos[idx[t]]);
    for (int k = 0; k < 3; ++k) n[idx[t + static_cast<std::size_t>(k)]] += f;
  }
  for (vec3& v : n) {
    const float len = glm::length(v);
    v = len > 1e-20f ? v / len : vec3(0, 0, 1);
  }
  return n;
}

// Linear multipliers of the skin colour for lips, brows, hair and the insides of mouth and sockets.
vec4 skin_colour(const vec3& p) {
  const vec3 m(std::abs(p.x), p.y, p.z);
  vec3 c(1.0f);
  const float hairline = 0.215f - 0.075f * smoothstep(0.07f, -0.06f, p.z);
  const float hair = smoothstep(-0.003f, 0.003f, p.y - hairline) * smoothstep(0.0f, 0.004f, HeadField::ear(m) > 0.0f ? 1.0f : 0.0f);
  c = glm::mix(c, vec3(0.1f, 0.07f, 0.06f), hair);
  const float brow_y = 0.1855f + 0.004f * (1.0f - std::pow((m.x - 0.03f) / 0.022f, 2.0f));
  const float brow = 0.85f * (1.0f - smoothstep(0.0015f, 0.0045f, std::abs(p.y - brow_y))) * (1.0f - smoothstep(0.016f, 0.022f, std::abs(m.x - 0.031f))) *
                     smoothstep(0.06f, 0.075f, p.z);
  c = glm::mix(c, vec3(0.3f, 0.22f, 0.19f), brow);
  const float lip = 1.0f - smoothstep(0.0f, 0.0025f, std::min(HeadField::upper_lip(p), HeadField::lower_lip(p)));
  c = glm::mix(c, vec3(0.82f, 0.52f, 0.56f), lip);
  const float inside_mouth = (1.0f - smoothstep(0.0f, 0.003f, HeadField::mouth(p))) * smoothstep(0.09f, 0.084f, p.z);
  c = glm::mix(c, vec3(0.35f, 0.1f, 0.1f), inside_mouth);
  const float inside_socket = 1.0f - smoothstep(0.0f, 0.0015f, HeadField::socket(m));
  c = glm::mix(c, vec3(0.8f, 0.55f, 0.55f), inside_socket);
  return vec4(c, 1.0f);
}

std::array<vec3, kHeadJointCount> joint_positions() {
  return {kNeckPosition, kHeadPosition, kEyeCentre, vec3(-kEyeCentre.x, kEyeCentre.y, kEyeCentre.z)};
}

}  // namespace

Status validate(const HeadOptions& options) {
  if (options.mesh_detail < 1 || options.mesh_detail > 3)
    return make_error("mesh_detail is " + std::to_string(options.mesh_detail) + ", expected 1, 2 or 3", "HeadOptions::mesh_detail");
  return ok();
}

HeadLandmarks head_landmarks() {
  HeadLandmarks l;
  l.eye_l = kEyeCentre;
  l.eye_r = vec3(-kEyeCentre.x, kEyeCentre.y, kEyeCentre.z);
  l.eye_radius_m = kEyeRadius + kCorneaBulge;
  l.mouth = vec3(0.0f, kSlitY, 0.099f);
  l.jaw_hinge = kJawHinge;
  l.top_y_m = 0.285f;
  return l;
}

Skeleton make_head_skeleton() {
  const std::array<vec3, kHeadJointCount> model = joint_positions();
  std::vector<Transform> rest(kHeadJointCount);
  for (std::size_t j = 0; j < kHeadJointCount; ++j) {
    const int p = kHeadJointParents[j];
    rest[j].translation = p < 0 ? model[j] : model[j] - model[static_cast<std::size_t>(p)];
  }
  return Skeleton::create(std::vector<std::string>(kHeadJointNames.begin(), kHeadJointNames.end()),
                          std::vector<int>(kHeadJointParents.begin(), kHeadJointParents.end()), std::move(rest))
      .value();
}

Result<Asset> make_head(const HeadOptions& options) {
  ANIMA_CHECK(validate(options));
  const HeadField field;
  const float h = options.mesh_detail == 1 ? 0.004f : (options.mesh_detail == 2 ? 0.003f : 0.0022f);

  std::vector<vec3> pos;
  std::vector<std::uint32_t> skin_idx;
  // The grid: symmetric about x = 0 (planes at multiples of h) so both sides come out alike, and
  // no plane at y = 0, where the neck is cut flat: values of exactly 0 would make degenerate
  // triangles there whose winding can not be told.
  const float half_width = std::ceil(0.095f / h) * h;
  mesh_field(field, vec3(-half_width, -0.0047f, -0.11f), vec3(half_width, 0.29f, 0.125f), h, pos, skin_idx, 8);
  // The lids' rims and thickness (3.6 mm) and the slit between the lips (2.4 mm) are the grid's
  // size: halve the triangles round the eyes and the mouth's opening.
  refine(field, pos, skin_idx, h, [](const vec3& c) {
    const vec3 q(std::abs(c.x) - kEyeCentre.x, c.y - kEyeCentre.y, c.z - kEyeCentre.z);
    const bool eye = glm::length(q) < 0.024f && q.z > -0.004f;
    const bool mouth = std::abs(c.x) < kMouthCornerX + 0.008f && std::abs(c.y - kSlitY) < 0.008f && c.z > 0.07f;
    return eye || mouth;
  }, 6);
  const std::size_t skin_vertices = pos.size();
  std::vector<vec4> colours;
  colours.reserve(skin_vertices);
  for (const vec3& p : pos) colours.push_back(skin_colour(p));
  std::vector<int> part(skin_vertices, kSkinPart);

  std::vector<std::uint32_t> eye_idx, teeth_idx;
  for (const float s : {1.0f, -1.0f}) {
    add_eyeball(vec3(s * kEyeCentre.x, kEyeCentre.y, kEyeCentre.z), pos, colours, eye_idx);
    part.resize(pos.size(), s > 0 ? kEyeLPart : kEyeRPart);
  }
  add_teeth(0.0985f, 0.1075f, pos, colours, teeth_idx);
  part.resize(pos.size(), kUpperTeethPart);
  add_teeth(0.0865f, 0.0965f, pos, colours, teeth_idx);
  part.resize(pos.size(), kLowerTeethPart);
  add_ellipsoid(kTongueCentre, kTongueRadii, vec4(0.72f, 0.3f, 0.32f, 1.0f), pos, colours, teeth_idx);
  part.resize(pos.size(), kTonguePart);

  SkinnedMesh mesh;
  mesh.name = "head";
  const std::size_t n = pos.size();
  mesh.indices = skin_idx;
  mesh.submeshes.push_back({0, static_cast<std::uint32_t>(skin_idx.size()), 0});
  mesh.submeshes.push_back({static_cast<std::uint32_t>(mesh.indices.size()), static_cast<std::uint32_t>(eye_idx.size()), 1});
  mesh.indices.insert(mesh.indices.end(), eye_idx.begin(), eye_idx.end());
  mesh.submeshes.push_back({static_cast<std::uint32_t>(mesh.indices.size()), static_cast<std::uint32_t>(teeth_idx.size()), 2});
  mesh.indices.insert(mesh.indices.end(), teeth_idx.begin(), teeth_idx.end());

  // Normals: the field's gradient on the skin (smooth across the grid), the faces' elsewhere.
  mesh.normals = face_normals(pos, mesh.indices);
  for (std::size_t v = 0; v < skin_vertices; ++v) mesh.normals[v] = field.gradient(pos[v], 0.25f * h);
  for (std::size_t v = skin_vertices; v < n; ++v)
    if (part[v] == kEyeLPart || part[v] == kEyeRPart) {
      const vec3 c(part[v] == kEyeLPart ? kEyeCentre.x : -kEyeCentre.x, kEyeCentre.y, kEyeCentre.z);
      mesh.normals[v] = glm::normalize(pos[v] - c);
    }

  // Skin weights: the neck's lower part on the neck joint, blending into the head over the throat.
  mesh.influences_per_vertex = 2;
  mesh.joints.assign(n * 2, 0);
  mesh.weights.assign(n * 2, 0.0f);
  for (std::size_t v = 0; v < n; ++v) {
    const vec3& p = pos[v];
    if (part[v] == kEyeLPart || part[v] == kEyeRPart) {
      mesh.joints[2 * v] = static_cast<std::uint16_t>(part[v] == kEyeLPart ? kEyeLJoint : kEyeRJoint);
      mesh.weights[2 * v] = 1.0f;
      continue;
    }
    const float head = part[v] == kSkinPart ? smoothstep(0.03f, 0.1f, p.y + 0.35f * std::max(p.z, 0.0f)) : 1.0f;
    mesh.joints[2 * v] = kHeadJoint, mesh.weights[2 * v] = head;
    mesh.joints[2 * v + 1] = kNeckJoint, mesh.weights[2 * v + 1] = 1.0f - head;
  }
  mesh.positions = std::move(pos);
  mesh.colors = std::move(colours);
  mesh.uvs.reserve(n);
  for (const vec3& p : mesh.positions) mesh.uvs.push_back(head_uv(p));

  // Morph targets: offsets where a target moves a vertex at all (zero elsewhere). Normals go
  // through the deformation's Jacobian (n' ~ J^-T n, by central differences of the field), so
  // they stay smooth where a target stretches or gathers the triangles.
  for (std::size_t t = 0; t < kTargetNames.size(); ++t) {
    const auto target_kind = static_cast<Target>(t);
    MorphTarget target;
    target.name = kTargetNames[t];
    target.position_deltas.assign(n, vec3(0.0f));
    target.normal_deltas.assign(n, vec3(0.0f));
    for (std::size_t v = 0; v < n; ++v) {
      const vec3& p = mesh.positions[v];
      const vec3 delta = displaced(target_kind, p, part[v]) - p;
      if (delta == vec3(0.0f)) continue;
      target.position_deltas[v] = delta;
      constexpr float kEps = 0.0003f;
      glm::mat3 jacobian;
      for (int axis = 0; axis < 3; ++axis) {
        vec3 step(0.0f);
        step[axis] = kEps;
        jacobian[axis] = (displaced(target_kind, p + step, part[v]) - displaced(target_kind, p - step, part[v])) / (2.0f * kEps);
      }
      const vec3 turned = glm::transpose(glm::inverse(jacobian)) * mesh.normals[v];
      const float len = glm::length(turned);
      if (len > 1e-12f && std::isfinite(len)) target.normal_deltas[v] = turned / len - mesh.normals[v];
    }
    mesh.morph_targets.push_back(std::move(target));
  }
  mesh.default_morph_weights.assign(mesh.morph_targets.size(), 0.0f);

  const std::array<vec3, kHeadJointCount> joint_at = joint_positions();
  mesh.inverse_bind.resize(kHeadJointCount);
  for (std::size_t j = 0; j < kHeadJointCount; ++j)
    mesh.inverse_bind[j] = glm::inverse(Transform{joint_at[j], quat(1, 0, 0, 0), vec3(1)}.to_matrix());
  ANIMA_CHECK(mesh.validate(kHeadJointCount));

  Asset asset;
  asset.source = "procedural head";
  asset.skeleton = make_head_skeleton();
  asset.meshes.push_back(std::move(mesh));

  asset.materials.push_back(detail::plain_material("skin", vec3(0.68f, 0.47f, 0.36f), 0.55f));
  asset.images.push_back(make_head_wrinkle_image(512));
  asset.materials.back().wrinkle_image = 0;
  asset.materials.push_back(detail::plain_material("eye", vec3(1.0f), 0.12f));
  asset.materials.push_back(detail::plain_material("teeth", vec3(1.0f), 0.35f));
  ANIMA_CHECK(asset.validate());
  return asset;
}

}  // namespace anima::procedural
