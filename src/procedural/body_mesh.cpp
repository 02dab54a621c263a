// The body mesh: a signed distance field of round cones and ellipsoids around the rest skeleton,
// blended with a polynomial smooth minimum (per body part group, then between groups, so the
// arms do not web onto the torso), polygonised by marching tetrahedra. Marching tetrahedra on a
// Kuhn (6-tetrahedra) split of the grid has no ambiguous cases, so the surface is always a closed
// 2-manifold: every edge is shared by exactly two triangles. Normals come from the field's
// gradient; skin weights from how close each part's surface is, limited to neighbouring joints.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "anima/procedural/humanoid.h"
#include "rig.h"
#include "sdf_mesh.h"

namespace anima::procedural {
namespace {
using namespace detail;

enum Part : int { kSkin, kShirt, kTrousers, kShoes, kPartCount };
enum Group : int { kTorsoGroup, kHeadGroup, kArmLGroup, kArmRGroup, kLegLGroup, kLegRGroup, kGroupCount };

struct Primitive {
  bool ellipsoid = false;
  vec3 a{0}, b{0};           // round cone: segment a-b
  float ra = 0, rb = 0;      // radii at a and b
  vec3 center{0};            // ellipsoid
  glm::mat3 to_local{1.0f};  // rows: ellipsoid axes
  vec3 radii{1};
  int joint = 0, part = 0, group = 0;

  float distance(const vec3& p) const {
    return ellipsoid ? ellipsoid_distance(to_local * (p - center), radii) : round_cone_distance(p, a, b, ra, rb);
  }
};

struct Body {
  std::vector<Primitive> prims;
  std::array<float, kGroupCount> group_blend{};
  std::array<float, kGroupCount> join_blend{};  // blend of each group into the torso

