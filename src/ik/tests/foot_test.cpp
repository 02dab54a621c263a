// Ground raycasts and foot placement: ramps, steps, steep and unreachable ground, lifted feet,
// smoothing.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "anima/ik/foot_placement.h"
#include "anima/ik/ground.h"
#include "anima/procedural/humanoid.h"

namespace anima {
namespace {

constexpr float kDeg = std::numbers::pi_v<float> / 180.0f;

// ------------------------------------------------------------------------------------- raycasts

ik::HeightfieldGround make_heightfield(float (*height)(float, float), float extent = 2.0f, float cell = 0.1f) {
  const std::size_t n = std::size_t(2.0f * extent / cell + 0.5f) + 1;
  std::vector<float> h(n * n);
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t i = 0; i < n; ++i) h[k * n + i] = height(-extent + cell * float(i), -extent + cell * float(k));
  return ik::HeightfieldGround::create(n, n, vec2(-extent), cell, std::move(h)).value();
}

// Brute force: every triangle of a mesh.
bool brute_raycast(const std::vector<vec3>& p, const std::vector<std::uint32_t>& idx, vec3 o, vec3 d, float max_d, float& best) {
  d = glm::normalize(d);
  best = INFINITY;
  for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
    const vec3 a = p[idx[t]], e1 = p[idx[t + 1]] - a, e2 = p[idx[t + 2]] - a;
    const vec3 q = glm::cross(d, e2);
    const float det = glm::dot(e1, q);
    if (std::abs(det) < 1e-12f) continue;
    const vec3 s = o - a;
    const float u = glm::dot(s, q) / det;
    const vec3 r = glm::cross(s, e1);
    const float v = glm::dot(d, r) / det;
    const float tt = glm::dot(e2, r) / det;
    if (u >= 0 && v >= 0 && u + v <= 1 && tt >= 0 && tt <= max_d) best = std::min(best, tt);
  }
  return best < INFINITY;
}

TEST(Ground, HeightfieldRaysHitThePlaneAndMatchBruteForce) {
  // A tilted plane y = 0.3 x - 0.2 z + 0.1: every vertical and oblique ray hits it exactly.
  const ik::HeightfieldGround plane = make_heightfield([](float x, float z) { return 0.3f * x - 0.2f * z + 0.1f; });
  const vec3 n = glm::normalize(vec3(-0.3f, 1.0f, 0.2f));
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int i = 0; i < 500; ++i) {
    // Oblique rays from near the middle: they hit the plane before leaving the 4 x 4 m grid.
    const vec3 o = i % 2 ? vec3(1.8f * u(rng), 3.0f, 1.8f * u(rng)) : vec3(0.8f * u(rng), 3.0f, 0.8f * u(rng));
    const vec3 d = i % 2 ? vec3(0, -1, 0) : glm::normalize(vec3(0.3f * u(rng), -1.0f, 0.3f * u(rng)));
    ik::RayHit hit;
    ASSERT_TRUE(plane.raycast(o, d, 10.0f, hit)) << i;
    EXPECT_NEAR(hit.point.y, 0.3f * hit.point.x - 0.2f * hit.point.z + 0.1f, 1e-5f);
    EXPECT_LT(glm::length(hit.normal - n), 1e-5f);
    EXPECT_NEAR(glm::length(hit.point - o), hit.distance, 1e-4f);
    EXPECT_NEAR(plane.height_at(hit.point.x, hit.point.z), hit.point.y, 1e-5f);
  }
  // Too short, pointing away, outside the grid: misses.
  ik::RayHit hit;
  EXPECT_FALSE(plane.raycast(vec3(0, 3, 0), vec3(0, -1, 0), 1.0f, hit));
  EXPECT_FALSE(plane.raycast(vec3(0, 3, 0), vec3(0, 1, 0), 10.0f, hit));
  EXPECT_FALSE(plane.raycast(vec3(5, 3, 0), vec3(0, -1, 0), 10.0f, hit));
  EXPECT_TRUE(std::isnan(plane.height_at(5.0f, 0.0f)));

  // Bumpy ground, long oblique rays across many cells: the first hit is the brute-force nearest.
  auto bumpy = [](float x, float z) { return 0.3f * std::sin(3.0f * x) * std::cos(2.0f * z); };
  const ik::HeightfieldGround g = make_heightfield(bumpy, 2.0f, 0.1f);
  std::vector<vec3> pts;
  std::vector<std::uint32_t> idx;
  const std::size_t nn = 41;
  for (std::size_t k = 0; k < nn; ++k)
    for (std::size_t i = 0; i < nn; ++i) pts.emplace_back(-2.0f + 0.1f * float(i), bumpy(-2.0f + 0.1f * float(i), -2.0f + 0.1f * float(k)), -2.0f + 0.1f * float(k));
  for (std::uint32_t k = 0; k + 1 < nn; ++k)
    for (std::uint32_t i = 0; i + 1 < nn; ++i) {
      const std::uint32_t a = k * nn + i, b = a + 1, c = a + nn + 1, d = a + nn;
      idx.insert(idx.end(), {a, b, c, a, c, d});
    }
  int hits = 0;
  for (int i = 0; i < 300; ++i) {
    const vec3 o(1.9f * u(rng), 0.6f, 1.9f * u(rng));
    const vec3 d = glm::normalize(vec3(u(rng), -0.3f + 0.25f * u(rng), u(rng)));
    ik::RayHit h;
    float want;
    const bool b = brute_raycast(pts, idx, o, d, 6.0f, want);
    ASSERT_EQ(g.raycast(o, d, 6.0f, h), b) << i;
    if (b) {
      EXPECT_NEAR(h.distance, want, 1e-4f) << i;
      ++hits;
    }
  }
  EXPECT_GT(hits, 100);
}

