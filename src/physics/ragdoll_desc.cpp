// Ragdoll descriptions: bodies fitted to the skin each humanoid part carries, joints with
// humanoid limits (see ragdoll_desc.h).
#include "anima/physics/ragdoll_desc.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace anima::physics {

namespace {

constexpr float kPi = std::numbers::pi_v<float>;
constexpr float kDeg = kPi / 180.0f;

bool is_limb(BodyPart p) {
  switch (p) {
    case BodyPart::kUpperArmL: case BodyPart::kLowerArmL: case BodyPart::kUpperArmR: case BodyPart::kLowerArmR:
    case BodyPart::kUpperLegL: case BodyPart::kLowerLegL: case BodyPart::kUpperLegR: case BodyPart::kLowerLegR:
      return true;
    default:
      return false;
  }
}

// The next body's part down the chain (whose joint ends this body's bone), or kCount for end
// bodies.
BodyPart next_part(BodyPart p, bool has_spine) {
  switch (p) {
    case BodyPart::kPelvis: return has_spine ? BodyPart::kSpine : BodyPart::kChest;
    case BodyPart::kSpine: return BodyPart::kChest;
    case BodyPart::kChest: return BodyPart::kHead;
    case BodyPart::kUpperArmL: return BodyPart::kLowerArmL;
    case BodyPart::kLowerArmL: return BodyPart::kHandL;
    case BodyPart::kUpperArmR: return BodyPart::kLowerArmR;
    case BodyPart::kLowerArmR: return BodyPart::kHandR;
    case BodyPart::kUpperLegL: return BodyPart::kLowerLegL;
    case BodyPart::kLowerLegL: return BodyPart::kFootL;
    case BodyPart::kUpperLegR: return BodyPart::kLowerLegR;
    case BodyPart::kLowerLegR: return BodyPart::kFootR;
    default: return BodyPart::kCount;
  }
}

// The parent body's part, for the joints.
BodyPart parent_part(BodyPart p, bool has_spine) {
  switch (p) {
    case BodyPart::kSpine: return BodyPart::kPelvis;
    case BodyPart::kChest: return has_spine ? BodyPart::kSpine : BodyPart::kPelvis;
    case BodyPart::kHead: case BodyPart::kUpperArmL: case BodyPart::kUpperArmR: return BodyPart::kChest;
    case BodyPart::kUpperLegL: case BodyPart::kUpperLegR: return BodyPart::kPelvis;
    case BodyPart::kLowerArmL: return BodyPart::kUpperArmL;
    case BodyPart::kHandL: return BodyPart::kLowerArmL;
    case BodyPart::kLowerArmR: return BodyPart::kUpperArmR;
    case BodyPart::kHandR: return BodyPart::kLowerArmR;
    case BodyPart::kLowerLegL: return BodyPart::kUpperLegL;
    case BodyPart::kFootL: return BodyPart::kLowerLegL;
    case BodyPart::kLowerLegR: return BodyPart::kUpperLegR;
    case BodyPart::kFootR: return BodyPart::kLowerLegR;
    default: return BodyPart::kCount;
  }
}

// Half width of a body sized from its bone alone, as a fraction of the bone's length.
float bone_width(BodyPart p) {
  switch (p) {
    case BodyPart::kPelvis: case BodyPart::kSpine: case BodyPart::kChest: return 0.6f;
    case BodyPart::kHead: return 0.45f;
    case BodyPart::kUpperArmL: case BodyPart::kUpperArmR: return 0.14f;
    case BodyPart::kLowerArmL: case BodyPart::kLowerArmR: return 0.12f;
    case BodyPart::kUpperLegL: case BodyPart::kUpperLegR: return 0.15f;
    case BodyPart::kLowerLegL: case BodyPart::kLowerLegR: return 0.12f;
    default: return 0.25f;  // hands, feet
  }
}

struct Limits {
  RagdollJointType type;
  float a, b, c;  // cone-twist: swing1, swing2, twist; hinge: min, max (c unused)
};
// Humanoid ranges (degrees), relative to the rest pose: generous enough for falls, tight enough
// that nothing folds through itself.
Limits limits_of(BodyPart p) {
  switch (p) {
    case BodyPart::kSpine: case BodyPart::kChest: return {RagdollJointType::kConeTwist, 30 * kDeg, 30 * kDeg, 20 * kDeg};
    case BodyPart::kHead: return {RagdollJointType::kConeTwist, 40 * kDeg, 40 * kDeg, 50 * kDeg};
    case BodyPart::kUpperArmL: case BodyPart::kUpperArmR: return {RagdollJointType::kConeTwist, 80 * kDeg, 80 * kDeg, 60 * kDeg};
    case BodyPart::kLowerArmL: case BodyPart::kLowerArmR: return {RagdollJointType::kHinge, 0.0f, 145 * kDeg, 0.0f};
    case BodyPart::kHandL: case BodyPart::kHandR: return {RagdollJointType::kConeTwist, 50 * kDeg, 50 * kDeg, 30 * kDeg};
    case BodyPart::kUpperLegL: case BodyPart::kUpperLegR: return {RagdollJointType::kConeTwist, 70 * kDeg, 70 * kDeg, 30 * kDeg};
    case BodyPart::kLowerLegL: case BodyPart::kLowerLegR: return {RagdollJointType::kHinge, 0.0f, 145 * kDeg, 0.0f};
    default: return {RagdollJointType::kConeTwist, 30 * kDeg, 30 * kDeg, 15 * kDeg};  // feet
  }
}

bool is_knee(BodyPart p) { return p == BodyPart::kLowerLegL || p == BodyPart::kLowerLegR; }

// A unit vector orthogonal to u, preferring the direction of `hint`.
vec3 orthogonal(const vec3& u, const vec3& hint) {
  vec3 v = hint - u * glm::dot(hint, u);
  if (glm::dot(v, v) < 1e-8f) {
    const vec3 other = std::abs(u.x) < 0.9f ? vec3(1, 0, 0) : vec3(0, 1, 0);
    v = other - u * glm::dot(other, u);
  }
  return glm::normalize(v);
}

}  // namespace

