#pragma once
// Character: one game character, put together (the book's chapter 16). Per frame,
//   stick -> locomotion (smoothing, gait, limited turns, jump anticipation)
//         -> graph parameters -> advance -> evaluate (the local pose)
//         -> root motion -> the mover (capsule) -> the character's world transform
//         -> world-space joint matrices -> foot placement (feet onto the ground under them)
//         -> foot locking (planted feet held by leg IK) -> look-at (the head toward a target).
// The velocity is the animation's (root motion), so the feet do not slide; the mover (a physics
// capsule, or GroundMover without physics) decides where the character ends up, and the pose
// follows it where the world blocks the motion. The facing is the locomotion's heading (turns
// limited in degrees per second); the clips' own yaw is taken out of the pose.
//
// Shared between instances: the CharacterSetup (graph, settings). Per instance: the Character
// (graph instance, locomotion state, its pose buffers). Per thread: a graph::EvaluationScratch.
// update() allocates nothing.
//
// The graph is driven through parameters of these names, each set when the graph has it with
// that type: "speed" (float, m/s asked), "walk_rate" (float, the walk's playback rate: slower
// walks play slower), "gait" (float: 0 idle, 1 walk, 2 run), "run" (bool), "turn" (float,
// radians from the facing to the stick), "turn_in_place" (bool), "pivot" (bool), "jump"
// (trigger, at the press: the anticipation plays), "lift_off" (trigger), "grounded" (bool).

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "anima/character/foot_lock.h"
#include "anima/character/locomotion.h"
#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/graph/graph.h"
#include "anima/graph/instance.h"
#include "anima/ik/foot_placement.h"
#include "anima/ik/ground.h"
#include "anima/runtime/soa.h"

namespace anima::character {

// What moves the character through the world.
class Mover {
 public:
  virtual ~Mover() = default;
  // One step of dt > 0 seconds at the desired horizontal velocity (m/s; y ignored), leaving the
  // ground at jump_speed m/s upward when > 0 (on the ground only).
  virtual void move(const vec3& velocity, float jump_speed, float dt) = 0;
  virtual vec3 feet() const = 0;  // the bottom of the capsule, world space
  virtual bool on_ground() const = 0;
  // The horizontal velocity a move at `velocity` would achieve over the next lookahead_s
  // seconds, without moving (walls slow it or turn it along them). A mover with no walls
  // returns `velocity`.
  virtual vec3 reachable(const vec3& velocity, float lookahead_s) const {
    (void)lookahead_s;
    return vec3(velocity.x, 0.0f, velocity.z);
  }
};

// A mover without physics: stands on an ik::Ground (or the plane y = 0), steps up and down to
// what is under it within step_height, falls and jumps ballistically. No walls.
class GroundMover final : public Mover {
 public:
  GroundMover(const ik::Ground* ground, const vec3& feet, float gravity = 9.81f, float step_height = 0.35f);
  void move(const vec3& velocity, float jump_speed, float dt) override;
  vec3 feet() const override { return feet_; }
  bool on_ground() const override { return on_ground_; }