TEST(Ground, TriangleSoupMatchesBruteForceAndRejectsBadInput) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<vec3> p;
  std::vector<std::uint32_t> idx;
  for (std::uint32_t t = 0; t < 400; ++t) {
    const vec3 c(3.0f * u(rng), 0.5f * u(rng), 3.0f * u(rng));
    for (int k = 0; k < 3; ++k) p.push_back(c + vec3(0.4f * u(rng), 0.2f * u(rng), 0.4f * u(rng)));
    idx.insert(idx.end(), {3 * t, 3 * t + 1, 3 * t + 2});
  }
  const ik::TriangleGround g = ik::TriangleGround::create(p, idx).value();
  EXPECT_EQ(g.triangle_count(), 400u);
  int hits = 0;
  for (int i = 0; i < 1000; ++i) {
    const vec3 o(3.2f * u(rng), 1.0f, 3.2f * u(rng));
    const vec3 d = i % 3 ? vec3(0, -1, 0) : glm::normalize(vec3(u(rng), -0.5f, u(rng)));
    float want;
    ik::RayHit h;
    const bool b = brute_raycast(p, idx, o, d, 5.0f, want);
    ASSERT_EQ(g.raycast(o, d, 5.0f, h), b) << i;
    if (b) {
      EXPECT_NEAR(h.distance, want, 1e-4f);
      EXPECT_LE(glm::dot(h.normal, d), 0.0f);
      ++hits;
    }
  }
  EXPECT_GT(hits, 300);
  EXPECT_FALSE(ik::TriangleGround::create(p, {0, 1}).has_value());
  EXPECT_FALSE(ik::TriangleGround::create(p, {0, 1, 5000}).has_value());
  EXPECT_FALSE(ik::HeightfieldGround::create(2, 2, vec2(0), 1.0f, {0, 0, 0}).has_value());
  EXPECT_FALSE(ik::HeightfieldGround::create(2, 2, vec2(0), -1.0f, {0, 0, 0, 0}).has_value());
}

// ------------------------------------------------------------------------------ foot placement

