#pragma once
// A kinematic character capsule: the body a character moves with (later driven by root motion).
// It takes a desired velocity each step and moves by collide-and-slide against the world's static
// bodies: slides along walls, walks up slopes up to max_slope (steeper ones are walls it slides
// down), steps up ledges up to step_height, sticks to the ground going down slopes and steps,
// falls with gravity, and reports its ground contact. Deterministic; no allocation per move.
// It adds no body to the world, only queries its static bodies: there is nothing to remove from
// the world, and destroying it is all it takes (the world must outlive it).
#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/physics_bullet/world.h"

namespace anima::physics_bullet {

struct CapsuleSettings {
  float radius = 0.3f;
  float height = 1.8f;        // total, caps included (> 2 radius)
  float step_height = 0.35f;  // highest ledge it steps onto
  float max_slope = 0.7853982f;  // radians (45 degrees): steepest walkable ground
  float skin = 0.005f;        // kept between the capsule and surfaces so sweeps start free
};

class CharacterCapsule {
 public:
  // Standing with its feet (the bottom of the capsule) at `feet` (finite). Fails for bad sizes.
  static Result<CharacterCapsule> create(const World& world, const vec3& feet, const CapsuleSettings& settings = {});

  // One step of dt seconds (finite, > 0) at the desired horizontal velocity (finite; its
  // vertical part is ignored: gravity, slopes and steps decide the height). Fails, not moving,
  // for bad values.
  Status move(const vec3& velocity, float dt);
  // The horizontal velocity a move at `velocity` would achieve over the next lookahead_s
  // seconds (walls slide it, steps and walkable slopes let it through), without moving: what a
  // character asks of its animation so that it does not run on the spot against a wall. In the
  // air it is `velocity` unchanged; zero for bad values.
  vec3 reachable_velocity(const vec3& velocity, float lookahead_s) const;
  // Leaves the ground at up_speed m/s (finite, > 0); the next moves carry it up and gravity
  // brings it down. Fails, changing nothing, when it is not on the ground.
  Status jump(float up_speed);

  vec3 feet() const { return center_ - vec3(0.0f, half_height_ + settings_.radius, 0.0f); }
  bool on_ground() const { return on_ground_; }
  vec3 ground_normal() const { return ground_normal_; }
  // The velocity of the last move (what it actually did).
  vec3 velocity() const { return velocity_; }
  // Puts it somewhere (no sweep), at rest; fails for a non-finite position.
  Status teleport(const vec3& feet);
  const CapsuleSettings& settings() const { return settings_; }

 private:
  CharacterCapsule(const World& world, const CapsuleSettings& s);
  bool walkable(const vec3& normal) const { return normal.y >= cos_max_slope_; }
  // A contact it can stand on: a walkable normal, or a ledge's edge no higher than max_height with
  // walkable ground just past it in the heading's direction.
  bool walkable_at(const Hit& hit, const vec3& heading, float max_height) const;
  // Collide and slide from `from` by `d`; returns the end. `blocked` reports a contact with an
  // unwalkable surface (a wall, a steep slope) on the way.
  vec3 slide(vec3 from, vec3 d, bool& blocked) const;
  // Where the centre ends after a horizontal move by `horizontal` (slid, stepped up), before
  // the vertical part (ground stick or fall).
  vec3 horizontal_move(const vec3& horizontal) const;

  const World* world_;
  CapsuleSettings settings_;
  float half_height_ = 0.0f, cos_max_slope_ = 0.0f;
  vec3 center_{0.0f};
  vec3 velocity_{0.0f};
  float fall_speed_ = 0.0f;
  bool on_ground_ = false;
  vec3 ground_normal_{0.0f, 1.0f, 0.0f};
};

}  // namespace anima::physics_bullet
