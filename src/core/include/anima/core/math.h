#pragma once
// Math vocabulary: GLM for the API. Quaternions are glm::quat (memory order x, y, z, w;
// constructor order w, x, y, z). Transforms are translation / rotation / scale, applied
// scale first, then rotation, then translation (as glTF defines node TRS).

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace anima {

using glm::mat4;
using glm::quat;
using glm::vec2;
using glm::vec3;
using glm::vec4;

struct Transform {
  vec3 translation{0.0f};
  quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
  vec3 scale{1.0f};

  static Transform identity() { return {}; }
  mat4 to_matrix() const;
  bool operator==(const Transform&) const = default;
};

// Decomposes an affine matrix into TRS. Shear is lost; negative determinants put the sign on
// scale.x. The rotation is normalized and has w >= 0.
Transform decompose(const mat4& m);

// a * b as matrices would compose (b applied first). Exact for uniform scale; with non-uniform
// scale and rotation in b the result is the best TRS approximation.
Transform compose(const Transform& a, const Transform& b);

// Normalized lerp with shortest-path sign flip; what linear rotation interpolation means here
// (glTF asks for slerp: see slerp_shortest for that).
quat nlerp_shortest(const quat& a, const quat& b, float t);
quat slerp_shortest(const quat& a, const quat& b, float t);

// Largest absolute element difference between two matrices.
float max_abs_difference(const mat4& a, const mat4& b);

}  // namespace anima
