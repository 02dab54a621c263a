#pragma once
// Internal to the procedural module: the plain materials its characters are made with (a base
// colour and a roughness, non-metallic: they read well under the renderer's key light).
#include "anima/skin/mesh.h"

namespace anima::procedural::detail {

inline Material plain_material(const char* name, const vec3& colour, float roughness) {
  Material m;
  m.name = name;
  m.base_color = vec4(colour, 1.0f);
  m.roughness = roughness;
  return m;
}

}  // namespace anima::procedural::detail
