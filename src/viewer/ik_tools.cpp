// The viewer's IK requests, their defaults, and the gizmos' picking, dragging and lines.
#include "anima/viewer/ik_tools.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <initializer_list>
#include <string>
#include <string_view>

namespace anima::viewer {

const char* to_string(IkKind kind) {
  switch (kind) {
    case IkKind::kTwoBone: return "two-bone";
    case IkKind::kAim: return "look-at";
    case IkKind::kCcd: return "CCD";
    case IkKind::kFabrik: return "FABRIK";
  }
  return "?";
}

const char* to_string(AimAxis axis) {
  static constexpr const char* kNames[kAimAxisCount] = {"+X", "-X", "+Y", "-Y", "+Z", "-Z"};
  return kNames[static_cast<int>(axis)];
}

vec3 axis_vector(AimAxis axis) {
  const int i = static_cast<int>(axis);
  vec3 v(0.0f);
  v[i / 2] = i % 2 == 0 ? 1.0f : -1.0f;
  return v;
}

vec3 up_vector(AimAxis axis) {
  return axis == AimAxis::kPosY || axis == AimAxis::kNegY ? vec3(0.0f, 0.0f, 1.0f) : vec3(0.0f, 1.0f, 0.0f);
}

namespace {

bool in_range(const Skeleton& skeleton, int joint) {
  return joint >= 0 && static_cast<std::size_t>(joint) < skeleton.joint_count();
}

Status check_joint(const Skeleton& skeleton, std::span<const mat4> model, int joint, const char* what) {
  if (!in_range(skeleton, joint) || static_cast<std::size_t>(joint) >= model.size())
    return make_error(std::string(what) + " joint " + std::to_string(joint) + " is not in the skeleton (" +
                      std::to_string(skeleton.joint_count()) + " joints)");
  return ok();
}

vec3 position(std::span<const mat4> model, int joint) { return vec3(model[static_cast<std::size_t>(joint)][3]); }

// Whether the joint's name contains any of the (lower-case) words, case-insensitively.
bool named_like(const Skeleton& skeleton, int joint, std::initializer_list<std::string_view> words) {
  std::string name = skeleton.name(static_cast<std::size_t>(joint));
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  return std::any_of(words.begin(), words.end(), [&](std::string_view w) { return name.find(w) != std::string::npos; });
}

}  // namespace

int ancestor_of(const Skeleton& skeleton, int joint, int levels) {
  if (!in_range(skeleton, joint)) return joint;
  for (; levels > 0; --levels) {
    const int p = skeleton.parent(static_cast<std::size_t>(joint));
    if (p < 0) break;
    joint = p;
  }
  return joint;
}

Result<std::array<int, 3>> default_limb(const Skeleton& skeleton, int selected) {
  auto limb_of = [&](int tip) -> std::optional<std::array<int, 3>> {
    const int mid = ancestor_of(skeleton, tip, 1), root = ancestor_of(skeleton, tip, 2);
    if (mid == tip || root == mid) return std::nullopt;  // fewer than two ancestors
    return std::array<int, 3>{root, mid, tip};
  };
  if (in_range(skeleton, selected))
    if (auto limb = limb_of(selected)) return *limb;
  // A foot: the tip's name decides, its parents' names break ties (a "foot_end" under the foot
  // loses to the foot under the calf).
  std::optional<std::array<int, 3>> best;
  int best_score = -1;
  for (std::size_t j = 0; j < skeleton.joint_count(); ++j) {
    const int tip = static_cast<int>(j);
    if (!named_like(skeleton, tip, {"foot", "ankle"})) continue;
    const auto limb = limb_of(tip);
    if (!limb) continue;
    const int score = int(named_like(skeleton, (*limb)[1], {"calf", "leg", "shin", "knee"})) +
                      int(named_like(skeleton, (*limb)[0], {"thigh", "upleg", "upper_leg", "upperleg", "hip"}));
    if (score > best_score) {
      best_score = score;
      best = limb;
    }
  }
  if (best) return *best;
  return make_error(in_range(skeleton, selected)
                        ? "'" + skeleton.name(static_cast<std::size_t>(selected)) +
                              "' has no grandparent: select the limb's tip joint (a foot or a hand)"
                        : std::string("no joint is named like a foot: select the limb's tip joint (a foot or a hand)"));
}

int default_aim_joint(const Skeleton& skeleton, int selected) {
  if (in_range(skeleton, selected)) return selected;
  for (std::size_t j = 0; j < skeleton.joint_count(); ++j)
    if (named_like(skeleton, static_cast<int>(j), {"head"})) return static_cast<int>(j);
  return -1;
}

Result<IkRequest> make_two_bone_request(const Skeleton& skeleton, std::span<const mat4> model, int root, int mid,
                                        int tip, float target_offset) {
  ANIMA_CHECK(check_joint(skeleton, model, root, "root"));
  ANIMA_CHECK(check_joint(skeleton, model, mid, "mid"));
  ANIMA_CHECK(check_joint(skeleton, model, tip, "tip"));
  IkRequest r;
  r.kind = IkKind::kTwoBone;
  r.joints[0] = root;
  r.joints[1] = mid;
  r.joints[2] = tip;
  r.joint_count = 3;
  const vec3 a = position(model, root), b = position(model, mid), c = position(model, tip);
  r.target = c + vec3(0.0f, target_offset, 0.0f);
  // The pole where the mid joint already points (off the root-tip line), so the solve keeps the
  // limb's plane; a straight limb gets +Z (the importers' and the procedural figure's front).
  const float limb = glm::length(b - a) + glm::length(c - b);
  vec3 dir(0.0f, 0.0f, 1.0f);
  const vec3 ac = c - a;
  if (glm::dot(ac, ac) > 0.0f) {
    const vec3 u = glm::normalize(ac);
    const vec3 off = (b - a) - u * glm::dot(b - a, u);
    if (glm::length(off) > 1e-3f * limb) dir = glm::normalize(off);
  }
  r.pole = b + dir * (0.5f * limb);
  return r;
}

Status set_aim_chain(IkRequest& r, const Skeleton& skeleton, int joint, int ancestors) {
  if (!in_range(skeleton, joint))
    return make_error("look-at joint " + std::to_string(joint) + " is not in the skeleton (" +
                      std::to_string(skeleton.joint_count()) + " joints)");
  int chain[4];
  int n = 0;
  chain[n++] = joint;
  for (int k = 0; k < std::clamp(ancestors, 0, 3); ++k) {
    const int p = skeleton.parent(static_cast<std::size_t>(chain[n - 1]));
    if (p < 0) break;
    chain[n++] = p;
  }
  r.joint_count = static_cast<std::size_t>(n);
  for (int i = 0; i < n; ++i) r.joints[static_cast<std::size_t>(i)] = chain[n - 1 - i];  // root first
  r.error.clear();
  return ok();
}

Status set_chain(IkRequest& r, const Skeleton& skeleton, int chain_root, int tip) {
  if (!in_range(skeleton, tip) || !in_range(skeleton, chain_root))
    return make_error("chain joints " + std::to_string(chain_root) + " -> " + std::to_string(tip) +
                      " are not in the skeleton (" + std::to_string(skeleton.joint_count()) + " joints)");
  if (chain_root == tip)
    return make_error("a chain needs two joints or more: pick a chain root above '" +
                      skeleton.name(static_cast<std::size_t>(tip)) + "'");
  std::array<int, ik::kMaxChainJoints> up{};  // tip first
  std::size_t n = 0;
  for (int j = tip; j >= 0 && n < up.size(); j = skeleton.parent(static_cast<std::size_t>(j))) {
    up[n++] = j;
    if (j == chain_root) break;
  }
  if (up[n - 1] != chain_root)
    return make_error("'" + skeleton.name(static_cast<std::size_t>(chain_root)) + "' is not an ancestor of '" +
                      skeleton.name(static_cast<std::size_t>(tip)) + "' within " +
                      std::to_string(ik::kMaxChainJoints) + " joints");
  r.joint_count = n;
  for (std::size_t i = 0; i < n; ++i) r.joints[i] = up[n - 1 - i];
  r.error.clear();
  return ok();
}

Result<IkRequest> make_aim_request(const Skeleton& skeleton, std::span<const mat4> model, int joint, int ancestors,
                                   AimAxis axis, float aim_distance) {
  ANIMA_CHECK(check_joint(skeleton, model, joint, "look-at"));
  IkRequest r;
  r.kind = IkKind::kAim;
  r.aim_axis = axis;
  ANIMA_CHECK(set_aim_chain(r, skeleton, joint, ancestors));
  const mat4& m = model[static_cast<std::size_t>(joint)];
  r.target = vec3(m[3]) + glm::normalize(ik::rotation_of(m) * axis_vector(axis)) * aim_distance;
  return r;
}

Result<IkRequest> make_chain_request(IkKind kind, const Skeleton& skeleton, std::span<const mat4> model, int chain_root,
                                     int tip, float target_offset) {
  if (kind != IkKind::kCcd && kind != IkKind::kFabrik) return make_error("a chain request is CCD or FABRIK");
  ANIMA_CHECK(check_joint(skeleton, model, tip, "tip"));
  IkRequest r;
  r.kind = kind;
  ANIMA_CHECK(set_chain(r, skeleton, chain_root, tip));
  // Up and forward: a target on the line of a straight chain (a leg, offset straight up) leaves
  // CCD and FABRIK without a direction to bend, so they would not move at all.
  r.target = position(model, tip) + glm::normalize(vec3(0.0f, 1.0f, 1.0f)) * target_offset;
  return r;
}

void apply_ik_requests(std::span<IkRequest> requests, ik::Pose& pose) {
  for (IkRequest& r : requests) {
    r.stats = {};
    if (!r.enabled || !r.error.empty() || !(r.weight > 0.0f)) continue;
    switch (r.kind) {
      case IkKind::kTwoBone: {
        ik::TwoBoneRequest q;
        q.root = r.joints[0];
        q.mid = r.joints[1];
        q.tip = r.joints[2];
        q.target = r.target;
        q.pole = r.pole;
        q.soften = r.soften;
        q.max_stretch = r.max_stretch;
        q.weight = r.weight;
        const auto res = r.joint_count == 3 ? ik::solve_two_bone(pose, q)
                                            : Result<ik::TwoBoneResult>(make_error("two-bone IK needs 3 joints"));
        if (!res) {
          r.error = res.error().message();
          continue;
        }
        r.stats.reached = res->reached;
        r.stats.distance = res->distance;
        r.stats.stretch = res->stretch;
        break;
      }
      case IkKind::kAim: {
        std::array<ik::AimJoint, ik::kMaxAimJoints> chain{};
        const std::size_t n = std::min(r.joint_count, chain.size());
        for (std::size_t i = 0; i < n; ++i) chain[i] = {r.joints[i], 1.0f};
        ik::AimRequest q;
        q.chain = std::span<const ik::AimJoint>(chain.data(), n);
        q.target = r.target;
        q.aim_axis = axis_vector(r.aim_axis);
        q.up_axis = up_vector(r.aim_axis);
        const float limit = glm::radians(std::clamp(r.aim_limit_deg, 0.0f, 180.0f));
        q.min_yaw = -limit;
        q.max_yaw = limit;
        q.max_pitch = std::min(limit, glm::radians(90.0f));
        q.min_pitch = -q.max_pitch;
        q.weight = r.weight;
        const auto res = ik::solve_aim(pose, q);
        if (!res) {
          r.error = res.error().message();
          continue;
        }
        r.stats.clamped = res->clamped;
        r.stats.angle_error = res->error;
        r.stats.yaw = res->yaw;
        r.stats.pitch = res->pitch;
        r.stats.reached = !res->clamped && res->error < 1e-3f;
        break;
      }
      case IkKind::kCcd:
      case IkKind::kFabrik: {
        ik::ChainRequest q;
        q.joints = r.chain();
        q.target = r.target;
        q.max_iterations = r.max_iterations;
        q.tolerance = r.tolerance;
        q.weight = r.weight;
        const auto res = r.kind == IkKind::kCcd ? ik::solve_ccd(pose, q) : ik::solve_fabrik(pose, q);
        if (!res) {
          r.error = res.error().message();
          continue;
        }
        r.stats.reached = res->reached;
        r.stats.distance = res->distance;
        r.stats.iterations = res->iterations;
        break;
      }
    }
    r.stats.ran = true;
  }
}

// ---- gizmos ----

std::optional<vec2> project_to_pixel(const render::Camera& camera, const ViewRect& view, const vec3& point) {
  const vec4 c = camera.view_projection(view.aspect()) * vec4(point, 1.0f);
  if (!(c.w > 0.0f)) return std::nullopt;
  const vec2 ndc = vec2(c) / c.w;
  return vec2(view.x + (ndc.x * 0.5f + 0.5f) * view.width, view.y + (0.5f - ndc.y * 0.5f) * view.height);
}

std::pair<vec3, vec3> ray_through_pixel(const render::Camera& camera, const ViewRect& view, vec2 pixel) {
  // In double: the unprojection goes through a matrix inverse.
  const glm::dmat4 inv = glm::inverse(glm::dmat4(camera.view_projection(view.aspect())));
  const double nx = (double(pixel.x) - view.x) / view.width * 2.0 - 1.0, ny = 1.0 - (double(pixel.y) - view.y) / view.height * 2.0;
  const glm::dvec4 far = inv * glm::dvec4(nx, ny, 1.0, 1.0);
  const vec3 at = vec3(glm::dvec3(far) / far.w);
  return {camera.eye, glm::normalize(at - camera.eye)};
}

float units_per_pixel(const render::Camera& camera, const ViewRect& view, const vec3& point) {
  const vec3 forward = glm::normalize(camera.target - camera.eye);
  const float depth = glm::dot(point - camera.eye, forward);
  if (!(depth > 0.0f)) return 0.0f;
  return 2.0f * depth * std::tan(0.5f * glm::radians(camera.fov_y_deg)) / view.height;
}

vec3 drag_in_view_plane(const render::Camera& camera, const ViewRect& view, const vec3& point, vec2 delta_px) {
  // In double: the far-plane unprojection goes through a matrix inverse.
  const glm::dmat4 vp(camera.view_projection(view.aspect()));
  const glm::dvec4 clip = vp * glm::dvec4(glm::dvec3(point), 1.0);
  if (!(clip.w > 0.0)) return point;
  const glm::dvec2 ndc = glm::dvec2(clip) / clip.w +
                         glm::dvec2(2.0 * delta_px.x / view.width, -2.0 * delta_px.y / view.height);
  glm::dvec4 far = glm::inverse(vp) * glm::dvec4(ndc, 1.0, 1.0);
  far /= far.w;
  // The eye's ray through the new pixel, met with the plane through the point facing the camera.
  const glm::dvec3 eye(camera.eye), forward = glm::normalize(glm::dvec3(camera.target - camera.eye));
  const glm::dvec3 ray = glm::dvec3(far) - eye;
  const double along = glm::dot(ray, forward);
  if (!(along > 0.0)) return point;
  const double t = glm::dot(glm::dvec3(point) - eye, forward) / along;
  return vec3(eye + ray * t);
}

vec3 drag_along_view(const render::Camera& camera, const ViewRect& view, const vec3& point, float delta_y_px) {
  const vec3 ray = point - camera.eye;
  const vec3 forward = glm::normalize(camera.target - camera.eye);
  const float depth = glm::dot(ray, forward), dist = glm::length(ray);
  if (!(depth > 0.0f)) return point;
  const float nearest = 2.0f * camera.near_m * dist / depth;  // 2 x near, measured along the ray
  const float moved = std::max(dist - delta_y_px * units_per_pixel(camera, view, point), nearest);
  return camera.eye + ray * (moved / dist);
}

vec3& gizmo_point(std::span<IkRequest> requests, const GizmoHandle& handle) {
  IkRequest& r = requests[static_cast<std::size_t>(handle.request)];
  return handle.part == GizmoPart::kPole ? r.pole : r.target;
}

GizmoHandle pick_gizmo(std::span<const IkRequest> requests, const render::Camera& camera, const ViewRect& view,
                       vec2 pixel, float max_px) {
  GizmoHandle best;
  float best_d = max_px;
  auto consider = [&](const vec3& p, int request, GizmoPart part) {
    const auto at = project_to_pixel(camera, view, p);
    if (!at) return;
    const float d = glm::length(*at - pixel);
    if (d < best_d) {  // strict: of two at one pixel the first listed wins
      best_d = d;
      best = {request, part};
    }
  };
  for (std::size_t i = 0; i < requests.size(); ++i) {
    consider(requests[i].target, static_cast<int>(i), GizmoPart::kTarget);
    if (requests[i].has_pole()) consider(requests[i].pole, static_cast<int>(i), GizmoPart::kPole);
  }
  return best;
}

namespace {

void add_cross(render::LineList& out, const vec3& p, float half, const vec4& color) {
  for (int axis = 0; axis < 3; ++axis) {
    vec3 d(0.0f);
    d[axis] = half;
    out.add(p - d, p + d, color);
  }
}

}  // namespace

void add_gizmo_lines(render::LineList& out, std::span<const IkRequest> requests, std::span<const mat4> model,
                     const render::Camera& camera, const ViewRect& view, const GizmoHandle& active, float size_px) {
  auto joint_position = [&](int j) -> std::optional<vec3> {
    if (j < 0 || static_cast<std::size_t>(j) >= model.size()) return std::nullopt;
    return vec3(model[static_cast<std::size_t>(j)][3]);
  };
  for (std::size_t i = 0; i < requests.size(); ++i) {
    const IkRequest& r = requests[i];
    const vec4 state = !r.error.empty() ? gizmo_color::kFailed : !r.enabled ? gizmo_color::kOff : vec4(-1.0f);
    auto color_of = [&](GizmoPart part, const vec4& own) {
      if (active == GizmoHandle{static_cast<int>(i), part}) return gizmo_color::kActive;
      return state.x >= 0.0f ? state : own;
    };
    const float s = size_px * units_per_pixel(camera, view, r.target);
    if (s > 0.0f) {
      const vec4 c = color_of(GizmoPart::kTarget, gizmo_color::kTarget);
      std::array<vec3, 8> corners;
      for (int k = 0; k < 8; ++k)
        corners[static_cast<std::size_t>(k)] = r.target + vec3(k & 1 ? s : -s, k & 2 ? s : -s, k & 4 ? s : -s);
      render::add_box(out, corners, c);
      add_cross(out, r.target, 2.0f * s, c);
      if (const auto e = joint_position(r.effector())) out.add(*e, r.target, vec4(vec3(c), 0.5f));
    }
    if (r.has_pole()) {
      const float sp = size_px * units_per_pixel(camera, view, r.pole);
      if (sp > 0.0f) {
        const vec4 c = color_of(GizmoPart::kPole, gizmo_color::kPole);
        add_cross(out, r.pole, 2.0f * sp, c);
        if (const auto m = joint_position(r.joints[1])) out.add(*m, r.pole, vec4(vec3(c), 0.5f));
      }
    }
  }
}

}  // namespace anima::viewer
