// Character: locomotion -> graph -> pose -> root motion -> mover -> world matrices.
#include "anima/character/character.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "anima/mixer/pose_ops.h"
#include "anima/runtime/pose.h"
#include "anima/skeleton/skeleton.h"

namespace anima::character {

// ---- GroundMover ----

GroundMover::GroundMover(const ik::Ground* ground, const vec3& feet, float gravity, float step_height)
    : ground_(ground), feet_(feet), gravity_(gravity), step_height_(step_height) {
  const float h = ground_height(feet.x, feet.z, feet.y + step_height_);
  if (std::isfinite(h) && std::abs(h - feet.y) <= step_height_) feet_.y = h;
}

float GroundMover::ground_height(float x, float z, float from_y) const {
  if (!ground_) return 0.0f;
  ik::RayHit hit;
  if (!ground_->raycast(vec3(x, from_y, z), vec3(0.0f, -1.0f, 0.0f), 1e4f, hit)) return std::nanf("");
  return hit.point.y;
}

void GroundMover::move(const vec3& velocity, float jump_speed, float dt) {
  if (!(dt > 0.0f) || !std::isfinite(dt)) return;
  const vec3 v = std::isfinite(velocity.x) && std::isfinite(velocity.z) ? velocity : vec3(0.0f);
  if (on_ground_ && jump_speed > 0.0f && std::isfinite(jump_speed)) {
    on_ground_ = false;
    vertical_speed_ = jump_speed;
  }
  feet_.x += v.x * dt;
  feet_.z += v.z * dt;
  // Ground under the new position, looked for from a step above where the feet are.
  const float h = ground_height(feet_.x, feet_.z, feet_.y + step_height_);
  if (on_ground_) {
    if (std::isfinite(h) && feet_.y - h <= step_height_) {
      feet_.y = h;  // steps down (and up, within step_height) stay on the ground
      return;
    }
    on_ground_ = false;  // walked off: fall
    vertical_speed_ = 0.0f;
  }
  vertical_speed_ -= gravity_ * dt;
  feet_.y += vertical_speed_ * dt;
  if (std::isfinite(h) && feet_.y <= h && vertical_speed_ <= 0.0f) {
    feet_.y = h;
    vertical_speed_ = 0.0f;
    on_ground_ = true;
  }
}

// ---- Character ----

Character::Character(const CharacterSetup& setup, Mover& mover, graph::GraphInstance instance)
    : setup_(&setup), mover_(&mover), instance_(std::move(instance)) {}

Result<std::array<FootLockLeg, 2>> legs_by_name(const Skeleton& sk, const char* const (&left)[4],
                                                const char* const (&right)[4]) {
  std::array<FootLockLeg, 2> legs;
  std::vector<mat4> rest(sk.joint_count());
  ANIMA_CHECK(skeleton::local_to_model(sk, sk.rest_pose(), rest));
  for (int side = 0; side < 2; ++side) {
    const char* const* names = side == 0 ? left : right;
    int j[4];
    for (int k = 0; k < 4; ++k) {
      j[k] = sk.find(names[k]);
      if (j[k] < 0) return make_error(std::string("no joint '") + names[k] + "'", "character::legs_by_name");
    }
    for (int k = 1; k < 4; ++k) {
      int p = j[k];
      while (p >= 0 && p != j[k - 1]) p = sk.parent(static_cast<std::size_t>(p));
      if (p < 0)
        return make_error(std::string("'") + names[k - 1] + "' is not an ancestor of '" + names[k] + "'",
                          "character::legs_by_name");
    }
    legs[static_cast<std::size_t>(side)] =
        FootLockLeg{j[0], j[1], j[2], j[3], rest[static_cast<std::size_t>(j[2])][3].y, rest[static_cast<std::size_t>(j[3])][3].y};
  }
  return legs;
}

Result<Character> Character::create(const CharacterSetup& setup, Mover& mover, float yaw_rad) {
  if (!setup.graph) return make_error("the setup has no graph", "character::Character");
  ANIMA_CHECK(validate(setup.locomotion));
  if (!std::isfinite(setup.walk_clip_mps) || !std::isfinite(setup.jump_speed_mps) || setup.jump_speed_mps < 0.0f ||
      !(setup.wall_lookahead_s >= 0.0f && setup.wall_lookahead_s <= 10.0f))
    return make_error("walk_clip_mps and jump_speed_mps must be finite (jump >= 0), wall_lookahead_s in [0, 10]",
                      "character::Character");
  if (!std::isfinite(yaw_rad)) return make_error("the yaw is not finite", "character::Character");
  const graph::Graph& g = *setup.graph;
  Character c(setup, mover, graph::GraphInstance::create(g));
  auto find = [&](const char* name, graph::ParameterType type) -> std::uint16_t {
    const auto p = g.find_parameter(name);
    return p && g.parameters()[*p].type == type ? *p : graph::kNone;
  };
  using T = graph::ParameterType;
  c.params_ = Params{find("speed", T::kFloat),   find("walk_rate", T::kFloat),     find("gait", T::kFloat),
                     find("run", T::kBool),      find("turn", T::kFloat),          find("turn_in_place", T::kBool),
                     find("pivot", T::kBool),    find("jump", T::kTrigger),        find("lift_off", T::kTrigger),
                     find("grounded", T::kBool)};
  c.yaw_ = yaw_rad;
  c.state_.heading_rad = yaw_rad;
  const std::size_t n = g.skeleton().joint_count();
  c.local_.assign(g.clips().rest_soa().begin(), g.clips().rest_soa().end());
  c.model_.resize(n);
  c.local_aos_.resize(n);
  for (const FootLockLeg& leg : setup.legs) {
    if (leg.hip < 0) continue;
    for (int j : {leg.hip, leg.knee, leg.ankle, leg.toe < 0 ? leg.ankle : leg.toe})
      if (j < 0 || j >= static_cast<int>(n)) return make_error("a leg joint is not a joint of the skeleton", "character::Character");
  }
  const FootPlacementSettings& fp = setup.foot_placement;
  if (!(fp.time_constant_s >= 0.0f && fp.time_constant_s <= 10.0f && fp.soften >= 0.0f && fp.soften < 1.0f &&
        fp.max_drop >= 0.0f && fp.max_drop <= 10.0f && fp.max_slope >= 0.0f && fp.max_slope <= 1.5707964f &&
        fp.air_fade_s >= 0.0f && fp.air_fade_s <= 10.0f))
    return make_error("foot_placement: time_constant_s and air_fade_s in [0, 10], soften in [0, 1), max_drop in [0, 10], "
                      "max_slope in [0, pi/2]",
                      "character::Character");
  c.pelvis_ = fp.pelvis >= 0 ? fp.pelvis : g.clips().root_joint();
  const LookAtSettings& la = setup.look_at;
  if (la.chain_size > la.chain.size()) return make_error("look_at.chain_size is more than the chain holds", "character::Character");
  for (std::size_t i = 0; i < la.chain_size; ++i)
    if (la.chain[i].joint < 0 || la.chain[i].joint >= static_cast<int>(n))
      return make_error("a look_at joint is not a joint of the skeleton", "character::Character");
  if (fp.pelvis >= static_cast<int>(n)) return make_error("foot_placement.pelvis is not a joint of the skeleton", "character::Character");
  c.placement_.time_constant = fp.time_constant_s;
  c.last_feet_y_ = mover.feet().y;
  ANIMA_CHECK(runtime::local_to_model_soa(g.skeleton(), c.local_, c.model_, c.transform()));
  return c;
}

mat4 Character::transform() const {
  return glm::translate(mat4(1.0f), mover_->feet()) * glm::mat4_cast(glm::angleAxis(yaw_, vec3(0.0f, 1.0f, 0.0f)));
}

void Character::set(std::uint16_t p, float v) {
  if (p == graph::kNone) return;
  switch (setup_->graph->parameters()[p].type) {
    case graph::ParameterType::kFloat: (void)instance_.set_float(p, v); break;
    case graph::ParameterType::kBool: (void)instance_.set_bool(p, v != 0.0f); break;
    case graph::ParameterType::kTrigger:
      if (v != 0.0f) (void)instance_.set_trigger(p);
      break;
  }
}

Status Character::update(float dt, const LocomotionInput& input, graph::EvaluationScratch& scratch) {
  if (!std::isfinite(dt) || !(dt > 0.0f))
    return make_error("dt " + std::to_string(dt) + " s must be finite and > 0", "character::Character::update");
  // Input -> what the character asks for.
  state_.grounded = mover_->on_ground();
  out_ = step_locomotion(setup_->locomotion, state_, input, dt, setup_->walk_clip_mps);
  // What the world lets through: the speed along the heading the mover could achieve. The
  // state keeps the cut, so the acceleration limit brings the speed back when the way clears.
  if (setup_->wall_lookahead_s > 0.0f && out_.speed_mps > 0.0f && state_.grounded) {
    const vec3 heading = glm::angleAxis(out_.heading_rad, vec3(0.0f, 1.0f, 0.0f)) * vec3(0.0f, 0.0f, 1.0f);
    const vec3 reach = mover_->reachable(heading * out_.speed_mps, setup_->wall_lookahead_s);
    const float along = std::clamp(glm::dot(reach, heading), 0.0f, out_.speed_mps);
    if (along < out_.speed_mps) {
      out_.speed_mps = state_.speed_mps = along;
      if (setup_->walk_clip_mps > 0.0f) out_.walk_rate = std::min(1.0f, along / setup_->walk_clip_mps);
    }
  }
  set(params_.speed, out_.speed_mps);
  set(params_.walk_rate, out_.walk_rate);
  set(params_.gait, static_cast<float>(out_.gait));
  set(params_.run, out_.gait == Gait::kRun ? 1.0f : 0.0f);
  set(params_.turn, out_.turn_rad);
  set(params_.turn_in_place, out_.turn_in_place ? 1.0f : 0.0f);
  set(params_.pivot, out_.pivot ? 1.0f : 0.0f);
  set(params_.jump, out_.jump_pressed ? 1.0f : 0.0f);
  set(params_.lift_off, out_.lift_off ? 1.0f : 0.0f);
  set(params_.grounded, state_.grounded ? 1.0f : 0.0f);
  // The graph -> the local pose and its root motion.
  ANIMA_CHECK(instance_.advance(dt));
  ANIMA_CHECK(instance_.evaluate(scratch, local_));
  const mixer::RootMotion& rm = instance_.root_motion();
  // The root motion, turned to the facing, is the velocity asked of the mover; the facing is the
  // locomotion's.
  const quat facing = glm::angleAxis(yaw_, vec3(0.0f, 1.0f, 0.0f));
  const vec3 step = facing * rm.translation;
  asked_ = vec3(step.x, 0.0f, step.z) / dt;
  mover_->move(asked_, out_.lift_off ? setup_->jump_speed_mps : 0.0f, dt);
  yaw_ = out_.heading_rad;
  // The mover carries the root's horizontal motion and yaw: take them out of the pose.
  const int root_joint = setup_->graph->clips().root_joint();
  if (root_joint >= 0) {
    const std::size_t r = static_cast<std::size_t>(root_joint);
    runtime::SoaTransform& g = local_[r / runtime::kLanes];
    const std::size_t l = r % runtime::kLanes;
    // On the capsule: x and z 0 (a rig authored off the origin, or whose hips sway, stands on
    // it all the same).
    g.tx[l] = 0.0f;
    g.tz[l] = 0.0f;
    // The yaw away from the root's rest rotation (a root whose own axes are not upright keeps
    // its tilt; only the heading the mover carries is taken out).
    const quat rest = setup_->graph->skeleton().rest_pose()[r].rotation;
    const quat q = mixer::remove_yaw(quat(g.qw[l], g.qx[l], g.qy[l], g.qz[l]) * glm::conjugate(rest)) * rest;
    g.qx[l] = q.x, g.qy[l] = q.y, g.qz[l] = q.z, g.qw[l] = q.w;
  }
  const Skeleton& sk = setup_->graph->skeleton();
  const mat4 root = transform();
  ANIMA_CHECK(runtime::local_to_model_soa(sk, local_, model_, root));
  // Feet on the ground under them, then planted feet stay where they landed.
  const bool has_legs = setup_->legs[0].hip >= 0 && setup_->legs[1].hip >= 0;
  const FootPlacementSettings& fp = setup_->foot_placement;
  const bool place = fp.enabled && has_legs && setup_->ground && pelvis_ >= 0;
  const bool lock = setup_->foot_lock.enabled && has_legs;
  const LookAtSettings& la = setup_->look_at;
  if (la.chain_size > 0) {
    const float rate = la.fade_s > 0.0f ? dt / la.fade_s : 1.0f;
    look_weight_ = look_goal_ > look_weight_ ? std::min(look_goal_, look_weight_ + rate) : std::max(look_goal_, look_weight_ - rate);
  }
  const bool look = la.chain_size > 0 && look_weight_ > 0.0f;
  const float feet_y = mover_->feet().y;
  if (place || lock || look) {
    ANIMA_CHECK(runtime::from_soa(local_, local_aos_));
    ik::Pose pose{&sk, local_aos_, model_, root};
    if (place) {
      const float rate = fp.air_fade_s > 0.0f ? dt / fp.air_fade_s : 1.0f;
      placement_weight_ = std::clamp(placement_weight_ + (mover_->on_ground() ? rate : -rate), 0.0f, 1.0f);
      // The smoothing runs in world space: shifted by the capsule's own vertical move, so a step
      // up is taken by the legs and the pelvis over the time constant, not by the whole body at once.
      if (placement_.started) {
        const float moved = feet_y - last_feet_y_;
        placement_.offsets[0] -= moved;
        placement_.offsets[1] -= moved;
        placement_.pelvis_drop -= moved;
      }
      ik::FootPlacementRequest req;
      req.pelvis = pelvis_;
      for (std::size_t i = 0; i < 2; ++i) {
        const FootLockLeg& leg = setup_->legs[i];
        req.legs[i] = ik::Leg{leg.hip, leg.knee, leg.ankle, vec3(0.0f, 0.0f, 1.0f)};
        req.planted_height[i] = leg.planted_height;
      }
      req.ground = setup_->ground;
      req.authored_ground = feet_y;
      req.soften = fp.soften;
      req.max_drop = fp.max_drop;
      req.max_slope = fp.max_slope;
      req.weight = placement_weight_;
      ANIMA_TRY(const ik::FootPlacementResult placed, ik::place_feet(pose, req, &placement_, dt));
      (void)placed;
    }
    last_feet_y_ = feet_y;
    if (lock) {
      const vec3 forward = glm::angleAxis(yaw_, vec3(0.0f, 1.0f, 0.0f)) * vec3(0.0f, 0.0f, 1.0f);
      ANIMA_CHECK(lock_feet(pose, setup_->legs, setup_->ground, setup_->foot_lock, feet_, forward, dt));
    }
    if (look) {
      ik::AimRequest aim;
      aim.chain = std::span<const ik::AimJoint>(la.chain.data(), la.chain_size);
      aim.target = look_target_;
      aim.aim_axis = la.aim_axis;
      aim.up_axis = la.up_axis;
      aim.offset = la.offset;
      aim.min_yaw = -la.max_yaw;
      aim.max_yaw = la.max_yaw;
      aim.min_pitch = -la.max_pitch_down;
      aim.max_pitch = la.max_pitch_up;
      aim.weight = look_weight_;
      ANIMA_TRY(const ik::AimResult aimed, ik::solve_aim(pose, aim));
      (void)aimed;
    }
    ANIMA_CHECK(runtime::to_soa(local_aos_, local_));
  }
  return ok();
}

}  // namespace anima::character
