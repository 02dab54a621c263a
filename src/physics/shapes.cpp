// Shape tests. Rays are clipped against slabs (boxes) or solved as quadratics (spheres, the
// capsule's cylinder); box-box overlap is the separating axis test.
#include "anima/physics/shapes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

namespace anima::physics {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// Slab clipping of a ray against the box [-h, h] (local coordinates): the entry parameter and
// the axis (0-2, signed by which face) it entered through, or -1 when starting inside.
std::optional<RayHit> ray_box_local(const vec3& o, const vec3& d, const vec3& lo, const vec3& hi, float max_t) {
  float t_enter = 0.0f, t_exit = max_t;
  int axis = -1;
  float sign = 0.0f;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0.0f) {
      if (o[i] < lo[i] || o[i] > hi[i]) return std::nullopt;  // parallel and outside the slab
      continue;
    }
    const float inv = 1.0f / d[i];
    float t0 = (lo[i] - o[i]) * inv, t1 = (hi[i] - o[i]) * inv;
    float s = -1.0f;  // entering through the low face: its normal is -axis
    if (t0 > t1) {
      std::swap(t0, t1);
      s = 1.0f;
    }
    if (t0 > t_enter) {
      t_enter = t0;
      axis = i;
      sign = s;
    }
    t_exit = std::min(t_exit, t1);
    if (t_enter > t_exit) return std::nullopt;
  }
  RayHit hit;
  hit.t = t_enter;
  if (axis < 0) {
    hit.normal = -glm::normalize(d);  // started inside
  } else {
    hit.normal = vec3(0.0f);
    hit.normal[axis] = sign;
  }
  return hit;
}

// Smallest root t >= 0 of a t^2 + 2 b t + c = 0 (c > 0: the origin outside), if any.
std::optional<float> entry_root(float a, float b, float c) {
  if (a <= 0.0f) return std::nullopt;
  const float disc = b * b - a * c;
  if (disc < 0.0f || b >= 0.0f) return std::nullopt;  // no real roots, or moving away
  // Both roots positive (c > 0, b < 0); the smaller one, computed without cancellation.
  return c / (-b + std::sqrt(disc));
}

}  // namespace

Aabb Aabb::of(std::span<const vec3> points) {
  if (points.empty()) return {};
  Aabb box{points[0], points[0]};
  for (const vec3& p : points) {
    box.min = glm::min(box.min, p);
    box.max = glm::max(box.max, p);
  }
  return box;
}

bool Aabb::contains(const vec3& p) const {
  return p.x >= min.x && p.y >= min.y && p.z >= min.z && p.x <= max.x && p.y <= max.y && p.z <= max.z;
}

Obb Obb::fit(std::span<const vec3> points, const mat3& axes) {
  Obb box;
  box.axes = axes;
  if (points.empty()) return box;
  const mat3 to_local = glm::transpose(axes);
  vec3 lo(kInf), hi(-kInf);
  for (const vec3& p : points) {
    const vec3 l = to_local * p;
    lo = glm::min(lo, l);
    hi = glm::max(hi, l);
  }
  box.center = axes * ((lo + hi) * 0.5f);
  box.half_extents = (hi - lo) * 0.5f;
  return box;
}

Obb Obb::fit(std::span<const vec3> points) {
  if (points.size() < 2) return fit(points, mat3(1.0f));
  // Covariance about the mean, in double (centimetre rigs have large coordinates).
  glm::dvec3 mean(0.0);
  for (const vec3& p : points) mean += glm::dvec3(p);
  mean /= double(points.size());
  glm::dmat3 cov(0.0);
  for (const vec3& p : points) {
    const glm::dvec3 d = glm::dvec3(p) - mean;
    cov += glm::outerProduct(d, d);
  }
  cov /= double(points.size());
  return fit(points, eigen_symmetric(mat3(cov)).vectors);
}

bool Obb::contains(const vec3& p) const {
  const vec3 l = to_local(p);
  return std::abs(l.x) <= half_extents.x && std::abs(l.y) <= half_extents.y && std::abs(l.z) <= half_extents.z;
}

vec3 Obb::closest_point(const vec3& p) const { return to_world(glm::clamp(to_local(p), -half_extents, half_extents)); }

Aabb Obb::bounds() const {
  // Each world axis' extent is the sum of the box axes' projections onto it.
  const vec3 e = glm::abs(axes[0]) * half_extents.x + glm::abs(axes[1]) * half_extents.y + glm::abs(axes[2]) * half_extents.z;
  return {center - e, center + e};
}

