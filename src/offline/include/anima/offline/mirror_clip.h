#pragma once
// Mirroring a clip left for right (offline: a stop on the left foot made from the one on the
// right, a turn to the left from one to the right). Works on any rig: the pose is mirrored in
// model space across a plane through the origin, each joint taking its partner's motion away
// from the partner's rest pose (so joints whose local axes are not mirror images of their
// partner's still mirror correctly), and converted back to local transforms.

#include <span>
#include <utility>
#include <vector>

#include "anima/clip/clip.h"
#include "anima/core/result.h"
#include "anima/skeleton/skeleton.h"

namespace anima::offline {

// Partners by name: "x_l" <-> "x_r", "xLeft" <-> "xRight", "LeftX" <-> "RightX", "L x" <-> "R x"
// (case kept); joints without a partner mirror onto themselves.
std::vector<int> mirror_partners(const Skeleton& skeleton);

struct MirrorOptions {
  int axis = 0;                   // the axis the mirror negates (0: x, the procedural rig's left)
  float sample_rate_hz = 60.0f;   // keys of the mirrored clip
};

// `partners[j]`: the joint whose motion j takes (itself for a centre joint; mirror_partners).
// Errors: partners of the wrong size or out of range, a clip that does not fit the skeleton.
Result<Clip> mirror_clip(const Clip& clip, const Skeleton& skeleton, std::span<const int> partners, const MirrorOptions& options = {});

}  // namespace anima::offline