float RagdollBody::volume() const {
  if (shape == BodyShape::kCapsule) return kPi * radius * radius * length + 4.0f / 3.0f * kPi * radius * radius * radius;
  return box.volume();
}

Capsule RagdollBody::capsule() const {
  const float half = shape == BodyShape::kCapsule ? 0.5f * length : box.half_extents.x;
  const vec3 u = box.axes[0];
  return {box.center - u * half, box.center + u * half, shape == BodyShape::kCapsule ? radius : 0.0f};
}

const char* shape_name(BodyShape s) { return s == BodyShape::kCapsule ? "capsule" : "box"; }
const char* joint_type_name(RagdollJointType t) { return t == RagdollJointType::kHinge ? "hinge" : "cone_twist"; }

Result<RagdollDesc> build_ragdoll_desc(const Skeleton& sk, std::span<const SkinnedMesh> meshes, const RagdollOptions& opt) {
  if (!(opt.total_mass > 0.0f) || !std::isfinite(opt.total_mass)) return make_error("ragdoll: total mass must be finite and > 0 kg");
  const std::size_t n = sk.joint_count();
  for (std::size_t m = 0; m < meshes.size(); ++m)
    if (auto v = meshes[m].validate(n); !v) return make_error("ragdoll: mesh " + std::to_string(m) + ": " + v.error().what);
  auto parts = map_humanoid(sk, opt.overrides);
  if (!parts) return make_error("ragdoll: " + parts.error().what);

  RagdollDesc desc;
  desc.parts = *parts;
  if (opt.simple)
    for (BodyPart p : {BodyPart::kSpine, BodyPart::kHandL, BodyPart::kHandR, BodyPart::kFootL, BodyPart::kFootR})
      desc.parts.joint[static_cast<std::size_t>(p)] = -1;
  const HumanoidMap& map = desc.parts;
  const bool has_spine = map.joint_of(BodyPart::kSpine) >= 0;
  std::vector<mat4> model(n);
  ANIMA_CHECK(skeleton::local_to_model(sk, sk.rest_pose(), model));
  auto pos = [&](int j) { return vec3(model[std::size_t(j)][3]); };
  float height = 0.0f;
  {
    float lo = pos(0).y, hi = lo;
    for (std::size_t j = 0; j < n; ++j) lo = std::min(lo, pos(int(j)).y), hi = std::max(hi, pos(int(j)).y);
    height = hi - lo;
  }

  // Bodies in part order (parents first), and which body carries each joint.
  std::vector<int> body_of_part(kBodyPartCount, -1);
  for (std::size_t i = 0; i < kBodyPartCount; ++i) {
    if (map.joint[i] < 0) continue;
    body_of_part[i] = int(desc.bodies.size());
    RagdollBody b;
    b.part = static_cast<BodyPart>(i);
    b.joint = map.joint[i];
    desc.bodies.push_back(b);
  }
  desc.body_of_joint.assign(n, body_of_part[std::size_t(BodyPart::kPelvis)]);
  for (std::size_t j = 0; j < n; ++j) {
    for (int a = int(j); a >= 0; a = sk.parent(std::size_t(a))) {
      const BodyPart p = map.part_of(a);
      if (p != BodyPart::kCount) {
        desc.body_of_joint[j] = body_of_part[std::size_t(p)];
        break;
      }
    }
  }

  // Which body each joint's vertices fit: the body of the part carrying the joint in the full
  // 16-part ragdoll, when that part has a body here (else none: a dropped hand's vertices).
  std::vector<int> full_part_body(n, -1);
  for (std::size_t j = 0; j < n; ++j)
    for (int a = int(j); a >= 0; a = sk.parent(std::size_t(a))) {
      const BodyPart p = parts->part_of(a);
      if (p == BodyPart::kCount) continue;
      full_part_body[j] = body_of_part[std::size_t(p)];
      break;
    }
  for (std::size_t j = 0; j < n; ++j)
    if (full_part_body[j] < 0 && parts->part_of(int(j)) == BodyPart::kCount) {
      // Above the pelvis (the root): the pelvis, as body_of_joint says.
      bool below_a_part = false;
      for (int a = int(j); a >= 0 && !below_a_part; a = sk.parent(std::size_t(a))) below_a_part = parts->part_of(a) != BodyPart::kCount;
      if (!below_a_part) full_part_body[j] = desc.body_of_joint[j];
    }
  desc.fit_body_of_joint = full_part_body;
  // Rest-pose skinned vertices, each to the body fitted to its largest-weight joint.
  std::vector<std::vector<vec3>> points(desc.bodies.size());
  for (const SkinnedMesh& mesh : meshes) {
    const std::uint32_t k = mesh.influences_per_vertex;
    if (k == 0) continue;
    for (std::size_t v = 0; v < mesh.vertex_count(); ++v) {
      vec4 p(0.0f);
      float best = -1.0f;
      int dominant = 0;
      for (std::uint32_t i = 0; i < k; ++i) {
        const float w = mesh.weights[v * k + i];
        const int j = mesh.joints[v * k + i];
        if (w <= 0.0f) continue;
        p += (model[std::size_t(j)] * mesh.inverse_bind[std::size_t(j)] * vec4(mesh.positions[v], 1.0f)) * w;
        if (w > best) best = w, dominant = j;
      }
      // Fitted to the body whose part carries the vertex in the full ragdoll: a simple ragdoll's
      // shin is not fattened by the foot it carries.
      if (best > 0.0f && full_part_body[std::size_t(dominant)] >= 0) points[std::size_t(full_part_body[std::size_t(dominant)])].push_back(vec3(p));
    }
  }

  std::vector<bool> has_child(n, false);
  for (std::size_t j = 0; j < n; ++j)
    if (sk.parent(j) >= 0) has_child[std::size_t(sk.parent(j))] = true;
  const vec3 up = map.up, forward = map.forward;
  for (std::size_t bi = 0; bi < desc.bodies.size(); ++bi) {
    RagdollBody& b = desc.bodies[bi];
    const vec3 start = pos(b.joint);
    // The bone: to the next body's joint, else to the end of the main chain below (fingers, toes,
    // head end), else a guess from the parent bone.
    vec3 end = start;
    const BodyPart next = next_part(b.part, has_spine);
    if (next != BodyPart::kCount) {
      end = pos(parts->joint_of(next));  // the wrist or ankle even where the hand or foot has no body
    } else {
      // The centroid of the subtree's leaves: fingertips, the toe, the head's end.
      vec3 sum(0.0f);
      int leaves = 0;
      for (std::size_t c = std::size_t(b.joint) + 1; c < n; ++c) {
        if (has_child[c]) continue;
        int a = int(c);
        while (a > b.joint) a = sk.parent(std::size_t(a));
        if (a == b.joint) sum += pos(int(c)), ++leaves;
      }
      if (leaves > 0) end = sum / float(leaves);
    }
    if (glm::distance(start, end) < 1e-3f * height) {
      const BodyPart parent = parent_part(b.part, has_spine);
      const vec3 from = parent != BodyPart::kCount ? pos(map.joint_of(parent)) : start - up;
      const vec3 dir = b.part == BodyPart::kHead ? up : glm::normalize(start - from);
      end = start + dir * (b.part == BodyPart::kHead ? 0.12f * height : 0.35f * glm::distance(start, from));
    }
    vec3 u = glm::normalize(end - start);
    const float bone = glm::distance(start, end);
    if (b.part == BodyPart::kFootL || b.part == BodyPart::kFootR) {
      // Feet lie flat: the box along the foot's horizontal direction, so that its sole is the
      // ground the foot stands on (a box along the ankle-to-toe bone pokes below it).
      const vec3 flat = u - up * glm::dot(u, up);
      if (glm::length(flat) > 0.2f) u = glm::normalize(flat);
    }
    // The cross-section axes: the points' principal direction across the bone, else forward.
    vec3 across = forward;
    const auto& pts = points[bi];
    if (pts.size() >= 4) {
      glm::dvec3 mean(0.0);
      for (const vec3& p : pts) mean += glm::dvec3(p - u * glm::dot(p, u));
      mean /= double(pts.size());
      glm::dmat3 cov(0.0);
      for (const vec3& p : pts) {
        const glm::dvec3 d = glm::dvec3(p - u * glm::dot(p, u)) - mean;
        cov += glm::outerProduct(d, d);
      }
      across = eigen_symmetric(mat3(cov / double(pts.size()))).vectors[0];
    }
    const vec3 v = orthogonal(u, across), w = glm::cross(u, v);
    const mat3 axes(u, v, w);
    if (pts.size() >= 4) {
      b.box = Obb::fit(pts, axes);
      b.vertex_count = pts.size();
    } else {
      // From the bone alone; torso bones can be short (a hip offset), so at least a tenth of the height.
      const bool torso = b.part == BodyPart::kPelvis || b.part == BodyPart::kSpine || b.part == BodyPart::kChest;
      const float len = torso ? std::max(bone, 0.1f * height) : bone;
      const float r = bone_width(b.part) * len;
      b.box = Obb{(start + end) * 0.5f, axes, vec3(0.5f * len, r, b.part == BodyPart::kFootL || b.part == BodyPart::kFootR ? 0.6f * r : r)};
    }
    if (b.part == BodyPart::kHead) {
      // The head: the capsule inside its fitted box (the skull's extent, whatever the bone; a
      // head without an end site has only a guessed one).
      b.shape = BodyShape::kCapsule;
      b.radius = std::min(0.5f * (b.box.half_extents.y + b.box.half_extents.z), b.box.half_extents.x);
      b.length = std::max(0.0f, 2.0f * (b.box.half_extents.x - b.radius));
    } else if (is_limb(b.part)) {
      // Capsules run along the bone, cap centres on the joints (neighbours overlap there, as the
      // skin does), with the radius that holds 95% of the vertices (a few stray ones, an
      // armpit's, would otherwise fatten the limb).
      b.shape = BodyShape::kCapsule;
      b.length = bone;
      if (pts.size() >= 4) {
        std::vector<float> d;
        d.reserve(pts.size());
        for (const vec3& p : pts) d.push_back(glm::distance(p, start + (end - start) * closest_on_segment(start, end, p)));
        const std::size_t k = std::min(d.size() - 1, std::size_t(0.95 * double(d.size())));
        std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(k), d.end());
        b.radius = d[k];
      } else {
        b.radius = 0.5f * (b.box.half_extents.y + b.box.half_extents.z);
      }
      b.box = Obb{(start + end) * 0.5f, axes, vec3(0.5f * bone + b.radius, b.radius, b.radius)};
    }
  }

  // Masses by volume.
  float volume = 0.0f;
  for (const RagdollBody& b : desc.bodies) volume += b.volume();
  if (!(volume > 0.0f)) return make_error("ragdoll: the bodies have no volume (a degenerate skeleton)");
  for (RagdollBody& b : desc.bodies) b.mass = opt.total_mass * b.volume() / volume;
  desc.total_mass = opt.total_mass;

  // Joints at the child bodies' joints.
  for (std::size_t bi = 0; bi < desc.bodies.size(); ++bi) {
    const RagdollBody& b = desc.bodies[bi];
    const BodyPart parent = parent_part(b.part, has_spine);
    if (parent == BodyPart::kCount) continue;
    const Limits l = limits_of(b.part);
    RagdollJoint jt;
    jt.type = l.type;
    jt.parent = body_of_part[std::size_t(parent)];
    jt.child = int(bi);
    jt.pivot = pos(b.joint);
    const vec3 u = b.box.axes[0];
    // Hinge axes so that positive angles bend the natural way: knees take the shin backward
    // (axis forward x bone), elbows the forearm forward (bone x forward).
    vec3 a = is_knee(b.part) ? glm::cross(forward, u) : glm::cross(u, forward);
    a = glm::dot(a, a) > 1e-8f ? glm::normalize(a) : orthogonal(u, glm::cross(u, up));
    jt.frame = mat3(u, glm::cross(a, u), a);
    if (l.type == RagdollJointType::kHinge) {
      jt.min_angle = l.a, jt.max_angle = l.b;
    } else {
      jt.swing1 = l.a, jt.swing2 = l.b, jt.twist = l.c;
    }
    desc.joints.push_back(jt);
  }
  return desc;
}

}  // namespace anima::physics
