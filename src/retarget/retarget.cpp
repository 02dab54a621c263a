// Retargeting a clip: world-space rotation deltas from the rest pose, rest directions aligned,
// the hips' path scaled by leg length, planted feet held by two-bone IK.
#include "anima/retarget/retarget.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "anima/ik/ik.h"
#include "anima/skeleton/skeleton.h"
#include "detail.h"

namespace anima::retarget {

namespace {

constexpr vec3 kUp(0.0f, 1.0f, 0.0f);

quat rotation_of(const mat4& m) {
  return glm::normalize(glm::quat_cast(glm::mat3(glm::normalize(vec3(m[0])), glm::normalize(vec3(m[1])), glm::normalize(vec3(m[2])))));
}

// The shortest rotation taking unit a onto unit b.
quat swing(const vec3& a, const vec3& b) {
  const float c = glm::dot(a, b);
  if (c > 0.999999f) return quat(1.0f, 0.0f, 0.0f, 0.0f);
  if (c < -0.999999f) {
    vec3 axis = glm::cross(a, vec3(1.0f, 0.0f, 0.0f));
    if (glm::length(axis) < 1e-3f) axis = glm::cross(a, vec3(0.0f, 0.0f, 1.0f));
    return glm::angleAxis(3.14159265f, glm::normalize(axis));
  }
  const vec3 axis = glm::cross(a, b);
  return glm::normalize(quat(1.0f + c, axis.x, axis.y, axis.z));
}

float yaw_of(const vec3& forward) { return std::atan2(forward.x, forward.z); }

// The bone a mapped bone points along, for its rest direction: its limb child, else its first
// child joint, else none.
Bone next_bone(Bone b) {
  switch (b) {
    case Bone::kHips: return Bone::kSpine;
    case Bone::kSpine: return Bone::kChest;
    case Bone::kChest: return Bone::kNeck;
    case Bone::kNeck: return Bone::kHead;
    case Bone::kShoulderL: return Bone::kUpperArmL;
    case Bone::kUpperArmL: return Bone::kLowerArmL;
    case Bone::kLowerArmL: return Bone::kHandL;
    case Bone::kShoulderR: return Bone::kUpperArmR;
    case Bone::kUpperArmR: return Bone::kLowerArmR;
    case Bone::kLowerArmR: return Bone::kHandR;
    case Bone::kUpperLegL: return Bone::kLowerLegL;
    case Bone::kLowerLegL: return Bone::kFootL;
    case Bone::kFootL: return Bone::kToeL;
    case Bone::kUpperLegR: return Bone::kLowerLegR;
    case Bone::kLowerLegR: return Bone::kFootR;
    case Bone::kFootR: return Bone::kToeR;
    default: return Bone::kCount;
  }
}

// Rest direction of a bone (model space, unit), or zero when it has none to point along.
vec3 rest_direction(const Skeleton& sk, const BoneMap& map, const std::vector<vec3>& p, Bone b) {
  const int j = map[b];
  int to = -1;
  if (const Bone n = next_bone(b); n != Bone::kCount) to = map[n];
  if (to < 0)
    for (std::size_t k = static_cast<std::size_t>(j) + 1; k < sk.joint_count() && to < 0; ++k)
      if (sk.parent(k) == j) to = static_cast<int>(k);
  if (to < 0) return vec3(0.0f);
  const vec3 d = p[static_cast<std::size_t>(to)] - p[static_cast<std::size_t>(j)];
  return glm::length(d) > 1e-6f ? glm::normalize(d) : vec3(0.0f);
}

float leg_length(const BoneMap& m, const std::vector<vec3>& p, float unit) {
  float sum = 0.0f;
  for (auto [a, b, c] : {std::array{Bone::kUpperLegL, Bone::kLowerLegL, Bone::kFootL}, std::array{Bone::kUpperLegR, Bone::kLowerLegR, Bone::kFootR}})
    sum += glm::length(p[static_cast<std::size_t>(m[b])] - p[static_cast<std::size_t>(m[a])]) +
           glm::length(p[static_cast<std::size_t>(m[c])] - p[static_cast<std::size_t>(m[b])]);
  return 0.5f * sum * unit;
}

struct Contact {
  int side = 0, first = 0, last = 0;  // frames, inclusive
  vec3 hold{0.0f};                    // where the target's ankle is held
};

}  // namespace

Result<Clip> retarget_clip(const Clip& src, const Skeleton& ssk, const Skeleton& tsk, const RetargetOptions& o,
                           const NameOverrides& source_names, const NameOverrides& target_names, RetargetReport* report) {
  if (!(o.source_unit_m > 0.0f) || !(o.target_unit_m > 0.0f) || !(o.sample_rate_hz >= 1.0f && o.sample_rate_hz <= 1000.0f))
    return make_error("units must be > 0 and the sample rate in [1, 1000] Hz", "retarget::retarget_clip");
  ANIMA_CHECK(src.validate(ssk));
  ANIMA_TRY(const BoneMap sm, map_bones(ssk, source_names));
  ANIMA_TRY(const BoneMap tm, map_bones(tsk, target_names));
  const std::vector<vec3> sp = detail::rest_positions(ssk), tp = detail::rest_positions(tsk);
  // Metres everywhere below; the target's clip gets its own unit back at the end.
  const float su = o.source_unit_m, tu = o.target_unit_m;
  const float scale = leg_length(tm, tp, tu) / leg_length(sm, sp, su);
  // Facing: the source turned onto the target's.
  const quat face = glm::angleAxis(yaw_of(detail::facing(tsk, tm)) - yaw_of(detail::facing(ssk, sm)), kUp);
  std::vector<mat4> s_rest(ssk.joint_count()), t_rest(tsk.joint_count());
  ANIMA_CHECK(skeleton::local_to_model(ssk, ssk.rest_pose(), s_rest));
  ANIMA_CHECK(skeleton::local_to_model(tsk, tsk.rest_pose(), t_rest));
  // Per bone: the source's rest rotation (faced), the target's, and the swing from the source's
  // rest direction onto the target's.
  std::array<quat, kBoneCount> s_rest_rot{}, t_rest_rot{}, align_inv{};
  for (std::size_t b = 0; b < kBoneCount; ++b) {
    if (sm.joint[b] < 0 || tm.joint[b] < 0) continue;
    s_rest_rot[b] = face * rotation_of(s_rest[static_cast<std::size_t>(sm.joint[b])]);
    t_rest_rot[b] = rotation_of(t_rest[static_cast<std::size_t>(tm.joint[b])]);
    const vec3 sd = face * rest_direction(ssk, sm, sp, static_cast<Bone>(b)), td = rest_direction(tsk, tm, tp, static_cast<Bone>(b));
    align_inv[b] = glm::length(sd) > 0.0f && glm::length(td) > 0.0f ? glm::conjugate(swing(sd, td)) : quat(1.0f, 0.0f, 0.0f, 0.0f);
  }
  std::vector<int> bone_of(tsk.joint_count(), -1);
  for (std::size_t b = 0; b < kBoneCount; ++b)
    if (sm.joint[b] >= 0 && tm.joint[b] >= 0) bone_of[static_cast<std::size_t>(tm.joint[b])] = static_cast<int>(b);
  // Heights above each rest pose's ground (its lowest joint).
  float s_ground = 1e30f, t_ground = 1e30f;
  for (const vec3& q : sp) s_ground = std::min(s_ground, q.y * su);
  for (const vec3& q : tp) t_ground = std::min(t_ground, q.y * tu);
  const int s_hips = sm[Bone::kHips], t_hips = tm[Bone::kHips];
  const float hips_offset = (tp[static_cast<std::size_t>(t_hips)].y * tu - t_ground) - scale * (sp[static_cast<std::size_t>(s_hips)].y * su - s_ground);
  // The target's root: a joint with no parent above the hips carries the horizontal motion.
  int t_root = t_hips;
  while (tsk.parent(static_cast<std::size_t>(t_root)) >= 0) t_root = tsk.parent(static_cast<std::size_t>(t_root));
  const bool separate_root = t_root != t_hips;
  const vec3 t_forward_rest = detail::facing(tsk, tm);

  const int frames = std::max(2, static_cast<int>(std::floor(src.duration_s * o.sample_rate_hz)) + 1);
  const float dt = src.duration_s / static_cast<float>(frames - 1);
  const std::size_t sn = ssk.joint_count(), tn = tsk.joint_count();
  std::vector<Transform> s_local(sn);
  std::vector<mat4> s_model(sn);
  std::vector<Transform> out(static_cast<std::size_t>(frames) * tn);
  std::vector<vec3> s_ankle(static_cast<std::size_t>(frames) * 2);
  std::vector<vec3> t_ankle(static_cast<std::size_t>(frames) * 2);
  std::vector<float> t_yaw(static_cast<std::size_t>(frames));
  std::vector<mat4> t_model(tn), model(tn);
  std::vector<quat> world(tn);
  std::vector<bool> have(tn, false);
  // The source's ankles over the clip, and its ground: the motion's, not the rest pose's (a
  // capture's rest pose may float or sink; its motion stands on y = 0 or wherever it stood).
  for (int f = 0; f < frames; ++f) {
    ANIMA_CHECK(clip::sample(src, ssk, std::min(src.duration_s, static_cast<float>(f) * dt), s_local));
    ANIMA_CHECK(skeleton::local_to_model(ssk, s_local, s_model));
    for (int side = 0; side < 2; ++side)
      s_ankle[static_cast<std::size_t>(2 * f + side)] = face * (vec3(s_model[static_cast<std::size_t>(sm[side == 0 ? Bone::kFootL : Bone::kFootR])][3]) * su);
  }
  float s_motion_ground = 1e30f;
  for (const vec3& a : s_ankle) s_motion_ground = std::min(s_motion_ground, a.y);
  const float s_ankle_rest = 0.5f * (sp[static_cast<std::size_t>(sm[Bone::kFootL])].y + sp[static_cast<std::size_t>(sm[Bone::kFootR])].y) * su - s_ground;
  s_motion_ground -= s_ankle_rest;
  for (int f = 0; f < frames; ++f) {
    const float t = std::min(src.duration_s, static_cast<float>(f) * dt);
    ANIMA_CHECK(clip::sample(src, ssk, t, s_local));
    ANIMA_CHECK(skeleton::local_to_model(ssk, s_local, s_model));
    // World rotation of every mapped target bone.
    std::fill(have.begin(), have.end(), false);
    for (std::size_t j = 0; j < tn; ++j) {
      if (bone_of[j] < 0) continue;
      const std::size_t b = static_cast<std::size_t>(bone_of[j]);
      const quat s_now = face * rotation_of(s_model[static_cast<std::size_t>(sm.joint[b])]);
      world[j] = glm::normalize(s_now * glm::conjugate(s_rest_rot[b]) * align_inv[b] * t_rest_rot[b]);
      have[j] = true;
    }
    // The hips' place: the source's path scaled by leg length, on the target's ground.
    const vec3 s_hips_pos = face * (vec3(s_model[static_cast<std::size_t>(s_hips)][3]) * su);
    vec3 hips_pos = s_hips_pos * scale;
    hips_pos.y = (s_hips_pos.y - s_motion_ground) * scale + hips_offset + t_ground;
    // The root: under the hips, turned to where the hips face.
    const vec3 hips_forward = world[static_cast<std::size_t>(t_hips)] * glm::conjugate(t_rest_rot[static_cast<std::size_t>(Bone::kHips)]) * t_forward_rest;
    const float yaw = std::atan2(hips_forward.x, hips_forward.z) - yaw_of(t_forward_rest);
    t_yaw[static_cast<std::size_t>(f)] = yaw;
    mat4 root_world(1.0f);
    if (separate_root) root_world = glm::translate(mat4(1.0f), vec3(hips_pos.x, t_ground, hips_pos.z)) * glm::mat4_cast(glm::angleAxis(yaw, kUp));
    // Locals, parents first.
    Transform* local = &out[static_cast<std::size_t>(f) * tn];
    for (std::size_t j = 0; j < tn; ++j) {
      const int parent = tsk.parent(j);
      const mat4 pm = parent < 0 ? mat4(1.0f) : model[static_cast<std::size_t>(parent)];
      Transform l = tsk.rest_pose()[j];
      if (static_cast<int>(j) == t_root && separate_root) {
        l.translation = vec3(root_world[3]) / tu;
        l.rotation = rotation_of(root_world);
      } else if (have[j]) {
        l.rotation = glm::normalize(glm::conjugate(rotation_of(pm)) * world[j]);
      }
      if (static_cast<int>(j) == t_hips) {
        const vec3 pos_parent = vec3(glm::inverse(pm) * vec4(hips_pos / tu, 1.0f));
        l.translation = pos_parent;
      }
      local[j] = l;
      model[j] = pm * l.to_matrix();
    }
    for (int side = 0; side < 2; ++side)
      t_ankle[static_cast<std::size_t>(2 * f + side)] = vec3(model[static_cast<std::size_t>(tm[side == 0 ? Bone::kFootL : Bone::kFootR])][3]) * tu;
  }

  // Contacts in the source: a foot low (near its lowest) and slow.
  std::vector<Contact> contacts;
  const float planted[2] = {tp[static_cast<std::size_t>(tm[Bone::kFootL])].y * tu - t_ground,
                            tp[static_cast<std::size_t>(tm[Bone::kFootR])].y * tu - t_ground};
  if (o.keep_foot_contacts)
    for (int side = 0; side < 2; ++side) {
      float low = 1e30f;
      for (int f = 0; f < frames; ++f) low = std::min(low, s_ankle[static_cast<std::size_t>(2 * f + side)].y);
      int start = -1;
      for (int f = 0; f <= frames; ++f) {
        bool down = false;
        if (f < frames) {
          const vec3 a = s_ankle[static_cast<std::size_t>(2 * f + side)];
          const vec3 b = s_ankle[static_cast<std::size_t>(2 * std::min(f + 1, frames - 1) + side)];
          const vec3 c = s_ankle[static_cast<std::size_t>(2 * std::max(f - 1, 0) + side)];
          const float speed = std::hypot(b.x - c.x, b.z - c.z) / (dt * static_cast<float>(std::min(f + 1, frames - 1) - std::max(f - 1, 0)));
          down = a.y < low + o.contact_height_m && speed < o.contact_speed_mps;
        }
        if (down && start < 0) start = f;
        if (!down && start >= 0) {
          if (f - start >= 3) {
            Contact c{side, start, f - 1, t_ankle[static_cast<std::size_t>(2 * start + side)]};
            c.hold.y = t_ground + planted[side];  // on the ground
            contacts.push_back(c);
          }
          start = -1;
        }
      }
    }
  // Hold each planted foot: two-bone IK of the leg to the hold, faded in and out outside the
  // contact; the foot keeps its retargeted world rotation.
  const int blend = std::max(1, static_cast<int>(std::lround(o.contact_blend_s / dt)));
  std::vector<Transform> local_buf(tn);
  // Leg lengths (target, metres), for the pelvis drop a held foot may need.
  float leg_len[2];
  for (int side = 0; side < 2; ++side) {
    const Bone up = side == 0 ? Bone::kUpperLegL : Bone::kUpperLegR, knee = side == 0 ? Bone::kLowerLegL : Bone::kLowerLegR,
               foot = side == 0 ? Bone::kFootL : Bone::kFootR;
    leg_len[side] = (glm::length(tp[static_cast<std::size_t>(tm[knee])] - tp[static_cast<std::size_t>(tm[up])]) +
                     glm::length(tp[static_cast<std::size_t>(tm[foot])] - tp[static_cast<std::size_t>(tm[knee])])) * tu;
  }
  float max_drop = 0.0f;
  for (int f = 0; f < frames && !contacts.empty(); ++f) {
    Transform* local = &out[static_cast<std::size_t>(f) * tn];
    std::array<float, 2> weight{0.0f, 0.0f};
    std::array<vec3, 2> holds{};
    for (int side = 0; side < 2; ++side)
      for (const Contact& c : contacts) {
        if (c.side != side) continue;
        float cw = 0.0f;
        if (f >= c.first && f <= c.last) cw = 1.0f;
        else if (f < c.first && f >= c.first - blend) cw = 1.0f - static_cast<float>(c.first - f) / static_cast<float>(blend + 1);
        else if (f > c.last && f <= c.last + blend) cw = 1.0f - static_cast<float>(f - c.last) / static_cast<float>(blend + 1);
        if (cw > weight[static_cast<std::size_t>(side)]) weight[static_cast<std::size_t>(side)] = cw, holds[static_cast<std::size_t>(side)] = c.hold;
      }
    if (weight[0] <= 0.0f && weight[1] <= 0.0f) continue;
    // The pelvis drop that puts every held ankle within its leg's reach (the proportions or the
    // hips' height may leave a planted foot short of the ground), weighted like the holds.
    ANIMA_CHECK(skeleton::local_to_model(tsk, std::span<const Transform>(local, tn), t_model));
    float drop = 0.0f;
    for (int side = 0; side < 2; ++side) {
      const float w = weight[static_cast<std::size_t>(side)];
      if (w <= 0.0f) continue;
      const vec3 hip = vec3(t_model[static_cast<std::size_t>(tm[side == 0 ? Bone::kUpperLegL : Bone::kUpperLegR])][3]) * tu;
      const vec3 hold = holds[static_cast<std::size_t>(side)];
      const float reach = 0.98f * leg_len[side];
      const float across = std::hypot(hip.x - hold.x, hip.z - hold.z);
      if (across >= reach) continue;  // out of reach sideways: dropping does not help
      drop = std::max(drop, w * std::max(0.0f, (hip.y - hold.y) - std::sqrt(reach * reach - across * across)));
    }
    max_drop = std::max(max_drop, drop);
    if (drop > 0.0f) {
      Transform& h = local[static_cast<std::size_t>(t_hips)];
      const int parent = tsk.parent(static_cast<std::size_t>(t_hips));
      const mat4 pm = parent < 0 ? mat4(1.0f) : t_model[static_cast<std::size_t>(parent)];
      const vec3 world = vec3(pm * vec4(h.translation, 1.0f)) - vec3(0.0f, drop / tu, 0.0f);
      h.translation = vec3(glm::inverse(pm) * vec4(world, 1.0f));
      ANIMA_CHECK(skeleton::local_to_model(tsk, std::span<const Transform>(local, tn), t_model));
    }
    for (int side = 0; side < 2; ++side) {
      const float w = weight[static_cast<std::size_t>(side)];
      const vec3 hold = holds[static_cast<std::size_t>(side)];
      if (w <= 0.0f) continue;
      const Bone up = side == 0 ? Bone::kUpperLegL : Bone::kUpperLegR, knee = side == 0 ? Bone::kLowerLegL : Bone::kLowerLegR,
                 foot = side == 0 ? Bone::kFootL : Bone::kFootR;
      const quat foot_world = rotation_of(t_model[static_cast<std::size_t>(tm[foot])]);
      std::copy(local, local + tn, local_buf.begin());
      ik::Pose pose{&tsk, local_buf, t_model, mat4(1.0f)};
      ik::TwoBoneRequest r;
      r.root = tm[up];
      r.mid = tm[knee];
      r.tip = tm[foot];
      r.target = hold / tu;
      const vec3 forward = glm::angleAxis(t_yaw[static_cast<std::size_t>(f)], kUp) * t_forward_rest;
      r.pole = vec3(t_model[static_cast<std::size_t>(tm[knee])][3]) + forward / tu;
      r.soften = 0.01f;
      r.weight = w;
      ANIMA_TRY(const ik::TwoBoneResult solved, ik::solve_two_bone(pose, r));
      (void)solved;  // measured on the clip made, below
      const int parent = tsk.parent(static_cast<std::size_t>(tm[foot]));
      local_buf[static_cast<std::size_t>(tm[foot])].rotation =
          glm::normalize(glm::conjugate(rotation_of(t_model[static_cast<std::size_t>(parent)])) * foot_world);
      std::copy(local_buf.begin(), local_buf.end(), local);
      ANIMA_CHECK(skeleton::local_to_model(tsk, std::span<const Transform>(local, tn), t_model));
    }
  }

  // The clip: rotations of every joint, translations of the root and the hips, LINEAR keys.
  Clip c;
  c.name = src.name;
  c.duration_s = src.duration_s;
  c.events = src.events;
  c.joints.resize(tn);
  std::vector<float> times(static_cast<std::size_t>(frames));
  for (int f = 0; f < frames; ++f) times[static_cast<std::size_t>(f)] = f == frames - 1 ? src.duration_s : static_cast<float>(f) * dt;
  for (std::size_t j = 0; j < tn; ++j) {
    JointTrack& track = c.joints[j];
    track.rotation.times = times;
    track.rotation.values.resize(static_cast<std::size_t>(frames));
    const bool moves = static_cast<int>(j) == t_hips || (static_cast<int>(j) == t_root && separate_root);
    if (moves) {
      track.translation.times = times;
      track.translation.values.resize(static_cast<std::size_t>(frames));
    }
    quat prev = out[j].rotation;
    for (int f = 0; f < frames; ++f) {
      const Transform& l = out[static_cast<std::size_t>(f) * tn + j];
      quat q = l.rotation;
      if (glm::dot(q, prev) < 0.0f) q = -q;  // one hemisphere: linear keys interpolate the short way
      prev = q;
      track.rotation.values[static_cast<std::size_t>(f)] = q;
      if (moves) track.translation.values[static_cast<std::size_t>(f)] = l.translation;
    }
  }
  ANIMA_CHECK(c.validate(tsk));

  if (report) {
    RetargetReport& r = *report;
    r = RetargetReport{};
    r.source = sm;
    r.target = tm;
    r.scale = scale;
    r.frames = frames;
    r.contacts = static_cast<int>(contacts.size());
    r.max_pelvis_drop_m = max_drop;
    // Measured on the clip made: sampled at the contact frames' times, the ankles' drift.
    std::vector<Transform> l(tn);
    std::vector<mat4> m(tn);
    const vec3 left_axis = glm::cross(kUp, t_forward_rest);
    // At every key and half-way between keys (what a player sees between them, interpolated).
    for (const Contact& k : contacts) {
      vec3 start(0.0f);
      for (int h = 2 * k.first; h <= 2 * k.last; ++h) {
        const std::size_t f = static_cast<std::size_t>(h / 2);
        const float at = h % 2 == 0 ? times[f] : 0.5f * (times[f] + times[std::min(f + 1, times.size() - 1)]);
        ANIMA_CHECK(clip::sample(c, tsk, at, l));
        ANIMA_CHECK(skeleton::local_to_model(tsk, l, m));
        const vec3 a = vec3(m[static_cast<std::size_t>(tm[k.side == 0 ? Bone::kFootL : Bone::kFootR])][3]) * tu;
        if (h == 2 * k.first) start = a;
        r.max_contact_drift_m = std::max(r.max_contact_drift_m, std::hypot(a.x - start.x, a.z - start.z));
        r.max_contact_float_m = std::max(r.max_contact_float_m, a.y - (t_ground + planted[k.side]));
      }
    }
    for (int f = 0; f < frames; ++f) {
      ANIMA_CHECK(clip::sample(c, tsk, times[static_cast<std::size_t>(f)], l));
      for (const Transform& x : l)
        r.finite = r.finite && std::isfinite(x.translation.x) && std::isfinite(x.translation.y) && std::isfinite(x.translation.z) &&
                   std::isfinite(x.rotation.w) && std::isfinite(x.rotation.x) && std::isfinite(x.rotation.y) && std::isfinite(x.rotation.z);
      // Knees: a forward hinge of 0..160 degrees about the character's left axis (in the knee's
      // rest frame).
      for (Bone knee : {Bone::kLowerLegL, Bone::kLowerLegR}) {
        const std::size_t j = static_cast<std::size_t>(tm[knee]);
        const vec3 axis = glm::normalize(glm::conjugate(rotation_of(t_rest[j])) * left_axis);
        const ik::JointLimit hinge = ik::JointLimit::hinge(axis, 0.0f, 160.0f * 3.14159265f / 180.0f);
        r.max_knee_violation_deg = std::max(r.max_knee_violation_deg, ik::limit_violation(hinge, l[j].rotation, tsk.rest_pose()[j].rotation) * 57.29578f);
      }
    }
  }
  return c;
}

}  // namespace anima::retarget