struct Character {
  Skeleton skeleton = procedural::make_humanoid_skeleton({.height_m = 1.8f});
  std::vector<Transform> local;
  std::vector<mat4> model;
  ik::FootPlacementRequest request;
  Character() : local(skeleton.rest_pose().begin(), skeleton.rest_pose().end()), model(skeleton.joint_count()) {
    (void)skeleton::local_to_model(skeleton, local, model);
    request.pelvis = skeleton.find("hips");
    request.legs[0] = {skeleton.find("upper_leg_l"), skeleton.find("lower_leg_l"), skeleton.find("foot_l")};
    request.legs[1] = {skeleton.find("upper_leg_r"), skeleton.find("lower_leg_r"), skeleton.find("foot_r")};
    // The "animation": a stance with the pelvis 6 cm lower than the straight-legged rest pose,
    // knees bent forward, feet flat on y = 0.
    local[std::size_t(request.pelvis)].translation.y -= 0.06f;
    (void)skeleton::local_to_model(skeleton, local, model);
    for (const ik::Leg& leg : request.legs) {
      ik::Pose p = pose();
      ik::TwoBoneRequest r;
      r.root = leg.hip, r.mid = leg.knee, r.tip = leg.ankle;
      r.target = rest_position(leg.ankle);
      r.pole = pos(leg.knee) + vec3(0, 0, 1);
      EXPECT_TRUE(ik::solve_two_bone(p, r).has_value());
      // Feet flat again: the ankle's model rotation back to its rest one.
      const int parent = skeleton.parent(std::size_t(leg.ankle));
      local[std::size_t(leg.ankle)].rotation =
          glm::normalize(glm::conjugate(ik::rotation_of(model[std::size_t(parent)])) * rest_rotation(leg.ankle));
      ik::update_subtree(p, leg.ankle);
    }
  }
  quat rest_rotation(int j) const {
    std::vector<mat4> m(skeleton.joint_count());
    (void)skeleton::local_to_model(skeleton, skeleton.rest_pose(), m);
    return ik::rotation_of(m[std::size_t(j)]);
  }
  // The foot's up: +y turned by the ankle's rotation away from its rest (flat) rotation.
  vec3 foot_up(int ankle) const {
    return ik::rotation_of(model[std::size_t(ankle)]) * (glm::conjugate(rest_rotation(ankle)) * vec3(0, 1, 0));
  }
  ik::Pose pose() { return ik::Pose{&skeleton, local, model, mat4(1.0f)}; }
  vec3 pos(int j) const { return vec3(model[std::size_t(j)][3]); }
  vec3 rest_position(int j) const {
    std::vector<mat4> m(skeleton.joint_count());
    (void)skeleton::local_to_model(skeleton, skeleton.rest_pose(), m);
    return vec3(m[std::size_t(j)][3]);
  }
  // The sole under the ankle: the foot's up (its rotation applied to +y) times the planted height.
  vec3 sole(int ankle, float planted) const { return pos(ankle) - foot_up(ankle) * planted; }
  // Knee interior angle (degrees) and whether the knee points forward of the hip-ankle line.
  float knee_angle(const ik::Leg& leg) const {
    const vec3 a = glm::normalize(pos(leg.hip) - pos(leg.knee)), b = glm::normalize(pos(leg.ankle) - pos(leg.knee));
    return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)) / kDeg;
  }
  bool knee_forward(const ik::Leg& leg) const {
    const vec3 h = pos(leg.hip), line = glm::normalize(pos(leg.ankle) - h), k = pos(leg.knee) - h;
    return glm::dot(k - line * glm::dot(k, line), vec3(0, 0, 1)) > 0.0f;
  }
  bool finite() const {
    for (const mat4& m : model)
      for (int c = 0; c < 4; ++c)
        if (!std::isfinite(m[c].x + m[c].y + m[c].z + m[c].w)) return false;
    return true;
  }
};

constexpr float kPlanted = 0.08f;  // the procedural humanoid's ankle height above its soles

TEST(FootPlacement, OnARampFeetAreWithin1mmAndThePelvisDropsForTheLowerFoot) {
  for (const float slope_deg : {10.0f, 20.0f, 30.0f}) {
    const float g = std::tan(slope_deg * kDeg);
    // Sloping down to the character's right (-x): the right foot is lower.
    static float s_g;
    s_g = g;
    const ik::HeightfieldGround ramp = make_heightfield([](float x, float) { return s_g * x; });
    Character c;
    c.request.ground = &ramp;
    c.request.max_slope = 40 * kDeg;
    const vec3 left0 = c.pos(c.request.legs[0].ankle), right0 = c.pos(c.request.legs[1].ankle);
    ik::Pose p = c.pose();
    auto res = ik::place_feet(p, c.request);
    ASSERT_TRUE(res.has_value()) << res.error().message();
    const vec3 n = glm::normalize(vec3(-g, 1.0f, 0.0f));
    for (std::size_t i = 0; i < 2; ++i) {
      const ik::Leg& leg = c.request.legs[i];
      const ik::FootResult& f = res->feet[i];
      EXPECT_TRUE(f.hit);
      EXPECT_TRUE(f.reached) << slope_deg << " foot " << i;
      EXPECT_FALSE(f.too_steep);
      EXPECT_NEAR(f.alignment, 1.0f, 1e-6f);
      const vec3 sole = c.sole(leg.ankle, kPlanted);
      EXPECT_LE(std::abs(sole.y - ramp.height_at(sole.x, sole.z)), 1e-3f) << slope_deg << " foot " << i;
      // The foot is turned onto the slope.
      EXPECT_LT(glm::length(c.foot_up(leg.ankle) - n), 1e-4f);
      EXPECT_TRUE(c.knee_forward(leg));
      EXPECT_LT(c.knee_angle(leg), 179.0f);
    }
    // The pelvis came down by what the lower (right) foot needed: its ankle's vertical move.
    const float right_move = res->feet[1].target.y - right0.y;
    EXPECT_LT(right_move, 0.0f);
    EXPECT_NEAR(res->pelvis_drop, right_move, 1e-6f);
    EXPECT_GT(res->feet[0].target.y - left0.y, 0.0f);
    EXPECT_TRUE(c.finite());
  }
}

