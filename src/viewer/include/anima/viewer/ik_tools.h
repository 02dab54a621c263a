#pragma once
// The viewer's IK tools, apart from GL and ImGui so that tests run them headless:
//
//  - IkRequest: what the IK panel edits (two-bone, look-at, CCD, FABRIK), with its target (and
//    pole) point and the last solve's stats. apply_ik_requests runs the enabled ones in order on
//    the pose the controller evaluated, before the renderer gets it.
//  - Builders: a new request on the selected joint (or a limb found by name), its target at the
//    effector plus a small offset, so enabling it barely moves the pose.
//  - Gizmos: the screen-space math of picking and dragging a target / pole point, and the debug
//    lines that draw them (a box and a cross per target, a cross per pole).
//
// Points are in model space, which is the viewer's world space (its pose has an identity root).
// Pixels are framebuffer pixels, top row first, as ImGui reports the mouse (times the
// framebuffer scale).

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/ik/ik.h"
#include "anima/render/camera.h"
#include "anima/render/debug_draw.h"
#include "anima/skeleton/skeleton.h"

namespace anima::viewer {

enum class IkKind : std::uint8_t { kTwoBone, kAim, kCcd, kFabrik };
const char* to_string(IkKind kind);  // "two-bone", "look-at", "CCD", "FABRIK"

// The aiming joint's local axis that turns toward a look-at target.
enum class AimAxis : std::uint8_t { kPosX, kNegX, kPosY, kNegY, kPosZ, kNegZ };
inline constexpr int kAimAxisCount = 6;
const char* to_string(AimAxis axis);  // "+X" ... "-Z"
vec3 axis_vector(AimAxis axis);
// A local up axis not parallel to the aim axis (+Y, or +Z for the Y axes).
vec3 up_vector(AimAxis axis);

// What the last solve reported. ran == false: the request was off (disabled, weight 0 or failed).
struct IkStats {
  bool ran = false;
  bool reached = false;      // two-bone / chains: the solver's verdict; look-at: on target, not clamped
  float distance = 0.0f;     // two-bone / chains: effector to target after the solve (model units)
  int iterations = 0;        // CCD / FABRIK
  float stretch = 1.0f;      // two-bone: the bone scale applied
  bool clamped = false;      // look-at: the target lay outside the yaw / pitch limits
  float angle_error = 0.0f;  // look-at: radians between the final aim and the (clamped) goal
  float yaw = 0.0f, pitch = 0.0f;  // look-at: the applied turn (radians)
};

struct IkRequest {
  IkKind kind = IkKind::kTwoBone;
  bool enabled = true;
  float weight = 1.0f;
  // Joints, root first. Two-bone: root, mid, tip (3). Look-at: up to 3 ancestors, then the
  // aiming joint. CCD / FABRIK: every joint from the chain root to the tip.
  std::array<int, ik::kMaxChainJoints> joints{};
  std::size_t joint_count = 0;
  vec3 target{0.0f};
  vec3 pole{0.0f};                          // two-bone: the knee / elbow bends toward it
  float soften = 0.0f, max_stretch = 1.0f;  // two-bone (see ik::TwoBoneRequest)
  AimAxis aim_axis = AimAxis::kPosZ;        // look-at
  float aim_limit_deg = 180.0f;             // look-at: |yaw| and |pitch| at most this (pitch <= 90)
  int max_iterations = 64;                  // CCD / FABRIK (CCD needs ~60 to bend a straight leg)
  float tolerance = 1e-4f;                  // CCD / FABRIK, model units
  IkStats stats;
  // The solver's Error message when it refused the request (joints that are not a chain, ...).
  // A failed request is skipped until this is cleared (the panel clears it on any edit), so a
  // bad request costs one error, not one a frame.
  std::string error;

