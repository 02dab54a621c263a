#pragma once
// Stick to locomotion: what the Character asks of its animation graph and its capsule, from a
// stick and a jump button, as Alan Wake's locomotion is described (the book's chapter 16
// interview): the stick gives 0..1 and the system decides whether that is a walk or a run; a walk
// plays faster or slower with the stick; the stick is smoothed and clamped (nobody turns 180
// degrees in one frame; a reversal at speed is a pivot); a jump waits a small, tunable
// anticipation before it leaves the ground.
//
// One call per frame, a pure function of the settings, the state it updates and the input: no
// allocation, nothing hidden.

#include "anima/core/math.h"
#include "anima/core/result.h"

namespace anima::character {

struct StickSettings {
  // Below this magnitude the stick reads 0; above, the rest of the range is rescaled to (0, 1],
  // so a worn stick at rest does not creep.
  float dead_zone = 0.15f;
  // How fast the smoothed magnitude may rise and fall (units of full stick per second): a flick
  // to full does not jump to a run in one frame, letting go stops within a few frames.
  float rise_per_s = 4.0f;
  float fall_per_s = 6.0f;
  // The heading turns toward the stick at most this fast while moving (degrees per second).
  float turn_rate_dps = 300.0f;
  // Standing still, a stick this far from the facing (degrees) turns in place first.
  float turn_in_place_deg = 60.0f;
  // Moving at least pivot_min_magnitude, a stick this far from the heading (degrees) is a pivot: a
  // planted 180 instead of a wide arc.
  float pivot_deg = 135.0f;
  float pivot_min_magnitude = 0.5f;
};

struct GaitSettings {
  // Walk or run by the smoothed magnitude, with hysteresis: a run starts above run_enter and
  // stays down to run_exit, so a stick held near the threshold does not flicker.
  float run_enter = 0.8f;
  float run_exit = 0.65f;
  // Moving starts above start_threshold and stops below stop_threshold. Low, so that the first
  // frame the stick leaves the dead zone already asks for a walk (the pose answers in the next).
  float start_threshold = 0.02f;
  float stop_threshold = 0.01f;
  // Speeds (m/s): the walk scales from walk_min at the start threshold to walk_max at run_enter;
  // the run is run_speed.
  float walk_min_mps = 0.6f;
  float walk_max_mps = 1.6f;
  float run_mps = 3.5f;
  // The speed asked changes at most this fast (m/s^2), so a gait change blends the walk into the
  // run (or back) over a few frames instead of switching clips under a planted foot.
  float accel_mps2 = 14.0f;
  float decel_mps2 = 14.0f;
};

struct JumpSettings {
  // Seconds between the press and the lift-off (0 = at once): the time a person takes to crouch,
  // which a game keeps short.
  float anticipation_s = 0.1f;
  // Presses this soon after a landing are ignored (no bunny hops by holding the button).
  float cooldown_s = 0.2f;
};

struct LocomotionSettings {
  StickSettings stick;
  GaitSettings gait;
  JumpSettings jump;
};
// Checks every field: finite, in range, thresholds ordered. The Error's `where` is the field
// ("gait.run_exit"), its `what` names it too.
Status validate(const LocomotionSettings& settings);

// Input of one frame. stick: x to the right, y forward, each in [-1, 1] (clamped to the unit
// disc), relative to `view_yaw_rad` (the camera's heading, yaw about +y, 0 = facing +z);
// jump: held this frame.
struct LocomotionInput {
  vec2 stick{0.0f};
  bool jump = false;
  float view_yaw_rad = 0.0f;
};

enum class Gait : unsigned char { kIdle, kWalk, kRun };
const char* to_string(Gait g);

// What the locomotion keeps between frames.
struct LocomotionState {
  float magnitude = 0.0f;     // smoothed stick magnitude in [0, 1]
  float speed_mps = 0.0f;     // the speed asked, after the acceleration limit
  float heading_rad = 0.0f;   // where the character faces (yaw about +y, 0 = +z)
  Gait gait = Gait::kIdle;
  bool grounded = true;       // set by the caller from the capsule
  bool jump_pending = false;  // a jump is anticipating: it lifts off when jump_timer_s runs out
  float jump_timer_s = 0.0f;
  float since_landing_s = 1e9f;
  bool jump_was_held = false;
};

// What one frame asks for.
struct LocomotionOutput {
  Gait gait = Gait::kIdle;
  float magnitude = 0.0f;       // the smoothed magnitude
  float speed_mps = 0.0f;       // the speed asked of the graph (0 when idle)
  float walk_rate = 1.0f;       // min(1, speed_mps over the walk clip's own speed)
  float heading_rad = 0.0f;     // the facing after this frame's (limited) turn
  float turn_rad = 0.0f;        // signed, stick direction minus facing, in (-pi, pi]
  float turned_rad = 0.0f;      // how much the heading turned this frame
  bool turn_in_place = false;   // standing, the stick points far away: turn (idle) before moving
  bool pivot = false;           // moving fast, the stick reversed: plant and turn
  bool jump_pressed = false;    // the press that started an anticipation this frame
  bool lift_off = false;        // the anticipation ended this frame: leave the ground now
};

// One frame of dt seconds (finite, >= 0). `walk_clip_mps`: the walk clip's own root speed, for
// walk_rate (<= 0: walk_rate stays 1).
LocomotionOutput step_locomotion(const LocomotionSettings& settings, LocomotionState& state, const LocomotionInput& input,
                                 float dt, float walk_clip_mps = 0.0f);

// The signed angle from `from` to `to`, both yaws, in (-pi, pi].
float yaw_difference(float from_rad, float to_rad);

}  // namespace anima::character