 private:
  float ground_height(float x, float z, float from_y) const;  // NaN: nothing under
  const ik::Ground* ground_;
  vec3 feet_;
  float gravity_, step_height_;
  float vertical_speed_ = 0.0f;
  bool on_ground_ = true;
};

// Foot placement (ik::place_feet) on the setup's ground, before foot locking: the animation's
// feet, made on flat ground at the capsule's height, carried onto the ground under each (slopes,
// steps), the pelvis lowered for the lower foot, planted feet turned to the surface. Used when
// the setup has a ground and legs; faded out in the air.
struct FootPlacementSettings {
  bool enabled = true;
  int pelvis = -1;               // the joint lowered (an ancestor of both hips); -1: the clip set's root joint
  float time_constant_s = 0.05f; // smoothing of the pelvis drop and the foot offsets
  float soften = 0.01f;          // two-bone soft extension (ik::FootPlacementRequest)
  float max_drop = 0.5f;
  float max_slope = 0.785398f;   // radians
  float air_fade_s = 0.1f;       // fades out over this when the mover leaves the ground, in when it lands
};

// Look-at (ik::solve_aim) after the feet: the chain (ancestors first, the head last; shares of
// the turn) turns the head's aim axis toward the target set with Character::look_at, within the
// limits, faded in and out over fade_s.
struct LookAtSettings {
  std::array<ik::AimJoint, ik::kMaxAimJoints> chain{};
  std::size_t chain_size = 0;  // 0: no look-at
  vec3 aim_axis{0.0f, 0.0f, 1.0f}, up_axis{0.0f, 1.0f, 0.0f}, offset{0.0f};  // in the head's frame
  float max_yaw = 1.3089969f, max_pitch_up = 0.6981317f, max_pitch_down = 1.0471976f;  // 75, 40, 60 degrees
  float fade_s = 0.3f;
};

struct CharacterSetup {
  const graph::Graph* graph = nullptr;  // borrowed; its clips and skeleton too
  LocomotionSettings locomotion;
  float walk_clip_mps = 1.4f;  // the walk clip's own root speed (walk_rate = speed over it, <= 1)
  float jump_speed_mps = 4.0f;
  // Walls: each frame the mover is asked how much of the locomotion's velocity it could achieve
  // over this many seconds, and the speed asked of the graph is cut to that (so a character
  // pushed into a wall slows into its idle instead of running on the spot, and walks off
  // again when the stick turns away). 0: never cut.
  float wall_lookahead_s = 0.15f;
  // Foot locking (foot_lock.h): the legs (hip -1: none) and the ground the feet stand on
  // (null: the plane y = 0; borrowed).
  std::array<FootLockLeg, 2> legs{};
  FootLockSettings foot_lock;
  FootPlacementSettings foot_placement;
  LookAtSettings look_at;
  const ik::Ground* ground = nullptr;
};

// The legs of a skeleton by joint names (hip, knee, ankle, toe of the left then the right leg),
// with their planted heights from the rest pose. Errors: a missing joint, not a chain.
Result<std::array<FootLockLeg, 2>> legs_by_name(const Skeleton& skeleton, const char* const (&left)[4],
                                                const char* const (&right)[4]);

class Character {
 public:
  // Errors: no graph, settings out of range, a root joint the clip set does not have.
  static Result<Character> create(const CharacterSetup& setup, Mover& mover, float yaw_rad = 0.0f);

  // One frame of dt seconds (finite, > 0). The scratch must be for the setup's graph.
  Status update(float dt, const LocomotionInput& input, graph::EvaluationScratch& scratch);

  // Where to look (world space), from the next update on; weight 0 looks ahead again (both fade
  // over the setup's look_at.fade_s).
  void look_at(const vec3& target, float weight = 1.0f) {
    look_target_ = target;
    look_goal_ = weight;
  }
  float look_weight() const { return look_weight_; }

  // Joint matrices in world space after the last update (or the rest pose at the start).
  std::span<const mat4> model() const { return model_; }
  // The local pose (SoA, root motion taken out) the matrices were made from.
  std::span<const runtime::SoaTransform> local_pose() const { return local_; }
  // The character's transform: its feet on the mover's, turned by its yaw.
  mat4 transform() const;
  vec3 position() const { return mover_->feet(); }
  bool on_ground() const { return mover_->on_ground(); }
  float yaw() const { return yaw_; }
  // The horizontal velocity the animation asked of the mover in the last update.
  vec3 asked_velocity() const { return asked_; }
  const LocomotionOutput& locomotion() const { return out_; }
  const LocomotionState& locomotion_state() const { return state_; }
  // Foot locking's state of the left and right foot (held, where, stepping), for debug views.
  const std::array<FootLockState, 2>& foot_lock_state() const { return feet_; }
  const graph::GraphInstance& graph() const { return instance_; }
  graph::GraphInstance& graph() { return instance_; }

 private:
  struct Params {
    std::uint16_t speed, walk_rate, gait, run, turn, turn_in_place, pivot, jump, lift_off, grounded;
  };
  Character(const CharacterSetup& setup, Mover& mover, graph::GraphInstance instance);
  void set(std::uint16_t p, float v);
  const CharacterSetup* setup_;
  Mover* mover_;
  graph::GraphInstance instance_;
  Params params_{};
  LocomotionState state_;
  LocomotionOutput out_;
  float yaw_ = 0.0f;
  vec3 asked_{0.0f};
  std::vector<runtime::SoaTransform> local_;
  std::vector<Transform> local_aos_;  // for foot locking (the IK jobs work on transforms)
  std::vector<mat4> model_;
  std::array<FootLockState, 2> feet_{};
  ik::FootPlacementContext placement_;
  float placement_weight_ = 1.0f;
  float last_feet_y_ = 0.0f;
  int pelvis_ = -1;
  vec3 look_target_{0.0f};
  float look_goal_ = 0.0f, look_weight_ = 0.0f;
};

}  // namespace anima::character
