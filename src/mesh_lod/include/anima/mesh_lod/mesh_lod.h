#pragma once
// Mesh levels of detail (offline): a skinned mesh simplified with meshoptimizer to a share of its
// triangles within an error bound, each submesh (material) on its own and its borders (UV seams,
// where vertices are split) locked, then compacted: only the vertices the simplified triangles
// use are kept, with every stream (normals, tangents, UVs, colours, skin weights, morph deltas),
// so skinning a far LOD costs what its vertex count says. The vertices kept are original
// vertices: their skin weights and attributes are exact.

#include <span>
#include <vector>

#include "anima/core/result.h"
#include "anima/skin/mesh.h"

namespace anima::mesh_lod {

struct LodOptions {
  float triangle_ratio = 0.5f;  // target share of the triangles, (0, 1]
  float max_error = 0.01f;      // geometric error bound, as a share of the mesh's extent
  bool lock_borders = true;     // keep open edges and seams (a body's UV seams) where they are
};

struct MeshLod {
  SkinnedMesh mesh;
  float triangle_ratio = 1.0f;  // achieved
  float error = 0.0f;           // meshoptimizer's error estimate, in mesh units
};

// Errors: a ratio outside (0, 1], a negative error bound, an invalid mesh.
Result<MeshLod> simplify(const SkinnedMesh& mesh, std::size_t joint_count, const LodOptions& options);

// The largest distance from a vertex of `original` to the surface of `lod` (brute force over
// its triangles; mesh units): what the simplification cost, measured, not estimated.
float surface_deviation(const SkinnedMesh& original, const SkinnedMesh& lod);

}  // namespace anima::mesh_lod
