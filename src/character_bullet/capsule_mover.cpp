#include "anima/character_bullet/capsule_mover.h"

namespace anima::character_bullet {

void CapsuleMover::move(const vec3& velocity, float jump_speed, float dt) {
  if (jump_speed > 0.0f && capsule_->on_ground()) {
    status_ = capsule_->jump(jump_speed);
    if (!status_) return;
  }
  status_ = capsule_->move(vec3(velocity.x, 0.0f, velocity.z), dt);
}

}  // namespace anima::character_bullet
