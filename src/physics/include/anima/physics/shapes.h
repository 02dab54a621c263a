#pragma once
// Collision shapes and the tests between them (the book's physics primer): axis-aligned and
// oriented boxes, spheres, capsules and planes; point containment, closest points, rays, and
// box-box overlap by the separating axis theorem. Plain values and free functions: no
// allocation, thread-safe.
#include <optional>
#include <span>

#include "anima/core/math.h"

namespace anima::physics {

using glm::mat3;

struct Aabb {
  vec3 min{0.0f}, max{0.0f};

  // The smallest box around the points (an empty span gives the zero box).
  static Aabb of(std::span<const vec3> points);
  vec3 center() const { return (min + max) * 0.5f; }
  vec3 half_extents() const { return (max - min) * 0.5f; }
  bool contains(const vec3& p) const;
};

// An oriented box: center + axes * (local point), local points within +-half_extents.
struct Obb {
  vec3 center{0.0f};
  mat3 axes{1.0f};  // orthonormal columns, right-handed
  vec3 half_extents{0.0f};

  // The tightest box around the points with the given axes (orthonormal columns).
  static Obb fit(std::span<const vec3> points, const mat3& axes);
  // A box around the points on their principal axes (the eigenvectors of the points' covariance,
  // largest spread first): the book's OBB fitting. Degenerate sets (one point, a line, a plane)
  // give zero extents along the missing directions.
  static Obb fit(std::span<const vec3> points);

  vec3 to_local(const vec3& p) const { return glm::transpose(axes) * (p - center); }
  vec3 to_world(const vec3& local) const { return center + axes * local; }
  bool contains(const vec3& p) const;
  vec3 closest_point(const vec3& p) const;  // p itself when inside
  float volume() const { return 8.0f * half_extents.x * half_extents.y * half_extents.z; }
  Aabb bounds() const;
};

struct Sphere {
  vec3 center{0.0f};
  float radius = 0.0f;
};

// The points within `radius` of the segment a-b.
struct Capsule {
  vec3 a{0.0f}, b{0.0f};
  float radius = 0.0f;
};

// The points x with dot(normal, x) == offset; `normal` is unit and points out of the solid half
// space (dot(normal, x) < offset is inside).
struct Plane {
  vec3 normal{0.0f, 1.0f, 0.0f};
  float offset = 0.0f;

  static Plane through(const vec3& point, const vec3& normal);
  float signed_distance(const vec3& p) const { return glm::dot(normal, p) - offset; }
};

struct Ray {
  vec3 origin{0.0f};
  vec3 direction{0.0f, 0.0f, 1.0f};  // need not be unit: hits are at origin + t * direction
};

struct RayHit {
  float t = 0.0f;                   // origin + t * direction is the entry point
  vec3 normal{0.0f, 1.0f, 0.0f};    // unit outward normal there (the direction's negative when
                                    // the ray starts inside)
};

// The first entry of the ray into the solid for t in [0, max_t]; a ray starting inside hits at
// t = 0. Nothing for a zero direction.
std::optional<RayHit> raycast(const Ray& ray, const Aabb& box, float max_t);
std::optional<RayHit> raycast(const Ray& ray, const Obb& box, float max_t);
std::optional<RayHit> raycast(const Ray& ray, const Sphere& sphere, float max_t);
std::optional<RayHit> raycast(const Ray& ray, const Capsule& capsule, float max_t);
std::optional<RayHit> raycast(const Ray& ray, const Plane& plane, float max_t);

bool overlap(const Aabb& a, const Aabb& b);
// Separating axis test over the 15 candidate axes (3 + 3 face normals, 9 edge-edge cross
// products; near-parallel edges are guarded so that no axis is a spurious zero).
bool overlap(const Obb& a, const Obb& b);
bool overlap(const Sphere& a, const Obb& b);

// Closest point on the segment a-b to p, as the parameter in [0, 1].
float closest_on_segment(const vec3& a, const vec3& b, const vec3& p);

// Eigen-decomposition of a symmetric 3x3 matrix (cyclic Jacobi): eigenvectors as the columns of
// `vectors` (orthonormal, right-handed) with `values` in decreasing order.
struct SymmetricEigen {
  vec3 values{0.0f};
  mat3 vectors{1.0f};
};
SymmetricEigen eigen_symmetric(const mat3& m);

}  // namespace anima::physics