  float distance(const vec3& p) const {
    std::array<float, kGroupCount> g;
    g.fill(1e9f);
    for (const Primitive& pr : prims) {
      const auto gi = static_cast<std::size_t>(pr.group);
      g[gi] = smooth_min(g[gi], pr.distance(p), group_blend[gi]);
    }
    float d = g[kTorsoGroup];
    for (std::size_t i = 1; i < kGroupCount; ++i) d = smooth_min(d, g[i], join_blend[i]);
    return d;
  }
  vec3 gradient(const vec3& p, float eps) const {
    const vec3 dx(eps, 0, 0), dy(0, eps, 0), dz(0, 0, eps);
    const vec3 g(distance(p + dx) - distance(p - dx), distance(p + dy) - distance(p - dy),
                 distance(p + dz) - distance(p - dz));
    const float len = glm::length(g);
    return len > 1e-12f ? g / len : vec3(0, 1, 0);
  }
};

Body make_body(const Rig& rig) {
  const float s = rig.scale;
  Body body;
  body.group_blend = {0.06f * s, 0.03f * s, 0.02f * s, 0.02f * s, 0.02f * s, 0.02f * s};
  body.join_blend = {0.0f, 0.03f * s, 0.025f * s, 0.025f * s, 0.035f * s, 0.035f * s};
  auto j = [&](int joint) { return rig.model[static_cast<std::size_t>(joint)]; };
  auto cone = [&](vec3 a, float ra, vec3 b, float rb, int joint, int part, int group) {
    Primitive p;
    p.a = a, p.b = b, p.ra = ra * s, p.rb = rb * s, p.joint = joint, p.part = part, p.group = group;
    body.prims.push_back(p);
  };
  auto ellipsoid = [&](vec3 c, vec3 radii, glm::mat3 axes, int joint, int part, int group) {
    Primitive p;
    p.ellipsoid = true, p.center = c, p.radii = radii * s, p.to_local = glm::transpose(axes);
    p.joint = joint, p.part = part, p.group = group;
    body.prims.push_back(p);
  };
  const glm::mat3 I(1.0f);
  auto ref = [&](float x, float y, float z) { return vec3(x, y, z) * s; };
  // Torso and neck.
  ellipsoid(ref(0, 0.93f, -0.01f), vec3(0.165f, 0.11f, 0.115f), I, kHips, kTrousers, kTorsoGroup);
  ellipsoid(ref(0, 1.10f, -0.005f), vec3(0.15f, 0.14f, 0.105f), I, kSpine, kShirt, kTorsoGroup);
  ellipsoid(ref(0, 1.30f, -0.01f), vec3(0.17f, 0.17f, 0.108f), I, kChest, kShirt, kTorsoGroup);
  cone(ref(0, 1.44f, -0.02f), 0.06f, ref(0, 1.62f, -0.005f), 0.05f, kNeck, kSkin, kTorsoGroup);
  // Head: skull, jaw, nose.
  ellipsoid(ref(0, 1.695f, 0.01f), vec3(0.078f, 0.105f, 0.098f), I, kHead, kSkin, kHeadGroup);
  ellipsoid(ref(0, 1.635f, 0.035f), vec3(0.06f, 0.055f, 0.07f), I, kHead, kSkin, kHeadGroup);
  ellipsoid(ref(0, 1.68f, 0.105f), vec3(0.014f, 0.022f, 0.02f), I, kHead, kSkin, kHeadGroup);
  for (std::size_t k = 0; k < 2; ++k) {
    const Limb& l = kLimbs[k];
    const int arm = k == 0 ? kArmLGroup : kArmRGroup;
    const int leg = k == 0 ? kLegLGroup : kLegRGroup;
    const float x = l.side;
    cone(ref(0.03f * x, 1.43f, -0.02f), 0.06f, j(l.upper_arm), 0.055f, l.shoulder, kShirt, kTorsoGroup);
    // Arm.
    const vec3 dir = rig.arm_dir(x);
    const vec3 hinge = glm::normalize(glm::cross(dir, vec3(0, 0, 1)));
    const glm::mat3 hand_axes(dir, hinge, glm::cross(dir, hinge));
    cone(j(l.upper_arm), 0.052f, j(l.lower_arm), 0.04f, l.upper_arm, kShirt, arm);
    cone(j(l.lower_arm), 0.038f, j(l.hand), 0.028f, l.lower_arm, kSkin, arm);
    ellipsoid(j(l.hand) + dir * (0.045f * s), vec3(0.052f, 0.022f, 0.046f), hand_axes, l.hand, kSkin, arm);
    ellipsoid(j(l.fingers) + dir * (0.04f * s), vec3(0.048f, 0.018f, 0.042f), hand_axes, l.fingers, kSkin, arm);
    cone(j(l.thumb), 0.016f, j(l.thumb) + (dir * 0.03f + vec3(0, 0, 0.04f)) * s, 0.014f, l.thumb, kSkin, arm);
    // Leg.
    cone(j(l.upper_leg), 0.078f, j(l.lower_leg), 0.052f, l.upper_leg, kTrousers, leg);
    cone(j(l.lower_leg), 0.05f, j(l.foot), 0.036f, l.lower_leg, kTrousers, leg);
    ellipsoid(j(l.lower_leg) + ref(0, -0.12f, -0.015f), vec3(0.05f, 0.1f, 0.05f), I, l.lower_leg, kTrousers, leg);
    const float fx = j(l.foot).x;
    ellipsoid(vec3(fx, 0.045f * s, 0.015f * s), vec3(0.047f, 0.045f, 0.105f), I, l.foot, kShoes, leg);
    ellipsoid(vec3(fx, 0.03f * s, 0.145f * s), vec3(0.046f, 0.03f, 0.065f), I, l.toe, kShoes, leg);
  }
  return body;
}

// Cell size per detail level, for the 1.8 m reference.
float cell_size(int detail) {
  switch (detail) {
    case 1: return 0.045f;
    case 2: return 0.03f;
    default: return 0.02f;
  }
}

}  // namespace

Result<SkinnedMesh> make_humanoid_mesh(const HumanoidOptions& options) {
  ANIMA_CHECK(validate(options));
  const Rig rig = make_rig(options.height_m);
  const Body body = make_body(rig);
  const float h = cell_size(options.mesh_detail) * rig.scale;

  // Grid over the primitives' bounds, two cells of margin so the boundary is outside.
  vec3 lo(1e9f), hi(-1e9f);
  for (const Primitive& p : body.prims) {
    if (p.ellipsoid) {
      const float r = std::max(p.radii.x, std::max(p.radii.y, p.radii.z));
      lo = glm::min(lo, p.center - r), hi = glm::max(hi, p.center + r);
    } else {
      lo = glm::min(lo, glm::min(p.a - p.ra, p.b - p.rb)), hi = glm::max(hi, glm::max(p.a + p.ra, p.b + p.rb));
    }
  }
  // Mirror-symmetric about x = 0 (grid planes at multiples of h), so both sides come out alike.
  const float half_width = std::ceil(std::max(hi.x, -lo.x) / h) * h;
  lo.x = -half_width, hi.x = half_width;
  std::vector<vec3> positions;
  std::vector<std::uint32_t> indices;
  mesh_field(body, lo, hi, h, positions, indices);

  SkinnedMesh mesh;
  mesh.name = "humanoid_body";
  mesh.positions = std::move(positions);
  const std::size_t n = mesh.positions.size();
  mesh.normals.resize(n);
  mesh.influences_per_vertex = 4;
  mesh.joints.assign(n * 4, 0);
  mesh.weights.assign(n * 4, 0.0f);
  std::vector<int> vertex_part(n);

  // Skin weights: a joint's distance is that of its nearest primitive surface; the nearest joint
  // and its skeleton neighbours share the vertex with Gaussian falloff over a couple of
  // centimetres, so blending happens only across joints that are connected.
  const float sigma = 0.02f * rig.scale;
  std::array<float, kJointCount> jd{};
  for (std::size_t v = 0; v < n; ++v) {
    const vec3 p = mesh.positions[v];
    mesh.normals[v] = body.gradient(p, 0.25f * h);
    jd.fill(1e9f);
    float best = 1e9f;
    int best_joint = kHips;
    for (const Primitive& pr : body.prims) {
      const float d = pr.distance(p);
      auto& slot = jd[static_cast<std::size_t>(pr.joint)];
      slot = std::min(slot, d);
      if (d < best) best = d, best_joint = pr.joint, vertex_part[v] = pr.part;
    }
    std::array<std::pair<float, int>, kJointCount> cand{};
    std::size_t count = 0;
    for (int jn = 0; jn < kJointCount; ++jn) {
      const bool related = jn == best_joint || kJointParents[static_cast<std::size_t>(jn)] == best_joint ||
                           kJointParents[static_cast<std::size_t>(best_joint)] == jn;
      if (!related || jd[static_cast<std::size_t>(jn)] > 1e8f) continue;
      const float z = (jd[static_cast<std::size_t>(jn)] - best) / sigma;
      cand[count++] = {std::exp(-z * z), jn};
    }
    std::sort(cand.begin(), cand.begin() + static_cast<std::ptrdiff_t>(count), [](auto& a, auto& b) { return a.first > b.first; });
    count = std::min<std::size_t>(count, 4);
    float sum = 0.0f;
    for (std::size_t i = 0; i < count; ++i) sum += cand[i].first;
    for (std::size_t i = 0; i < count; ++i) {
      mesh.joints[v * 4 + i] = static_cast<std::uint16_t>(cand[i].second);
      mesh.weights[v * 4 + i] = cand[i].first / sum;
    }
  }

  // One submesh per part, a triangle going to the part most of its corners belong to.
  std::array<std::vector<std::uint32_t>, kPartCount> by_part;
  for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
    const int a = vertex_part[indices[t]], b = vertex_part[indices[t + 1]], c = vertex_part[indices[t + 2]];
    const int part = (b == c) ? b : a;
    by_part[static_cast<std::size_t>(part)].insert(by_part[static_cast<std::size_t>(part)].end(),
                                                   {indices[t], indices[t + 1], indices[t + 2]});
  }
  for (int part = 0; part < kPartCount; ++part) {
    const auto& tri = by_part[static_cast<std::size_t>(part)];
    if (tri.empty()) continue;
    Submesh sm;
    sm.first_index = static_cast<std::uint32_t>(mesh.indices.size());
    sm.index_count = static_cast<std::uint32_t>(tri.size());
    sm.material = part;
    mesh.submeshes.push_back(sm);
    mesh.indices.insert(mesh.indices.end(), tri.begin(), tri.end());
  }

  mesh.inverse_bind.resize(kJointCount);
  for (std::size_t jn = 0; jn < kJointCount; ++jn)
    mesh.inverse_bind[jn] = glm::inverse(Transform{rig.model[jn], quat(1, 0, 0, 0), vec3(1)}.to_matrix());
  ANIMA_CHECK(mesh.validate(kJointCount));
  return mesh;
}

}  // namespace anima::procedural
