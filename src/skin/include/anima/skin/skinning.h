#pragma once
// Skinning jobs: the palette (model * inverse bind) and CPU linear-blend skinning.
// Stateless functions over caller-owned spans; nothing allocates.

#include <cstdint>
#include <span>

#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/skin/mesh.h"

namespace anima::skin {

// palette[j] = model[j] * inverse_bind[j]. All three spans have the skeleton's joint count.
Status build_palette(std::span<const mat4> model, std::span<const mat4> inverse_bind, std::span<mat4> palette);

// Linear-blend skinning of positions and (optionally) normals and tangents.
// Each input stream has vertex_count elements; joints/weights have vertex_count * influences.
// Normals are transformed by the cofactor of the blended matrix (correct under non-uniform
// scale) and renormalized. Empty normal/tangent spans are skipped.
struct LinearSkinningJob {
  std::span<const mat4> palette;
  std::uint32_t influences = 0;
  std::span<const std::uint16_t> joints;
  std::span<const float> weights;
  std::span<const vec3> in_positions;
  std::span<const vec3> in_normals;
  std::span<const vec4> in_tangents;
  std::span<vec3> out_positions;
  std::span<vec3> out_normals;
  std::span<vec4> out_tangents;

  // Checks sizes and joint indices before touching anything.
  Status validate() const;
  Status run() const;
};

// Convenience: a job over a mesh's own streams.
LinearSkinningJob make_skinning_job(const SkinnedMesh& mesh, std::span<const mat4> palette,
                                    std::span<vec3> out_positions, std::span<vec3> out_normals = {},
                                    std::span<vec4> out_tangents = {});

}  // namespace anima::skin