TEST(FootPlacement, OnStepsTheLowerStepSetsThePelvisDrop) {
  // Two boxes' tops: x > 0 (the left foot) 12 cm up, x < 0 (the right foot) 18 cm down.
  const std::vector<vec3> p{{0, 0.12f, -1}, {1, 0.12f, -1}, {1, 0.12f, 1}, {0, 0.12f, 1},
                            {-1, -0.18f, -1}, {0, -0.18f, -1}, {0, -0.18f, 1}, {-1, -0.18f, 1}};
  const ik::TriangleGround steps = ik::TriangleGround::create(p, {0, 1, 2, 0, 2, 3, 4, 5, 6, 4, 6, 7}).value();
  Character c;
  c.request.ground = &steps;
  ik::Pose v = c.pose();
  auto res = ik::place_feet(v, c.request);
  ASSERT_TRUE(res.has_value());
  EXPECT_NEAR(res->pelvis_drop, -0.18f, 1e-5f);
  EXPECT_NEAR(res->feet[0].offset, 0.12f, 1e-5f);
  for (std::size_t i = 0; i < 2; ++i) {
    const ik::Leg& leg = c.request.legs[i];
    EXPECT_TRUE(res->feet[i].reached) << i;
    const vec3 sole = c.sole(leg.ankle, kPlanted);
    EXPECT_NEAR(sole.y, i == 0 ? 0.12f : -0.18f, 1e-3f) << i;
    EXPECT_TRUE(c.knee_forward(leg));
    EXPECT_LT(c.knee_angle(leg), 179.0f);
  }
  // The upper foot's leg bends more than in the animation, the lower one keeps its bend.
  Character anim;
  EXPECT_LT(c.knee_angle(c.request.legs[0]), anim.knee_angle(anim.request.legs[0]) - 10.0f);
  EXPECT_NEAR(c.knee_angle(c.request.legs[1]), anim.knee_angle(anim.request.legs[1]), 0.05f);
}

TEST(FootPlacement, LiftedFeetKeepTheirAnimationAndAlignmentFades) {
  static float s_g = std::tan(20 * kDeg);
  const ik::HeightfieldGround ramp = make_heightfield([](float x, float) { return s_g * x; });
  float previous = 2.0f;
  for (const float lift : {0.0f, 0.04f, 0.08f, 0.12f, 0.16f}) {
    Character c;
    // Lift the left foot: the ankle `lift` above its planted height (the hip turned back a bit).
    const ik::Leg& leg = c.request.legs[0];
    {
      ik::Pose p = c.pose();
      ik::TwoBoneRequest r;
      r.root = leg.hip, r.mid = leg.knee, r.tip = leg.ankle;
      r.target = c.pos(leg.ankle) + vec3(0, lift, 0);
      r.pole = c.pos(leg.knee) + vec3(0, 0, 1);
      ASSERT_TRUE(ik::solve_two_bone(p, r).has_value());
    }
    const vec3 before = c.pos(leg.ankle);
    c.request.ground = &ramp;
    ik::Pose v = c.pose();
    auto res = ik::place_feet(v, c.request);
    ASSERT_TRUE(res.has_value());
    const ik::FootResult& f = res->feet[0];
    EXPECT_LE(f.alignment, previous);
    previous = f.alignment;
    if (lift <= 0.04f) {
      EXPECT_NEAR(f.alignment, 1.0f, 1e-5f);
    }
    if (lift >= 0.15f) {
      EXPECT_NEAR(f.alignment, 0.0f, 1e-6f);
    }
    // The ankle keeps its lift above the real ground under it.
    const float ground = ramp.height_at(before.x, before.z);
    if (f.alignment == 0.0f) {
      EXPECT_NEAR(c.pos(leg.ankle).y - ground, before.y, 1e-4f);
    }
  }
}

