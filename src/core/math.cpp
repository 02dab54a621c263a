#include "anima/core/math.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

namespace anima {

mat4 Transform::to_matrix() const {
  mat4 r = glm::mat4_cast(rotation);
  r[0] *= scale.x;
  r[1] *= scale.y;
  r[2] *= scale.z;
  r[3] = vec4(translation, 1.0f);
  return r;
}

Transform decompose(const mat4& m) {
  Transform t;
  t.translation = vec3(m[3]);
  vec3 c0(m[0]), c1(m[1]), c2(m[2]);
  t.scale = vec3(glm::length(c0), glm::length(c1), glm::length(c2));
  if (glm::dot(glm::cross(c0, c1), c2) < 0.0f) t.scale.x = -t.scale.x;
  glm::mat3 r(t.scale.x != 0.0f ? c0 / t.scale.x : vec3(1, 0, 0),
              t.scale.y != 0.0f ? c1 / t.scale.y : vec3(0, 1, 0),
              t.scale.z != 0.0f ? c2 / t.scale.z : vec3(0, 0, 1));
  quat q = glm::normalize(glm::quat_cast(r));
  if (q.w < 0.0f) q = -q;
  t.rotation = q;
  return t;
}

Transform compose(const Transform& a, const Transform& b) {
  Transform r;
  r.translation = a.translation + a.rotation * (a.scale * b.translation);
  r.rotation = glm::normalize(a.rotation * b.rotation);
  r.scale = a.scale * b.scale;
  return r;
}

quat nlerp_shortest(const quat& a, const quat& b, float t) {
  const float sign = glm::dot(a, b) < 0.0f ? -1.0f : 1.0f;
  return glm::normalize(a * (1.0f - t) + (b * sign) * t);
}

quat slerp_shortest(const quat& a, const quat& b, float t) {
  quat bb = glm::dot(a, b) < 0.0f ? -b : b;
  const float d = std::clamp(glm::dot(a, bb), -1.0f, 1.0f);
  if (d > 0.9995f) return glm::normalize(a * (1.0f - t) + bb * t);
  const float theta = std::acos(d);
  const float s = std::sin(theta);
  return (a * (std::sin((1.0f - t) * theta) / s)) + (bb * (std::sin(t * theta) / s));
}

float max_abs_difference(const mat4& a, const mat4& b) {
  float m = 0.0f;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) m = std::max(m, std::abs(a[c][r] - b[c][r]));
  return m;
}

}  // namespace anima
