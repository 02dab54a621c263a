#pragma once
// The Character on Bullet: a character::Mover over physics_bullet::CharacterCapsule, so root
// motion drives the capsule and the capsule decides where the character ends up (walls stop it,
// steps and slopes carry it, gravity brings it down, jumps leave the ground). Its own module so
// that the Character needs no Bullet.

#include "anima/character/character.h"
#include "anima/core/result.h"
#include "anima/physics_bullet/character_capsule.h"

namespace anima::character_bullet {

class CapsuleMover final : public character::Mover {
 public:
  explicit CapsuleMover(physics_bullet::CharacterCapsule& capsule) : capsule_(&capsule) {}  // borrowed
  void move(const vec3& velocity, float jump_speed, float dt) override;
  vec3 feet() const override { return capsule_->feet(); }
  bool on_ground() const override { return capsule_->on_ground(); }
  vec3 reachable(const vec3& velocity, float lookahead_s) const override {
    return capsule_->reachable_velocity(velocity, lookahead_s);
  }
  // What the last move reported (the capsule refuses non-finite input; the Character never sends it).
  const Status& last_status() const { return status_; }

 private:
  physics_bullet::CharacterCapsule* capsule_;
  Status status_ = ok();
};

}  // namespace anima::character_bullet