Plane Plane::through(const vec3& point, const vec3& normal) {
  const vec3 n = glm::normalize(normal);
  return {n, glm::dot(n, point)};
}

std::optional<RayHit> raycast(const Ray& ray, const Aabb& box, float max_t) {
  if (glm::dot(ray.direction, ray.direction) == 0.0f) return std::nullopt;
  return ray_box_local(ray.origin, ray.direction, box.min, box.max, max_t);
}

std::optional<RayHit> raycast(const Ray& ray, const Obb& box, float max_t) {
  if (glm::dot(ray.direction, ray.direction) == 0.0f) return std::nullopt;
  const mat3 to_local = glm::transpose(box.axes);
  auto hit = ray_box_local(box.to_local(ray.origin), to_local * ray.direction, -box.half_extents, box.half_extents, max_t);
  if (hit) hit->normal = box.axes * hit->normal;
  return hit;
}

std::optional<RayHit> raycast(const Ray& ray, const Sphere& sphere, float max_t) {
  const vec3 m = ray.origin - sphere.center;
  const float c = glm::dot(m, m) - sphere.radius * sphere.radius;
  const float a = glm::dot(ray.direction, ray.direction);
  if (a == 0.0f) return std::nullopt;
  if (c <= 0.0f) return RayHit{0.0f, -ray.direction / std::sqrt(a)};
  const auto t = entry_root(a, glm::dot(m, ray.direction), c);
  if (!t || *t > max_t) return std::nullopt;
  return RayHit{*t, (m + ray.direction * *t) / sphere.radius};
}

std::optional<RayHit> raycast(const Ray& ray, const Capsule& capsule, float max_t) {
  const float a2 = glm::dot(ray.direction, ray.direction);
  if (a2 == 0.0f) return std::nullopt;
  const vec3 axis = capsule.b - capsule.a;
  const float len2 = glm::dot(axis, axis);
  const float r = capsule.radius;
  {
    const vec3 q = capsule.a + axis * closest_on_segment(capsule.a, capsule.b, ray.origin);
    if (glm::dot(ray.origin - q, ray.origin - q) <= r * r) return RayHit{0.0f, -ray.direction / std::sqrt(a2)};
  }
  std::optional<RayHit> best;
  auto consider = [&](const std::optional<RayHit>& h) {
    if (h && h->t <= max_t && (!best || h->t < best->t)) best = h;
  };
  consider(raycast(ray, Sphere{capsule.a, r}, max_t));
  consider(raycast(ray, Sphere{capsule.b, r}, max_t));
  if (len2 > 0.0f) {
    // The infinite cylinder, in the plane across the axis; kept where the hit lies between the caps.
    const vec3 n = axis / std::sqrt(len2);
    const vec3 m = ray.origin - capsule.a;
    const vec3 d_perp = ray.direction - n * glm::dot(ray.direction, n), m_perp = m - n * glm::dot(m, n);
    const auto t = entry_root(glm::dot(d_perp, d_perp), glm::dot(m_perp, d_perp), glm::dot(m_perp, m_perp) - r * r);
    if (t) {
      const float s = glm::dot(m + ray.direction * *t, n);
      if (s >= 0.0f && s * s <= len2) consider(RayHit{*t, (m_perp + d_perp * *t) / r});
    }
  }
  return best;
}

std::optional<RayHit> raycast(const Ray& ray, const Plane& plane, float max_t) {
  const float s0 = plane.signed_distance(ray.origin);
  const float a2 = glm::dot(ray.direction, ray.direction);
  if (a2 == 0.0f) return std::nullopt;
  if (s0 <= 0.0f) return RayHit{0.0f, -ray.direction / std::sqrt(a2)};
  const float denom = glm::dot(plane.normal, ray.direction);
  if (denom >= 0.0f) return std::nullopt;  // parallel or moving away
  const float t = -s0 / denom;
  if (t > max_t) return std::nullopt;
  return RayHit{t, plane.normal};
}

bool overlap(const Aabb& a, const Aabb& b) {
  return a.min.x <= b.max.x && b.min.x <= a.max.x && a.min.y <= b.max.y && b.min.y <= a.max.y && a.min.z <= b.max.z &&
         b.min.z <= a.max.z;
}

