#include "anima/character/metrics.h"

#include <algorithm>
#include <cmath>

namespace anima::character {

FootSlideMeter::FootSlideMeter(std::span<const float> planted, float tolerance)
    : n_(std::min(planted.size(), kMaxPoints)), tolerance_(tolerance) {
  std::copy_n(planted.begin(), n_, planted_height_.begin());
}

std::size_t FootSlideMeter::contacts() const {
  std::size_t c = 0;
  for (std::size_t i = 0; i < n_; ++i) c += contacts_[i];
  return c;
}

void FootSlideMeter::add(std::span<const vec3> points, std::span<const float> ground, float t) {
  const std::size_t n = std::min({n_, points.size(), ground.size()});
  for (std::size_t i = 0; i < n; ++i) {
    const float above = points[i].y - ground[i];
    if (!std::isfinite(above)) continue;
    const bool planted = above <= planted_height_[i] + tolerance_;
    if (planted && !in_contact_[i]) {
      start_[i] = points[i];
      start_t_[i] = t;
      ++contacts_[i];
    }
    if (planted) {
      const float dx = points[i].x - start_[i].x, dz = points[i].z - start_[i].z;
      const float d = std::sqrt(dx * dx + dz * dz);
      if (d > max_) max_ = d, worst_start_ = start_t_[i], worst_point_ = i;
    }
    in_contact_[i] = planted;
  }
}

}  // namespace anima::character
