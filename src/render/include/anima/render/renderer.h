#pragma once
// SceneRenderer: draws one Asset (all its meshes, skinned to its skeleton) offscreen.
//  - Skinning on the GPU (palette of each mesh in a shader storage buffer, up to 8 influences a
//    vertex), linear blend or dual quaternion, or on the CPU with the skin module's jobs (the
//    vertices are uploaded skinned); switchable between draws. Morph targets are applied before
//    skinning: on the GPU (sparse per-vertex deltas and per-mesh weights in storage buffers,
//    any number of targets) when skinning there, on the CPU otherwise or when gpu_morph is off.
//  - Lighting in linear space with sRGB output: a warm key light, a cool fill light and a
//    sky/ground hemispheric ambient; base colour factor x base colour texture x vertex colour.
//  - 4x MSAA, a fading ground grid on the y = 0 plane, and an optional skeleton overlay (a thin
//    octahedron from each joint to its parent, drawn on top of the meshes).
// Per-frame calls (set_pose, set_morph_weights, render into an Image of the right size) do not
// allocate. The renderer keeps a reference to the asset: the asset must outlive it, and it must
// be used on the thread of its HeadlessContext and destroyed before that context.

#include <cstdint>
#include <functional>
#include <memory>
#include <span>

#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/render/camera.h"
#include "anima/render/context.h"
#include "anima/skin/asset.h"

namespace anima::render {

// Where and how meshes are skinned. GPU and CPU give the same vertices (within 1e-4; the tests
// compare them by transform feedback).
enum class Skinning : std::uint8_t { kGpuLinear = 0, kGpuDualQuat, kCpuLinear, kCpuDualQuat };
const char* to_string(Skinning s);

struct RenderOptions {
  int width = 960;
  int height = 540;
  int msaa_samples = 4;  // 1 turns multisampling off
  // Background, as sRGB bytes / 255 (what the picture shows where nothing is drawn).
  vec3 clear_color{0.62f, 0.68f, 0.75f};
  bool grid = true;
  bool skeleton = false;
  Skinning skinning = Skinning::kGpuLinear;
  bool gpu_morph = true;  // morph on the GPU when skinning on the GPU
  bool wireframe = false;  // meshes as lines
  // Normal and wrinkle maps (off: the interpolated vertex normals, for comparison in the viewer).
  bool normal_maps = true;
};

// How a material is shaded (mesh.frag). Materials without specular or metal-rough maps keep the
// default look (Lambert + a roughness-driven highlight); a metal-rough texture (glTF: G =
// roughness, B = metallic, times the factors) selects GGX PBR; otherwise a specular map selects
// Blinn-Phong with the map as specular colour. Normal / wrinkle maps work with all three.
enum class Shading : std::uint8_t { kDefault = 0, kBlinnPhong = 1, kPbr = 2 };
Shading shading_of(const Material& material);
const char* to_string(Shading s);

class SceneRenderer {
 public:
  // Validates the asset (meshes against the skeleton, material/image indices), uploads meshes,
  // materials and textures. Meshes without normals get smooth normals computed here.
  static Result<std::unique_ptr<SceneRenderer>> create(const GlContext& context, const Asset& asset,
                                                       const RenderOptions& options = {});
  ~SceneRenderer();
  SceneRenderer(const SceneRenderer&) = delete;
  SceneRenderer& operator=(const SceneRenderer&) = delete;

  // Joint model transforms (skeleton.joint_count() of them): rebuilds every mesh's palette and
  // the skeleton overlay. Before the first call the rest pose is used. This is the pose every
  // instance shares: it ends per-instance poses set by set_instances.
  Status set_pose(std::span<const mat4> model);

  // Instancing (a crowd): draw() renders the asset once per transform, one draw call per
  // submesh, each instance placed by its root transform (applied after skinning: the instance's
  // joint model transforms are in its own model space). `poses` is either empty (every instance
  // has set_pose's pose) or instances x joint_count joint model transforms, instance-major, each
  // instance with its own palette (GPU skinning reads it at gl_InstanceID x palette size).
  // Per-instance poses need a GPU skinning mode: with CPU skinning set_instances (and a draw
  // after switching to CPU) returns an Error; CPU modes skin once with the shared pose and
  // instance only the transforms. Empty transforms: back to one instance at the identity.
  // Call it every frame for an animated crowd: it allocates only when the instance count grows
  // past the largest so far. The grid, the blob shadow and the skeleton overlay stay those of
  // set_pose's pose (without instance transforms); capture_vertices gives instance 0.
  Status set_instances(std::span<const mat4> transforms, std::span<const mat4> poses = {});
  std::size_t instance_count() const;                 // 1 without set_instances
  std::span<const mat4> instance_transforms() const;  // identity for the default instance

  // Morph weights of mesh `mesh` (one per morph target; non-finite weights count as 0).
  Status set_morph_weights(std::size_t mesh, std::span<const float> weights);

  void set_skinning(Skinning skinning);
  void set_gpu_morph(bool on);
  void set_skeleton_visible(bool visible) { options_.skeleton = visible; }
  void set_wireframe(bool on) { options_.wireframe = on; }
  void set_grid_visible(bool visible) { options_.grid = visible; }
  void set_normal_maps(bool on) { options_.normal_maps = on; }