TEST(FootPlacement, SteepUnreachableAndMissingGroundAreReported) {
  Character base;
  // 60-degree ramp, feet align only to max_slope (45).
  {
    static float s_g = std::tan(60 * kDeg);
    const ik::HeightfieldGround steep = make_heightfield([](float, float z) { return -s_g * z; });
    Character c;
    c.request.ground = &steep;
    c.request.max_slope = 45 * kDeg;
    c.request.max_raise = 1.0f;
    ik::Pose v = c.pose();
    auto res = ik::place_feet(v, c.request);
    ASSERT_TRUE(res.has_value());
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_TRUE(res->feet[i].too_steep);
      const vec3 up = c.foot_up(c.request.legs[i].ankle);
      EXPECT_NEAR(std::acos(std::clamp(up.y, -1.0f, 1.0f)), 45 * kDeg, 1e-3f);
    }
  }
  // Ground 1.2 m below: the pelvis drops max_drop and the feet do not get there.
  {
    const ik::HeightfieldGround pit = make_heightfield([](float, float) { return -1.2f; });
    Character c;
    c.request.ground = &pit;
    c.request.ray_below = 2.0f;
    ik::Pose v = c.pose();
    auto res = ik::place_feet(v, c.request);
    ASSERT_TRUE(res.has_value());
    EXPECT_NEAR(res->pelvis_drop, -c.request.max_drop, 1e-6f);
    EXPECT_FALSE(res->feet[0].reached);
    EXPECT_FALSE(res->feet[1].reached);
    EXPECT_TRUE(c.finite());
  }
  // No ground under the feet: nothing moves.
  {
    const ik::HeightfieldGround far = ik::HeightfieldGround::create(2, 2, vec2(10, 10), 1.0f, {0, 0, 0, 0}).value();
    Character c;
    c.request.ground = &far;
    ik::Pose v = c.pose();
    auto res = ik::place_feet(v, c.request);
    ASSERT_TRUE(res.has_value());
    EXPECT_FALSE(res->feet[0].hit);
    EXPECT_EQ(res->pelvis_drop, 0.0f);
    for (std::size_t j = 0; j < c.model.size(); ++j) EXPECT_LT(glm::length(c.pos(int(j)) - base.pos(int(j))), 1e-5f);
  }
  // Weight 0: the pose is untouched; bad requests are errors.
  {
    const ik::HeightfieldGround flat = make_heightfield([](float, float) { return 0.3f; });
    Character c;
    c.request.ground = &flat;
    c.request.weight = 0.0f;
    ik::Pose v = c.pose();
    ASSERT_TRUE(ik::place_feet(v, c.request).has_value());
    for (std::size_t j = 0; j < c.model.size(); ++j) EXPECT_EQ(c.model[j], base.model[j]);
    c.request.weight = 1.0f;
    c.request.ground = nullptr;
    EXPECT_FALSE(ik::place_feet(v, c.request).has_value());
    c.request.ground = &flat;
    std::swap(c.request.legs[0].hip, c.request.legs[0].ankle);
    auto e = ik::place_feet(v, c.request);
    ASSERT_FALSE(e.has_value());
    EXPECT_NE(e.error().message().find("not a leg"), std::string::npos) << e.error().message();
  }
}

TEST(FootPlacement, TheContextSmoothsAStepDownOverFrames) {
  const ik::HeightfieldGround low = make_heightfield([](float, float) { return -0.2f; });
  ik::FootPlacementContext ctx;
  ctx.time_constant = 0.1f;
  // Frame 0 on flat ground (no ground offset: a flat field at 0), then the ground drops 20 cm.
  const ik::HeightfieldGround flat = make_heightfield([](float, float) { return 0.0f; });
  float last = 0.0f;
  for (int frame = 0; frame < 60; ++frame) {
    Character c;
    c.request.ground = frame == 0 ? &flat : &low;
    ik::Pose v = c.pose();
    auto res = ik::place_feet(v, c.request, &ctx, 1.0f / 60.0f);
    ASSERT_TRUE(res.has_value());
    if (frame == 0) {
      EXPECT_NEAR(res->pelvis_drop, 0.0f, 1e-6f);
    } else {
      EXPECT_LT(res->pelvis_drop, last);                  // keeps going down
      EXPECT_GT(res->pelvis_drop, -0.2f - 1e-6f);          // never overshoots
      const float expected = -0.2f * (1.0f - std::exp(-float(frame) / 60.0f / 0.1f));
      EXPECT_NEAR(res->pelvis_drop, expected, 1e-4f) << frame;
    }
    last = res->pelvis_drop;
  }
  EXPECT_NEAR(last, -0.2f, 0.001f);
}

}  // namespace
}  // namespace anima
