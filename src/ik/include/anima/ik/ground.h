#pragma once
// Ground geometry for foot placement: a height field or an arbitrary triangle mesh, y up, both in
// the pose's model space, raycast through a 2D grid over x-z (the cells a ray crosses, nearest
// hit first). Built once (allocates), then read-only and thread-safe; a raycast allocates nothing.
#include <cstdint>
#include <span>
#include <vector>

#include "anima/core/math.h"
#include "anima/core/result.h"

namespace anima::ik {

struct RayHit {
  vec3 point{0.0f};
  vec3 normal{0.0f, 1.0f, 0.0f};  // unit, facing the ray's origin
  float distance = 0.0f;          // along the ray
};

class Ground {
 public:
  virtual ~Ground() = default;
  // The nearest hit of origin + t dir for t in [0, max_distance], `dir` normalized first (so
  // distances are in model units). False when nothing is hit.
  virtual bool raycast(const vec3& origin, const vec3& dir, float max_distance, RayHit& hit) const = 0;
};

// Heights on a regular grid: height(i, k) at x = origin.x + i * cell, z = origin.y + k * cell,
// i < columns, k < rows, row-major by k; two triangles per cell (split along the cell's
// (i, k) - (i + 1, k + 1) diagonal).
class HeightfieldGround final : public Ground {
 public:
  static Result<HeightfieldGround> create(std::size_t columns, std::size_t rows, vec2 origin, float cell,
                                          std::vector<float> heights);
  // The surface's height above (x, z), or NaN outside the grid.
  float height_at(float x, float z) const;
  bool raycast(const vec3& origin, const vec3& dir, float max_distance, RayHit& hit) const override;

 private:
  std::size_t columns_ = 0, rows_ = 0;
  vec2 origin_{0.0f};
  float cell_ = 1.0f;
  std::vector<float> heights_;
};

// Any triangles (two-sided), bucketed into a uniform x-z grid.
class TriangleGround final : public Ground {
 public:
  // `cell` <= 0 picks a cell size from the triangles' mean extent.
  static Result<TriangleGround> create(std::vector<vec3> positions, std::vector<std::uint32_t> indices, float cell = 0.0f);
  bool raycast(const vec3& origin, const vec3& dir, float max_distance, RayHit& hit) const override;
  std::size_t triangle_count() const { return indices_.size() / 3; }

 private:
  std::vector<vec3> positions_;
  std::vector<std::uint32_t> indices_;
  vec2 origin_{0.0f};
  float cell_ = 1.0f;
  std::size_t columns_ = 0, rows_ = 0;
  std::vector<std::uint32_t> cell_start_;  // columns_ * rows_ + 1 offsets into cell_triangles_
  std::vector<std::uint32_t> cell_triangles_;
};

}  // namespace anima::ik
