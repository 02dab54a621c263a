#pragma once
// Debug drawing: coloured line lists built on the CPU from poses and vertex streams (joint axes,
// per-joint oriented boxes, the mesh's bounds, normals / tangents / bitangents, a selected
// joint's highlight), and DebugDraw, which draws them with OpenGL.
//
// Data side (no GL): stateless functions that append to a caller-owned LineList. clear() keeps
// the capacity, so a list reused every frame stops allocating once it has grown. They check
// their inputs and return an Error (span sizes, joint indices, lengths), never write past them.
//
// GL side: one program and one dynamic buffer that grows only when a list is larger than any
// before. Lines are screen-space quads (core profile has no wide lines), each draw call either
// depth-tested against what the framebuffer holds or always on top. Use it inside
// SceneRenderer::set_overlay (the scene's multisampled framebuffer and depth) or with any bound
// framebuffer. Colours are linear RGBA (the renderer's framebuffer converts to sRGB).

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/render/camera.h"
#include "anima/render/context.h"
#include "anima/skin/asset.h"

namespace anima::render {

struct LineVertex {
  vec3 position;
  vec4 color;  // linear RGBA
};
static_assert(sizeof(LineVertex) == 28, "debug_line.vert reads 7 floats a vertex");

struct LineList {
  std::vector<LineVertex> vertices;  // two a line

  void clear() { vertices.clear(); }
  bool empty() const { return vertices.empty(); }
  std::size_t line_count() const { return vertices.size() / 2; }
  void add(const vec3& a, const vec3& b, const vec4& color) {
    vertices.push_back({a, color});
    vertices.push_back({b, color});
  }
  void add(const vec3& a, const vec4& color_a, const vec3& b, const vec4& color_b) {
    vertices.push_back({a, color_a});
    vertices.push_back({b, color_b});
  }
};

// Default colours (linear). Axes are x/y/z = red/green/blue; normals, tangents and bitangents
// get hues of their own so they can be told from the axes when both are shown.
namespace debug_color {
inline constexpr vec4 kAxisX{1.0f, 0.0f, 0.0f, 1.0f};
inline constexpr vec4 kAxisY{0.0f, 1.0f, 0.0f, 1.0f};
inline constexpr vec4 kAxisZ{0.0f, 0.0f, 1.0f, 1.0f};
inline constexpr vec4 kNormal{0.0f, 1.0f, 1.0f, 1.0f};     // cyan
inline constexpr vec4 kTangent{1.0f, 0.0f, 1.0f, 1.0f};    // magenta
inline constexpr vec4 kBitangent{1.0f, 1.0f, 0.0f, 1.0f};  // yellow
inline constexpr vec4 kJointBox{1.0f, 0.45f, 0.0f, 1.0f};  // orange
inline constexpr vec4 kMeshBox{1.0f, 1.0f, 1.0f, 1.0f};    // white
inline constexpr vec4 kSphere{0.75f, 0.75f, 0.75f, 1.0f};  // light grey
inline constexpr vec4 kHighlight{1.0f, 0.05f, 0.5f, 1.0f}; // hot pink
}  // namespace debug_color

// A length for axes, normals and tangents that reads well at any scene scale (centimetres or
// metres): a fraction of the scene's largest extent (SceneRenderer::scene_size()).
inline float default_axis_length(float scene_size) { return 0.05f * scene_size; }
inline float default_normal_length(float scene_size) { return 0.02f * scene_size; }

// ---- joint axes ----

// Three lines from frame's origin (column 3) along its x, y and z columns, normalized, so a
// scaled joint (a centimetre rig under a 0.01 root) still gets `length` long axes. A zero
// column gives no line. length must be finite and > 0.
Status add_axes(LineList& out, const mat4& frame, float length);
// The axes of every joint (model: joint model transforms).
Status add_joint_axes(LineList& out, std::span<const mat4> model, float length);

// ---- per-joint oriented boxes ----

// The box of one joint in its bind space (mesh space times the joint's inverse bind matrix):
// the ragdoll-style volume that follows the joint. Empty (vertices == 0) for joints that
// influence no vertex above the threshold.
struct JointBox {
  vec3 min{1e30f};
  vec3 max{-1e30f};
  std::uint32_t vertices = 0;  // how many vertices it was built from
  bool valid() const { return vertices > 0; }
};

// Extends boxes[j] (one per skeleton joint: boxes.size() must be mesh.inverse_bind.size()) by
// every rest-pose vertex whose weight for joint j exceeds min_weight (in [0, 1)), transformed by
// mesh.inverse_bind[j]. Extends rather than resets, so several meshes accumulate.
Status extend_joint_boxes(const SkinnedMesh& mesh, float min_weight, std::span<JointBox> boxes);
// The boxes of all meshes of an asset, one per skeleton joint (allocates: once per asset).
Result<std::vector<JointBox>> compute_joint_boxes(const Asset& asset, float min_weight = 0.2f);

// Box corners in model space: joint_model * (x, y, z, 1) for x in {min.x, max.x} (bit 0), y in
// {min.y, max.y} (bit 1), z in {min.z, max.z} (bit 2).
std::array<vec3, 8> box_corners(const JointBox& box, const mat4& joint_model);
// The 12 edges of a box given by its corners (box_corners's order).
void add_box(LineList& out, const std::array<vec3, 8>& corners, const vec4& color);
// Every valid box posed by its joint (boxes and model have the joint count).
Status add_joint_boxes(LineList& out, std::span<const JointBox> boxes, std::span<const mat4> model,
                       const vec4& color = debug_color::kJointBox);

// ---- whole-mesh bounds of the current pose ----

struct Sphere {
  vec3 center{0.0f};
  float radius = -1.0f;
  bool valid() const { return radius >= 0.0f; }
};
// Axis-aligned bounds of points (invalid when empty).
Bounds bounds_of(std::span<const vec3> points);
// A sphere holding every point: Ritter's centre, then the exact largest distance from it as the
// radius (invalid when empty).
Sphere bounding_sphere(std::span<const vec3> points);
void add_aabb(LineList& out, const Bounds& bounds, const vec4& color = debug_color::kMeshBox);
// Three great circles (in the xy, yz and zx planes) of `segments` lines each (3..1024).
Status add_sphere(LineList& out, const Sphere& sphere, const vec4& color = debug_color::kSphere,
                  int segments = 48);

// ---- vertex frames ----

// A line from every vertex along its normal, `length` long (normals are normalized here; zero
// or non-finite ones are skipped). positions and normals have the same size.
Status add_normals(LineList& out, std::span<const vec3> positions, std::span<const vec3> normals, float length,
                   const vec4& color = debug_color::kNormal);
// Tangent (xyz) and / or bitangent (cross(n, t) * w) lines of every vertex. Vertices whose
// tangent is zero (meshes without tangents capture as zero) are skipped. Same sizes.
Status add_tangents(LineList& out, std::span<const vec3> positions, std::span<const vec3> normals,
                    std::span<const vec4> tangents, float length, bool tangent = true, bool bitangent = true);

// ---- selection ----

// The selected joint, drawn to stand out: the bone to its parent and to each child in `color`,
// its axes at twice axis_length, and its box (when boxes has the joint count and the box is
// valid; boxes may be empty). joint out of range is an Error.
Status add_joint_highlight(LineList& out, const Skeleton& skeleton, std::span<const mat4> model, int joint,
                           std::span<const JointBox> boxes, float axis_length,
                           const vec4& color = debug_color::kHighlight);

// ---- layers (what `anima render --debug` and the viewer turn on) ----

struct DebugLayers {
  bool axes = false;      // joint axes
  bool bounds = false;    // per-joint boxes, the mesh's AABB and bounding sphere
  bool normals = false;   // vertex normals
  bool tangents = false;  // vertex tangents and bitangents
  bool any() const { return axes || bounds || normals || tangents; }
};
// "axes,bounds,normals,tangents" (any of them, comma separated, in any order; repeats are
// fine). An empty or unknown name is an Error naming it and listing the valid ones.
Result<DebugLayers> parse_debug_layers(std::string_view list);

// ---- drawing ----

struct LineStyle {
  bool on_top = false;    // true: no depth test (axes inside a body); false: depth-tested
  float width_px = 1.5f;  // line width in pixels (0.5..32)
};

class DebugDraw {
 public:
  // Compiles the program on `context` (made current). Use on that context's thread.
  static Result<std::unique_ptr<DebugDraw>> create(const GlContext& context);
  ~DebugDraw();
  DebugDraw(const DebugDraw&) = delete;
  DebugDraw& operator=(const DebugDraw&) = delete;