  std::span<const int> chain() const { return {joints.data(), joint_count}; }
  int effector() const { return joint_count > 0 ? joints[joint_count - 1] : -1; }
  bool has_pole() const { return kind == IkKind::kTwoBone; }
};

// ---- building requests ----

// The limb a new two-bone request uses: the selected joint with its parent and grandparent when
// it has both; otherwise the joint named most like a foot whose parent and grandparent are named
// like a lower and upper leg ("foot"/"ankle" <- "calf"/"leg"/"shin"/"knee" <- "thigh"/"upleg"/
// "upper_leg"/"hip", case-insensitive; the tip's name is required). Error when neither exists.
Result<std::array<int, 3>> default_limb(const Skeleton& skeleton, int selected);

// The joint a new look-at request aims: the selected one, else the first named like a head
// (-1 when there is none).
int default_aim_joint(const Skeleton& skeleton, int selected);

// A two-bone request on root -> mid -> tip: the target at the tip plus target_offset (model
// units) along +Y, the pole in front of the mid joint in the limb's bend plane, half a limb
// away (+Z when the limb is straight). Joints out of range are an Error; joints that are not a
// chain are the solver's to report (the panel shows it).
Result<IkRequest> make_two_bone_request(const Skeleton& skeleton, std::span<const mat4> model, int root, int mid,
                                        int tip, float target_offset);
// A look-at request: `joint` aims `axis`, helped by up to `ancestors` (0..3) of its ancestors.
// The target lies aim_distance along the aim axis, so enabling it turns nothing.
Result<IkRequest> make_aim_request(const Skeleton& skeleton, std::span<const mat4> model, int joint, int ancestors,
                                   AimAxis axis, float aim_distance);
// A CCD or FABRIK request on the chain from chain_root (an ancestor of tip) to tip, the target
// at the tip plus target_offset up and forward ((0, 1, 1) / sqrt 2: off a straight leg's line).
Result<IkRequest> make_chain_request(IkKind kind, const Skeleton& skeleton, std::span<const mat4> model, int chain_root,
                                     int tip, float target_offset);

// Edits that keep a request consistent (each clears its error).
// The look-at chain: `joint` and up to `ancestors` (clamped to 0..3 and to the joint's depth).
Status set_aim_chain(IkRequest& request, const Skeleton& skeleton, int joint, int ancestors);
// The CCD / FABRIK chain from chain_root down to tip (chain_root must be an ancestor of tip).
Status set_chain(IkRequest& request, const Skeleton& skeleton, int chain_root, int tip);
// The ancestor `levels` up from joint (as far as there is one); joint itself for 0.
int ancestor_of(const Skeleton& skeleton, int joint, int levels);

// ---- running them ----

// Runs the enabled requests with weight > 0 in order on the pose, each on what the ones before
// left, and records their stats. A request the solver refuses changes nothing and keeps the
// Error's message in `error` (then is skipped); the others still run. No allocation (but for
// that message).
void apply_ik_requests(std::span<IkRequest> requests, ik::Pose& pose);

// ---- gizmos: picking and dragging in the 3D view ----

// Where the 3D view lies in the framebuffer (pixels, top row first). Its aspect is the camera's.
struct ViewRect {
  float x = 0.0f, y = 0.0f, width = 1.0f, height = 1.0f;
  float aspect() const { return width / height; }
};

// The pixel a point projects to; nullopt behind the eye.
std::optional<vec2> project_to_pixel(const render::Camera& camera, const ViewRect& view, const vec3& point);
// The ray from the eye through a pixel: its origin (the eye) and unit direction.
std::pair<vec3, vec3> ray_through_pixel(const render::Camera& camera, const ViewRect& view, vec2 pixel);
// Model units one pixel spans at the point's depth (its distance along the view direction);
// 0 behind the eye.
float units_per_pixel(const render::Camera& camera, const ViewRect& view, const vec3& point);
// The point dragged by delta_px in the camera-facing plane through it: the point of that plane
// under (its pixel + delta), so it stays under the mouse. Unchanged when behind the eye.
vec3 drag_in_view_plane(const render::Camera& camera, const ViewRect& view, const vec3& point, vec2 delta_px);
// The point moved along the eye's ray through it (it keeps its pixel): delta_y_px < 0 (mouse up)
// moves it away, by as many units as that many pixels span at its depth. It stays at least
// twice the near plane in front of the eye. Unchanged when behind the eye.
vec3 drag_along_view(const render::Camera& camera, const ViewRect& view, const vec3& point, float delta_y_px);

enum class GizmoPart : std::uint8_t { kTarget, kPole };
struct GizmoHandle {
  int request = -1;
  GizmoPart part = GizmoPart::kTarget;
  bool valid() const { return request >= 0; }
  bool operator==(const GizmoHandle&) const = default;
};
// The point a handle moves (request must be valid: an index into requests).
vec3& gizmo_point(std::span<IkRequest> requests, const GizmoHandle& handle);
// The handle whose point projects nearest `pixel`, less than max_px away (every request's
// target, and two-bone poles; the first of equals); none (request -1) when nothing is that close.
GizmoHandle pick_gizmo(std::span<const IkRequest> requests, const render::Camera& camera, const ViewRect& view,
                       vec2 pixel, float max_px);

// Gizmo colours (linear; drawn on top of the finished picture, where they are written as is).
namespace gizmo_color {
inline constexpr vec4 kTarget{1.0f, 0.9f, 0.1f, 1.0f};    // yellow
inline constexpr vec4 kPole{0.2f, 0.6f, 1.0f, 1.0f};      // sky blue
inline constexpr vec4 kOff{0.55f, 0.55f, 0.55f, 1.0f};    // disabled request
inline constexpr vec4 kFailed{1.0f, 0.15f, 0.1f, 1.0f};   // the solver refused it
inline constexpr vec4 kActive{1.0f, 1.0f, 1.0f, 1.0f};    // grabbed or under the mouse
}  // namespace gizmo_color

// Appends every request's gizmo: at the target a cube of half-size size_px and a 3-axis cross
// twice that long, at a two-bone pole the cross, and thin lines from the effector to the target
// and from the mid joint to the pole (sizes in pixels at the point's depth, so gizmos read the
// same at any zoom). `active` is drawn white. Joints outside `model` are skipped, never read.
void add_gizmo_lines(render::LineList& out, std::span<const IkRequest> requests, std::span<const mat4> model,
                     const render::Camera& camera, const ViewRect& view, const GizmoHandle& active,
                     float size_px = 6.0f);

}  // namespace anima::viewer
