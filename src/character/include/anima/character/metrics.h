#pragma once
// What a player would notice, measured from outputs (joint matrices, the mover): feet sliding
// while planted, how fast the character gets going and stops, how fast it turns, how long the
// pose takes to answer the stick. For tests, the demo's --json and tuning.

#include <array>
#include <cstddef>
#include <span>

#include "anima/core/math.h"

namespace anima::character {

// The worst drift of a planted foot in world space, over every contact. Each tracked point (the
// ankle and the toe of each foot: a rolling foot is planted at its heel, then flat, then on its
// toes) is planted while it is within `height_tolerance` of its planted height above the ground
// under it (the rest pose's, feet flat); a contact's drift is the farthest the point gets,
// horizontally, from where that contact began. The tolerance bounds what the roll itself adds
// (a point rolling about another moves a little while inside the band): 5 mm adds about 4 mm.
class FootSlideMeter {
 public:
  static constexpr std::size_t kMaxPoints = 4;
  FootSlideMeter(std::span<const float> planted_heights_m, float height_tolerance_m = 0.005f);
  // One frame at time t: each point's position and the ground height under it (world space), in
  // the order of the planted heights.
  void add(std::span<const vec3> points, std::span<const float> ground_heights, float t = 0.0f);
  // Ends every contact (the next planted frame starts a new one): for meters that only look at
  // some stretches of time.
  void break_contacts() { in_contact_.fill(false); }
  float max_slide_m() const { return max_; }
  // The worst contact: when it began and which point it was (the order of the planted heights).
  float worst_start_s() const { return worst_start_; }
  std::size_t worst_point() const { return worst_point_; }
  std::size_t contacts() const;

 private:
  std::size_t n_ = 0;
  float tolerance_;
  std::array<float, kMaxPoints> planted_height_{};
  std::array<bool, kMaxPoints> in_contact_{};
  std::array<vec3, kMaxPoints> start_{};
  std::array<std::size_t, kMaxPoints> contacts_{};
  std::array<float, kMaxPoints> start_t_{};
  float max_ = 0.0f, worst_start_ = 0.0f;
  std::size_t worst_point_ = 0;
};

}  // namespace anima::character
