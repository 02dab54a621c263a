#pragma once
// LocomotionMixer: plays two looping locomotion clips (say walk and run) blended by a weight,
// with synchronized phase and continuous root motion.
//  - Phase: both clips are sampled at the same normalized time (so feet stay in step during a
//    crossfade); the cycle length is the weight-blend of the two clip durations.
//  - Root motion: the root joint's horizontal (x, z) translation is integrated from the blended
//    per-step displacement of the clips, adding each clip's full-cycle displacement when a cycle
//    wraps, so the character keeps going forward instead of jumping back when a loop restarts.
//    The root's height and rotation come from the blended pose.
//  - Blending: translation and scale lerp, rotation nlerp (shortest path).
// advance() and pose() do not allocate.

#include <span>
#include <vector>

#include "anima/clip/clip.h"
#include "anima/core/result.h"
#include "anima/skeleton/skeleton.h"

namespace anima::render {

class LocomotionMixer {
 public:
  // Both clips must validate against the skeleton and have a positive duration; root_joint is
  // the joint that carries root motion (usually 0).
  static Result<LocomotionMixer> create(const Skeleton& skeleton, const Clip& a, const Clip& b,
                                        int root_joint = 0);

  // Advances time by dt_s (>= 0) with blend weight w in [0, 1] (0 = clip a, 1 = clip b).
  void advance(float dt_s, float weight_b);

  // The current local pose (skeleton.joint_count() transforms).
  Status pose(std::span<Transform> out_local);

  float phase() const { return phase_; }             // [0, 1)
  vec3 root_offset() const { return root_offset_; }  // accumulated horizontal root motion
  float weight() const { return weight_; }

 private:
  LocomotionMixer(const Skeleton& skeleton, const Clip& a, const Clip& b, int root_joint);
  vec3 root_at(const Clip& clip, float phase) const;
  const Skeleton* skeleton_;
  const Clip* a_;
  const Clip* b_;
  int root_ = 0;
  float phase_ = 0.0f;
  float weight_ = 0.0f;
  vec3 root_offset_{0.0f};
  std::vector<Transform> pose_a_;
  std::vector<Transform> pose_b_;
};

}  // namespace anima::render
