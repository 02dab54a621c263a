#pragma once
// Procedural eyes: blinks at human rates and saccades, seeded and deterministic; gaze toward a
// target with the lids following it.
#include <cstdint>
#include <span>
#include <vector>

#include "anima/core/math.h"
#include "anima/face/rig.h"

namespace anima::face {

// Spontaneous blinks: intervals log-normal around a median (people blink 15-20 times a minute at
// rest), kept within [min, max]; a blink closes fast and opens slower.
struct BlinkOptions {
  double median_interval_s = 3.5;
  double interval_log_sd = 0.45;
  double min_interval_s = 2.0, max_interval_s = 10.0;
  double min_duration_s = 0.10, max_duration_s = 0.15;
  double closing_share = 0.4;  // of the duration, the rest opening
};

struct Blink {
  double start_s = 0.0, duration_s = 0.0;
};

std::vector<Blink> schedule_blinks(double duration_s, std::uint64_t seed, const BlinkOptions& options = {});
// 0 open .. 1 shut at time t (smooth in and out).
float blink_amount(std::span<const Blink> blinks, double t, double closing_share = 0.4);

// Saccades: fixations of 0.2-0.8 s (mean about 0.35 s), then a jump of a few degrees lasting as
// the main sequence says (about 21 ms + 2.2 ms per degree).
struct SaccadeOptions {
  double mean_fixation_s = 0.35, min_fixation_s = 0.2, max_fixation_s = 0.8;
  double mean_amplitude_deg = 3.0, max_amplitude_deg = 8.0;
  double max_offset_deg = 6.0;  // from where the eyes are aimed
};

struct Saccade {
  double start_s = 0.0, duration_s = 0.0;
  vec2 from{0.0f}, to{0.0f};  // (yaw, pitch) offsets, degrees
};

std::vector<Saccade> schedule_saccades(double duration_s, std::uint64_t seed, const SaccadeOptions& options = {});
vec2 saccade_offset(std::span<const Saccade> saccades, double t);

// (yaw, pitch) in degrees to look from `eye` at `target`, in a head frame given by its forward and
// up directions; clamped to the eyes' range (35 degrees sideways, 25 up, 30 down).
vec2 look_angles(const vec3& eye, const vec3& forward, const vec3& up, const vec3& target);

// Gaze as controls for rigs without eye joints: look_* by angle over the range, and the lids
// following: looking down lowers the upper lids (blink up to 0.35), looking up widens them.
Controls gaze_controls(const vec2& angles_deg);

// Eye rotation for rigs with eye joints: yaw about up, then pitch about the side axis.
quat eye_rotation(const vec2& angles_deg, const vec3& forward, const vec3& up);

}  // namespace anima::face
