#pragma once
// Internal to the procedural module: the head's wrinkle map and the UVs it is drawn in.
#include "anima/skin/mesh.h"

namespace anima::procedural::detail {

// The UVs: the face seen from the front, x in [-0.1, 0.1] m across, y from 0.25 m (v = 0, the
// picture's top) down to 0.05 m.
constexpr float kWrinkleSpanM = 0.2f, kWrinkleTopM = 0.25f;
vec2 head_uv(const vec3& p);

// The wrinkle normal map, size x size texels (tangent space, linear RGBA8).
Image make_head_wrinkle_image(int size);

}  // namespace anima::procedural::detail
