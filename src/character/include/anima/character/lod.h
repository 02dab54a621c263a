#pragma once
// Levels of detail at run time: which level a character is at, from how tall it is on screen
// (with hysteresis, so a character at a threshold does not flicker between levels), and
// update-rate LOD: a far character updates every N frames with N frames' time, and its pose in
// between is interpolated between its last two updates (it shows one update late, smoothly).
// Mesh LODs are made offline (mesh_lod); these pick between them and save the update's cost.

#include <span>
#include <vector>

#include "anima/core/math.h"
#include "anima/core/result.h"

namespace anima::character {

// The share of the screen's height an object `height_m` tall covers at `distance_m` with a
// vertical field of view of fov_y_rad (perspective; 1 = the whole screen).
float projected_height(float height_m, float distance_m, float fov_y_rad);

class LodSelector {
 public:
  // `screen_heights`: level k is used while the character is at least screen_heights[k] tall
  // on screen (decreasing, level 0 the nearest; below the last, the last stays). A level is left
  // for the next farther one below its own threshold x (1 - hysteresis), for the next nearer one
  // at the nearer one's threshold x (1 + hysteresis). Errors: not decreasing, not finite,
  // hysteresis outside [0, 0.5].
  static Result<LodSelector> create(std::span<const float> screen_heights, float hysteresis = 0.1f);
  int select(float screen_height, int current) const;
  std::size_t levels() const { return thresholds_.size(); }

 private:
  std::vector<float> thresholds_;
  float hysteresis_ = 0.1f;
};

// Per character: when it updates and how far its shown pose is between its last two updates.
class UpdateRateLod {
 public:
  // One frame of dt. Returns the time to update with (the frames' time since the last update)
  // when this frame updates, 0 when it does not. `every` >= 1 frames per update; `phase` spreads
  // characters over the frames (a character with phase p updates on frames where
  // (frame + p) % every == 0).
  float tick(float dt, int every, int phase = 0);
  // How far the shown pose is from the previous update to the latest: (frames since the latest
  // update + 1) / every, in (0, 1].
  float alpha() const { return alpha_; }

 private:
  long frame_ = 0;
  float pending_ = 0.0f;
  int since_ = 0, every_ = 1;
  float alpha_ = 1.0f;
};

// Per joint between two poses of world (or model) matrices, column by column (exact for
// translations; rotations theta apart shrink by at most 1 - cos(theta / 2): 0.4% at 10 degrees).
// a, b and out the same size (out may be a or b). No allocation. Errors: sizes differ.
Status interpolate_pose(std::span<const mat4> a, std::span<const mat4> b, float alpha, std::span<mat4> out);

}  // namespace anima::character