  // Wrinkle maps: each material's wrinkle_image (a second tangent-space normal map) replaces the
  // base normal map by k = clamp(dot(mask, weights), 0, 1) per fragment, where mask is the
  // vertex's region mask (4 regions, interpolated) and weights this mesh's region weights
  // (clamped to 0..1, non-finite -> 0; all 0 at creation: no wrinkles). Masks default to
  // (1, 0, 0, 0): the whole mesh is region 0. See skin/wrinkles.h for weights from morph
  // weights or joint angles.
  Status set_wrinkle_weights(std::size_t mesh, std::span<const float, 4> weights);
  Status set_wrinkle_masks(std::size_t mesh, std::span<const vec4> masks);  // vertex_count of them
  const RenderOptions& options() const { return options_; }

  // One static mesh drawn with the scene (terrain, props): model-space triangles no joint moves,
  // shaded like the asset's meshes in the default look (no maps) with base_color (linear) times
  // the per-vertex colours (linear RGBA; empty: white). `normals` has one per vertex, or is
  // empty for smooth normals computed here. Replaces the previous static mesh; empty positions
  // remove it. Drawn after the asset's meshes and before the grid, once (not instanced), in
  // wireframe when the meshes are; capture_vertices, scene_size and the grid ignore it. Without
  // one, draw() is exactly what it was (the golden images). Uploads (allocates): setup time.
  Status set_static_mesh(std::span<const vec3> positions, std::span<const vec3> normals,
                         std::span<const vec4> colors, std::span<const std::uint32_t> indices,
                         const vec4& base_color = vec4(1.0f), float roughness = 0.9f);
  // New vertex colours for the static mesh (its vertex count of them), e.g. a shadow that follows
  // a character: uploads into the existing buffer, no allocation.
  Status set_static_mesh_colors(std::span<const vec4> colors);
  std::size_t static_mesh_vertex_count() const;  // 0 without a static mesh

  // Overlay hook (debug drawing): called by every draw()/render() after the meshes and the grid
  // and before the skeleton overlay (which clears depth, so bones stay on top of the overlay),
  // with the offscreen (multisampled) framebuffer bound and the scene's depth buffer intact:
  // viewport (0, 0, width, height), depth test on (GL_LESS, writes on), blending off, face
  // culling off, polygon mode fill, GL_FRAMEBUFFER_SRGB on (write linear colours). The callback
  // may change any state: afterwards the renderer rebinds its framebuffer and resets the state it
  // relies on (program, VAO, depth, blend, cull, scissor, stencil, colour mask, polygon mode).
  // An empty function removes the hook. It must not call back into this renderer's draw().
  using Overlay = std::function<void(const Camera& camera, const mat4& view_projection)>;
  void set_overlay(Overlay overlay) { overlay_ = std::move(overlay); }
  // Largest extent of the rest pose's bounds (the scale of the grid, the shadow and the bones).
  float scene_size() const;
  // The current joint model transforms (set_pose's, or the rest pose); valid until the next set_pose.
  std::span<const mat4> pose() const;

  // Renders and reads back: out becomes width x height RGBA8, top row first (no allocation when
  // it already has that size).
  Status render(const Camera& camera, Image& out);

  // For windows: renders into the offscreen target without reading back, then copies it into
  // the framebuffer `target_fbo` (0: the window's) at (x, y) with the offscreen size.
  Status draw(const Camera& camera);
  Status present(unsigned target_fbo, int x = 0, int y = 0);
  // New offscreen size (recreates the framebuffers; allocates).
  Status resize(int width, int height);
  // Waits until the GL has executed everything issued so far (glFinish): for timing frames.
  void finish() const;

  // The model-space vertices the mesh shader produces for mesh `mesh` with the current pose,
  // morph weights and skinning (captured by transform feedback; normals unit length). For tests
  // and tools: allocates a capture buffer. Spans have the mesh's vertex count. With instances:
  // instance 0's vertices (its pose and its root transform).
  Status capture_vertices(std::size_t mesh, std::span<vec3> positions, std::span<vec3> normals);
  // The same with the tangents (xyz unit length, w the handedness): the mesh's own or the
  // generated ones; all zero for a mesh that has none and needs none. tangents may be empty.
  Status capture_vertices(std::size_t mesh, std::span<vec3> positions, std::span<vec3> normals,
                          std::span<vec4> tangents);
  // Whether mesh `mesh` carries tangents on the GPU (its own, or generated for a normal map).
  bool has_tangents(std::size_t mesh) const;

 private:
  struct Gpu;
  SceneRenderer(const Asset& asset, const RenderOptions& options);
  Status prepare_vertices();
  Status update_dual_quats();
  void write_palette(std::size_t block, std::span<const mat4> model);
  Status reserve_instances(std::size_t instances, std::size_t blocks);
  void morph_on_cpu(std::size_t mesh);
  void bind_storage();
  const Asset& asset_;
  RenderOptions options_;
  Overlay overlay_;
  std::unique_ptr<Gpu> gpu_;
};

// The rest pose as model transforms (convenience for setup code).
std::vector<mat4> rest_model_transforms(const Skeleton& skeleton);

}  // namespace anima::render
