#pragma once
// A rigid-body world on Bullet with a fixed step: static and dynamic boxes, spheres, capsules
// and planes in anima's types, stepped deterministically (equal inputs in equal order give
// bit-identical states), with the states of the last two steps kept for render interpolation.
// Bullet stays behind this header (pimpl): users include no Bullet header.
#include <memory>
#include <optional>

#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/physics/particles.h"  // PhysicsMaterial
#include "anima/physics/shapes.h"

namespace anima::physics {

struct WorldSettings {
  vec3 gravity{0.0f, -9.81f, 0.0f};
  float step = 1.0f / 60.0f;   // seconds per fixed step
  // Bullet steps per fixed step: fast impacts penetrate up to one substep's travel before the
  // contact pushes back (a 1 m drop: about 3 cm at 1, under 1 cm at 4).
  int substeps = 1;
  int solver_iterations = 10;  // sequential-impulse iterations per step
  // Several contact points per step between convex bodies too (always for convex shapes on
  // planes): boxes rest flat on boxes sooner and sink less into them (a ragdoll's boxes 9 mm into
  // steps instead of 22 mm), at about a third more time in crowded scenes (a dense pile of 136
  // ragdolls: 43 ms per step against 28 ms).
  bool multipoint_convex = true;
  // Keep each contact's friction directions from step to step instead of rebuilding them (Bullet's
  // SOLVER_ENABLE_FRICTION_DIRECTION_CACHING, as its own benchmarks run): a little cheaper in
  // crowds of contacts, and the same behaviour in practice.
  bool cache_friction_directions = false;
};

struct BodyState {
  vec3 position{0.0f};  // of the body's center (a box's center, a capsule's segment midpoint)
  quat rotation{1.0f, 0.0f, 0.0f, 0.0f};
  vec3 linear_velocity{0.0f};
  vec3 angular_velocity{0.0f};
};

class World {
 public:
  // Fails for a non-positive or non-finite step, fewer than 1 substep or solver iteration, bad
  // gravity.
  static Result<World> create(const WorldSettings& settings = {});
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  ~World();

  // Bodies; mass 0 makes a static body. Each returns the body's index (or an error for
  // degenerate sizes, negative or non-finite masses).
  Result<int> add_plane(const Plane& plane, const PhysicsMaterial& material = {});
  Result<int> add_box(const Obb& box, float mass, const PhysicsMaterial& material = {});
  Result<int> add_sphere(const Sphere& sphere, float mass, const PhysicsMaterial& material = {});
  // Along the segment a-b.
  Result<int> add_capsule(const Capsule& capsule, float mass, const PhysicsMaterial& material = {});

  // Joints between two bodies at a world-space pivot, with a world-space frame (orthonormal,
  // right-handed columns) taken at the bodies' current placement; the two bodies stop
  // colliding with each other. Hinge: about frame column 2, angle 0 now, positive turning
  // column 0 toward column 1, limited to [min_angle, max_angle]. Cone-twist: twist about column
  // 0 within +-twist, swing of column 0 within the cone of half angles swing1 (about column 2)
  // and swing2 (about column 1). Returns the joint's index.
  Result<int> add_hinge(int a, int b, const vec3& pivot, const mat3& frame, float min_angle, float max_angle);
  Result<int> add_cone_twist(int a, int b, const vec3& pivot, const mat3& frame, float swing1, float swing2, float twist);
  std::size_t joint_count() const;
  // Joint motors (powered joints). Hinge: drives toward `angle` (radians, the hinge's own angle)
  // within this step, with at most `max_impulse` (N m s) per step. Cone-twist: drives toward the
  // rotation `target` of the child's joint frame in the parent's (as add_cone_twist's frame
  // measures it), with at most `max_impulse` per step normalized by the bodies' inertia (so it is
  // about the angular speed it may change per step, rad/s). Strength 0 turns a motor off.
  void set_hinge_motor(int joint, float angle, float max_impulse);
  void set_cone_twist_motor(int joint, const quat& target, float max_impulse);

  // Puts a body somewhere (a teleport: the interpolation's previous state too).
  void set_transform(int body, const vec3& position, const quat& rotation);
  // Velocity damping (fractions lost per second, Bullet's meaning) and the speeds below which a
  // body may fall asleep after a while (0, 0: never).
  void set_damping(int body, float linear, float angular);
  void set_sleeping(int body, float linear_speed, float angular_speed);
  // Bodies with the same owner (>= 0) never collide with each other (a ragdoll's own bodies,
  // which overlap at the joints); -1 (the default) belongs to nothing.
  void set_collision_owner(int body, int owner);
  // Collision filtering: a body collides with another when each one's group is in the other's
  // mask. Default: group 1, mask all.
  void set_collision_filter(int body, int group, int mask);

  // Where a ray or a sweep met a surface.
  struct SweepHit {
    float fraction = 1.0f;
    vec3 normal{0.0f, 1.0f, 0.0f};
    vec3 point{0.0f};
  };
  // The first body the segment from -> to hits (static or dynamic), with where; -1 for none.
  int raycast_body(const vec3& from, const vec3& to, SweepHit* hit = nullptr) const;
  // The first static surface on the segment from -> to (fraction along it, normal, point).
  std::optional<SweepHit> raycast_static(const vec3& from, const vec3& to) const;
  // Sweeps an upright capsule (a vertical segment of half length `half_height` between the cap
  // centres around `center`, radius `radius`) by `displacement` against the static bodies: the
  // first contact as the fraction of the way (0..1), with the surface's normal there.
  std::optional<SweepHit> sweep_capsule(const vec3& center, float radius, float half_height, const vec3& displacement) const;

  // One fixed step of settings().step seconds (settings().substeps Bullet steps).
  Status step();

  std::size_t body_count() const;
  BodyState state(int body) const;
  // Between the state before the last step (alpha 0) and after it (alpha 1).
  BodyState interpolated(int body, float alpha) const;
  float mass(int body) const;
  void set_velocity(int body, const vec3& linear, const vec3& angular);
  void apply_impulse(int body, const vec3& impulse, const vec3& world_point);
  // Kinetic energy of all dynamic bodies (J).
  float kinetic_energy() const;
  const WorldSettings& settings() const;

 private:
  struct Impl;
  explicit World(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace anima::physics