bool overlap(const Obb& a, const Obb& b) {
  // B's axes and center in A's frame: R[i][j] = A_i . B_j, t = A^T (cb - ca).
  float R[3][3], AR[3][3];
  // Near-parallel edges make A_i x B_j almost zero; the epsilon keeps the test conservative
  // (never separated by a degenerate axis) instead of separating on rounding noise.
  const float eps = 1e-6f;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      R[i][j] = glm::dot(a.axes[i], b.axes[j]);
      AR[i][j] = std::abs(R[i][j]) + eps;
    }
  const vec3 d = b.center - a.center;
  const float t[3] = {glm::dot(d, a.axes[0]), glm::dot(d, a.axes[1]), glm::dot(d, a.axes[2])};
  const vec3& ea = a.half_extents;
  const vec3& eb = b.half_extents;
  for (int i = 0; i < 3; ++i) {  // A's face normals
    const float rb = eb[0] * AR[i][0] + eb[1] * AR[i][1] + eb[2] * AR[i][2];
    if (std::abs(t[i]) > ea[i] + rb) return false;
  }
  for (int j = 0; j < 3; ++j) {  // B's face normals
    const float ra = ea[0] * AR[0][j] + ea[1] * AR[1][j] + ea[2] * AR[2][j];
    if (std::abs(t[0] * R[0][j] + t[1] * R[1][j] + t[2] * R[2][j]) > ra + eb[j]) return false;
  }
  for (int i = 0; i < 3; ++i) {  // edge pairs: L = A_i x B_j
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const float ra = ea[i1] * AR[i2][j] + ea[i2] * AR[i1][j];
      const float rb = eb[j1] * AR[i][j2] + eb[j2] * AR[i][j1];
      if (std::abs(t[i2] * R[i1][j] - t[i1] * R[i2][j]) > ra + rb) return false;
    }
  }
  return true;
}

bool overlap(const Sphere& a, const Obb& b) {
  const vec3 q = b.closest_point(a.center);
  return glm::dot(q - a.center, q - a.center) <= a.radius * a.radius;
}

float closest_on_segment(const vec3& a, const vec3& b, const vec3& p) {
  const vec3 ab = b - a;
  const float len2 = glm::dot(ab, ab);
  if (!(len2 > 0.0f)) return 0.0f;
  return std::clamp(glm::dot(p - a, ab) / len2, 0.0f, 1.0f);
}

SymmetricEigen eigen_symmetric(const mat3& m) {
  // Cyclic Jacobi in double: each rotation zeroes one off-diagonal element; a few sweeps reach
  // full precision for 3x3.
  double a[3][3], v[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) a[i][j] = 0.5 * (double(m[j][i]) + double(m[i][j]));  // symmetrized
  for (int sweep = 0; sweep < 50; ++sweep) {
    const double off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    const double diag = a[0][0] * a[0][0] + a[1][1] * a[1][1] + a[2][2] * a[2][2];
    if (off <= 1e-30 * diag || off == 0.0) break;
    for (const auto& [p, q] : {std::pair{0, 1}, std::pair{0, 2}, std::pair{1, 2}}) {
      const double apq = a[p][q];
      if (apq == 0.0) continue;
      const double theta = (a[q][q] - a[p][p]) / (2.0 * apq);
      const double t = (theta >= 0.0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
      const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
      a[p][p] -= t * apq;
      a[q][q] += t * apq;
      a[p][q] = a[q][p] = 0.0;
      const int r = 3 - p - q;
      const double arp = a[r][p], arq = a[r][q];
      a[r][p] = a[p][r] = c * arp - s * arq;
      a[r][q] = a[q][r] = s * arp + c * arq;
      for (int k = 0; k < 3; ++k) {
        const double vkp = v[k][p], vkq = v[k][q];
        v[k][p] = c * vkp - s * vkq;
        v[k][q] = s * vkp + c * vkq;
      }
    }
  }
  std::array<int, 3> order{0, 1, 2};
  std::sort(order.begin(), order.end(), [&](int x, int y) { return a[x][x] > a[y][y]; });
  SymmetricEigen out;
  for (int c = 0; c < 3; ++c) {
    const int k = order[std::size_t(c)];
    out.values[c] = float(a[k][k]);
    out.vectors[c] = glm::normalize(vec3(float(v[0][k]), float(v[1][k]), float(v[2][k])));
  }
  out.vectors[2] = glm::normalize(glm::cross(out.vectors[0], out.vectors[1]));  // right-handed
  return out;
}

}  // namespace anima::physics
