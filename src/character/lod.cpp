#include "anima/character/lod.h"

#include <algorithm>
#include <cmath>

namespace anima::character {

float projected_height(float height_m, float distance_m, float fov_y_rad) {
  if (!(distance_m > 1e-6f) || !(fov_y_rad > 0.0f)) return 1.0f;
  return height_m / (2.0f * distance_m * std::tan(0.5f * fov_y_rad));
}

Result<LodSelector> LodSelector::create(std::span<const float> heights, float hysteresis) {
  if (heights.empty()) return make_error("a LOD selector needs at least one level", "character::LodSelector");
  for (std::size_t i = 0; i < heights.size(); ++i)
    if (!std::isfinite(heights[i]) || heights[i] < 0.0f || (i > 0 && !(heights[i] < heights[i - 1])))
      return make_error("screen heights must be finite, >= 0 and decreasing (level 0 the nearest)", "character::LodSelector");
  if (!(hysteresis >= 0.0f && hysteresis <= 0.5f)) return make_error("hysteresis must be in [0, 0.5]", "character::LodSelector");
  LodSelector s;
  s.thresholds_.assign(heights.begin(), heights.end());
  s.hysteresis_ = hysteresis;
  return s;
}

int LodSelector::select(float h, int current) const {
  const int n = static_cast<int>(thresholds_.size());
  int level = std::clamp(current, 0, n - 1);
  if (!std::isfinite(h)) return level;
  // Farther while below this level's threshold by the margin; nearer while above the nearer
  // level's by the margin.
  while (level + 1 < n && h < thresholds_[static_cast<std::size_t>(level)] * (1.0f - hysteresis_)) ++level;
  while (level > 0 && h >= thresholds_[static_cast<std::size_t>(level - 1)] * (1.0f + hysteresis_)) --level;
  return level;
}

float UpdateRateLod::tick(float dt, int every, int phase) {
  every_ = std::max(1, every);
  pending_ += dt;
  const bool due = ((frame_ + phase) % every_) == 0;
  ++frame_;
  if (due) {
    const float t = pending_;
    pending_ = 0.0f;
    since_ = 0;
    alpha_ = 1.0f / static_cast<float>(every_);
    return t;
  }
  ++since_;
  alpha_ = std::min(1.0f, static_cast<float>(since_ + 1) / static_cast<float>(every_));
  return 0.0f;
}

Status interpolate_pose(std::span<const mat4> a, std::span<const mat4> b, float alpha, std::span<mat4> out) {
  if (a.size() != b.size() || out.size() != a.size()) return make_error("poses of different sizes", "character::interpolate_pose");
  const float u = std::clamp(alpha, 0.0f, 1.0f);
  // Column by column: exact for translations; a rotation by theta between the two shrinks the
  // axes by at most 1 - cos(theta / 2) (0.4% at 10 degrees, what 4 frames of a walk turn a
  // joint), invisible at the distance this is for, and a tenth of a decompose-and-slerp's cost.
  for (std::size_t j = 0; j < a.size(); ++j) out[j] = a[j] + (b[j] - a[j]) * u;
  return ok();
}

}  // namespace anima::character
