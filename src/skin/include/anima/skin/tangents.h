#pragma once
// Tangent generation for meshes with UVs and no tangents, following the definition MikkTSpace
// publishes (Mikkelsen 2008), so normal maps baked against MikkTSpace tangents shade correctly:
//  - per triangle the UV-derivative tangent dP/du and bitangent dP/dv;
//  - at each corner both are projected into the plane of the corner's vertex normal, normalized,
//    and accumulated with the corner's angle (between its two edges, in that plane) as weight;
//  - per vertex the tangent sum is projected again, normalized, and w = +1 / -1 is the sign of
//    dot(cross(n, t), bitangent sum);
//  - triangles with zero area or zero UV area contribute nothing; vertices that end up without a
//    tangent get a unit vector orthogonal to the normal (w = +1);
//  - vertices with the same position, normal and UV (bit for bit) are one vertex: they share
//    the accumulated frame (MikkTSpace welds them; indexed glTF data usually is welded already).
// One tangent per input vertex: unlike MikkTSpace nothing is split, so a vertex shared by faces
// of opposite UV orientation gets the majority's frame (by angle weight).

#include <cstdint>
#include <span>
#include <vector>

#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/skin/mesh.h"

namespace anima::skin {

// out gets one unit tangent (w = handedness) per vertex. positions, normals, uvs and out have
// the same size; indices is a triangle list into them. Error on wrong sizes, an index out of
// range or an index count that is not a multiple of 3; out is untouched then.
Status generate_tangents(std::span<const vec3> positions, std::span<const vec3> normals, std::span<const vec2> uvs,
                         std::span<const std::uint32_t> indices, std::span<vec4> out);

// The same over a mesh's own streams (it needs normals and UVs).
Status generate_tangents(const SkinnedMesh& mesh, std::span<vec4> out);
Result<std::vector<vec4>> generate_tangents(const SkinnedMesh& mesh);

}  // namespace anima::skin
