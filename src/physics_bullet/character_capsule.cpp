// Collide-and-slide: sweep, stop just short of the contact, take away the motion into the
// surface, repeat; steps by trying the move raised by step_height and keeping it only when it
// lands on walkable ground further on.
#include "anima/physics_bullet/character_capsule.h"

#include <cmath>

namespace anima::physics_bullet {

namespace {
constexpr int kSlideIterations = 4;
float horizontal_length(const vec3& v) { return std::sqrt(v.x * v.x + v.z * v.z); }
bool finite(const vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
}  // namespace

CharacterCapsule::CharacterCapsule(const World& world, const CapsuleSettings& s)
    : world_(&world), settings_(s), half_height_(0.5f * s.height - s.radius), cos_max_slope_(std::cos(s.max_slope)) {}

Result<CharacterCapsule> CharacterCapsule::create(const World& world, const vec3& feet, const CapsuleSettings& s) {
  if (!(s.radius > 0.0f) || !(s.height > 2.0f * s.radius) || !std::isfinite(s.height))
    return make_error("character capsule: needs radius > 0 and height > 2 x radius");
  if (!(s.step_height >= 0.0f) || !std::isfinite(s.step_height) || !(s.max_slope > 0.0f && s.max_slope < 1.5707963f) ||
      !(s.skin > 0.0f) || !std::isfinite(s.skin))
    return make_error("character capsule: step_height >= 0, max_slope in (0, 90) degrees and skin > 0 required");
  CharacterCapsule c(world, s);
  ANIMA_CHECK(c.teleport(feet));
  return c;
}

Status CharacterCapsule::teleport(const vec3& feet) {
  if (!finite(feet)) return make_error("character capsule: feet position must be finite");
  center_ = feet + vec3(0.0f, half_height_ + settings_.radius, 0.0f);
  velocity_ = vec3(0.0f);
  fall_speed_ = 0.0f;
  return ok();
}

vec3 CharacterCapsule::slide(vec3 from, vec3 d, bool& blocked) const {
  blocked = false;
  for (int i = 0; i < kSlideIterations && glm::dot(d, d) > 1e-12f; ++i) {
    const auto hit = world_->sweep_capsule(from, settings_.radius, half_height_, d);
    if (!hit) return from + d;
    const float len = glm::length(d);
    const float t = std::max(0.0f, hit->fraction - settings_.skin / len);
    from += d * t;
    d *= 1.0f - t;
    vec3 n = hit->normal;
    if (!walkable(n)) {
      // A wall (or a slope too steep to walk): slide along its horizontal normal only, so that
      // it never lifts the capsule.
      blocked = true;
      n.y = 0.0f;
      n = glm::length(n) > 1e-6f ? glm::normalize(n) : hit->normal;
    }
    d -= n * glm::dot(d, n);
  }
  return from;
}

bool CharacterCapsule::walkable_at(const Hit& hit, const vec3& heading, float max_height) const {
  if (walkable(hit.normal)) return true;
  if (hit.point.y > max_height) return false;  // an edge above the step height: a wall's top
  // The round bottom on a ledge's edge reports the edge's slanted normal: what counts is the
  // surface just past the edge, found by a short ray down onto it.
  const float h = horizontal_length(heading);
  if (!(h > 1e-9f)) return false;
  // (Bullet rounds box edges by their collision margin, so the contact sits a little below and
  // before the edge: look 5 cm past it, from a step's height.)
  const vec3 ahead = hit.point + vec3(heading.x, 0.0f, heading.z) * (0.05f / h);
  const auto ray = world_->raycast_static(ahead + vec3(0.0f, settings_.step_height, 0.0f), ahead - vec3(0.0f, 0.05f, 0.0f));
  return ray && walkable(ray->normal);
}

vec3 CharacterCapsule::horizontal_move(const vec3& horizontal) const {
  const float feet_y = feet().y;
  const vec3 up(0.0f, 1.0f, 0.0f);
  // 1. The move as it is, sliding along what it meets (walkable slopes lift it along them).
  bool blocked = false;
  vec3 end = slide(center_, horizontal, blocked);
  // 2. Blocked by a wall on the ground: try it raised by the step height, and keep that when it
  // gets further and comes down on walkable ground.
  if (blocked && on_ground_ && settings_.step_height > 0.0f) {
    const auto up_hit = world_->sweep_capsule(center_, settings_.radius, half_height_, up * settings_.step_height);
    const float rise = up_hit ? std::max(0.0f, up_hit->fraction * settings_.step_height - settings_.skin) : settings_.step_height;
    bool raised_blocked = false;
    const vec3 raised = slide(center_ + up * rise, horizontal, raised_blocked);
    const auto down = world_->sweep_capsule(raised, settings_.radius, half_height_, -up * (rise + settings_.skin));
    if (down && walkable_at(*down, horizontal, feet_y + settings_.step_height) && horizontal_length(raised - center_) > horizontal_length(end - center_) + 1e-4f) {
      const float drop = std::max(0.0f, down->fraction * (rise + settings_.skin) - settings_.skin);
      end = raised - up * drop;
    }
  }
  return end;
}

vec3 CharacterCapsule::reachable_velocity(const vec3& velocity, float lookahead_s) const {
  if (!(lookahead_s > 0.0f) || !std::isfinite(lookahead_s) || !finite(velocity)) return vec3(0.0f);
  const vec3 horizontal(velocity.x * lookahead_s, 0.0f, velocity.z * lookahead_s);
  if (!on_ground_) return horizontal / lookahead_s;  // in the air nothing is walked into
  const vec3 d = horizontal_move(horizontal) - center_;
  return vec3(d.x, 0.0f, d.z) / lookahead_s;
}

Status CharacterCapsule::jump(float up_speed) {
  if (!std::isfinite(up_speed) || !(up_speed > 0.0f)) return make_error("character capsule: jump needs a finite speed > 0");
  if (!on_ground_) return make_error("character capsule: jump needs the capsule on the ground");
  on_ground_ = false;
  fall_speed_ = up_speed;  // the vertical speed (up positive): the fall below starts from it
  return ok();
}

Status CharacterCapsule::move(const vec3& velocity, float dt) {
  if (!(dt > 0.0f) || !std::isfinite(dt)) return make_error("character capsule: move needs a finite dt > 0");
  if (!finite(velocity)) return make_error("character capsule: move needs a finite velocity");
  const vec3 start = center_;
  const float feet_y = feet().y;
  const vec3 horizontal(velocity.x * dt, 0.0f, velocity.z * dt);
  const vec3 up(0.0f, 1.0f, 0.0f);

  vec3 end = horizontal_move(horizontal);
  // 3. Then vertically: on the ground, stick to it within the step height (down slopes and steps);
  // otherwise fall with gravity. Steep ground below is slid down, not stood on.
  bool grounded = false;
  if (on_ground_) {
    const float reach = settings_.step_height + settings_.skin;
    const auto hit = world_->sweep_capsule(end, settings_.radius, half_height_, -up * reach);
    if (hit && walkable_at(*hit, horizontal, feet_y + settings_.step_height)) {
      end -= up * std::max(0.0f, hit->fraction * reach - settings_.skin);
      grounded = true;
      ground_normal_ = hit->normal;
    }
    fall_speed_ = 0.0f;  // stepped off an edge (or onto a steep slope): start falling
  }
  if (!grounded) {
    fall_speed_ += world_->settings().gravity.y * dt;
    vec3 fall = up * (fall_speed_ * dt);
    for (int i = 0; i < kSlideIterations && glm::dot(fall, fall) > 1e-12f; ++i) {
      const auto hit = world_->sweep_capsule(end, settings_.radius, half_height_, fall);
      if (!hit) {
        end += fall;
        break;
      }
      const float t = std::max(0.0f, hit->fraction - settings_.skin / glm::length(fall));
      end += fall * t;
      if (walkable(hit->normal)) {
        grounded = true;
        ground_normal_ = hit->normal;
        fall_speed_ = 0.0f;
        break;
      }
      fall *= 1.0f - t;
      fall -= hit->normal * glm::dot(fall, hit->normal);  // down along the steep slope
    }
  }
  on_ground_ = grounded;
  center_ = end;
  velocity_ = (center_ - start) / dt;
  return ok();
}

}  // namespace anima::physics_bullet