  // Draws the lines into the bound framebuffer and viewport, blended (alpha), never writing
  // depth. Uploads into the one buffer, which is reallocated (to the next power of two) only
  // when the list is larger than its capacity. Leaves blending, depth and the program changed
  // (SceneRenderer's overlay resets them). An empty list draws nothing.
  Status draw(const LineList& lines, const mat4& view_projection, const LineStyle& style = {});

  // Lines the buffer holds before it has to grow (0 before the first draw).
  std::size_t capacity_lines() const { return capacity_lines_; }
  // Times the buffer was (re)allocated.
  int allocations() const { return allocations_; }

 private:
  DebugDraw() = default;
  unsigned program_ = 0, buffer_ = 0, vao_ = 0;
  int u_view_projection_ = -1, u_viewport_ = -1, u_width_ = -1;
  std::size_t capacity_lines_ = 0;
  int allocations_ = 0;
};

// ---- one scene's layers ----

class SceneRenderer;

// The debug layers of the asset a SceneRenderer draws, rebuilt per frame from the renderer's
// pose (what `anima render --debug` and the viewer share). Per-joint boxes are computed once at
// creation; the skinned vertices (for bounds, normals, tangents) are captured from the renderer
// into buffers sized once. Keeps a pointer to the asset: it must outlive this object.
class DebugScene {
 public:
  static Result<DebugScene> create(const Asset& asset, float min_weight = 0.2f);

  // Rebuilds the lines for the renderer's current pose (call after set_pose, before draw).
  // Captures the vertices only when bounds, normals or tangents are on (capture_vertices
  // allocates inside the renderer: fine for a debug view). selected_joint -1: no highlight;
  // otherwise it must be a joint of the asset's skeleton.
  Status update(SceneRenderer& renderer, const DebugLayers& layers, int selected_joint = -1);

  // Depth-tested lines (boxes, bounds, normals, tangents): draw with the scene's depth, i.e. in
  // SceneRenderer's overlay.
  Status draw_depth_tested(DebugDraw& draw, const mat4& view_projection) const;
  // Always-on-top lines (joint axes, then the highlight, wider): in the overlay, or after the
  // scene over everything (the viewer, so the skeleton overlay does not cover the selection).
  Status draw_on_top(DebugDraw& draw, const mat4& view_projection) const;

  const std::vector<JointBox>& boxes() const { return boxes_; }
  LineList depth_tested, on_top, highlight;

 private:
  const Asset* asset_ = nullptr;
  std::vector<JointBox> boxes_;
  std::vector<vec3> positions_, normals_;  // all meshes' vertices, mesh after mesh
  std::vector<vec4> tangents_;
};

}  // namespace anima::render
