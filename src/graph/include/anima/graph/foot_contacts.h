#pragma once
// Foot contacts found in a clip, and the sync markers they give: a foot is planted while it is
// near its lowest height in the clip and nearly still (in the clip's own space, where the root
// carries the motion, a planted foot does not move). Run once per clip when the clip set is
// built (offline or at load), not per frame.

#include <cstdint>
#include <vector>

#include "anima/core/result.h"
#include "anima/graph/clip_set.h"

namespace anima::graph {

struct FootContactOptions {
  float height_tolerance_m = 0.04f;  // above the foot's lowest point in the clip
  float speed_tolerance_mps = 0.3f;  // horizontal speed of the foot joint
  float min_contact_s = 0.06f;       // shorter stretches are not contacts
  float sample_rate_hz = 120.0f;     // how densely the clip is sampled
  float unit_m = 1.0f;               // metres per unit of the clip (tolerances are in metres)
};

// A stretch of the clip with the foot planted: from touch-down to lift-off, in clip time. On a
// looping clip a contact across the end wraps: lift_off_s < down_s.
struct FootContact {
  float down_s = 0.0f;
  float lift_off_s = 0.0f;
};

// The contacts of one foot, in order of touch-down: the ankle joint, and optionally the toe
// (ball) joint, the foot being planted while either is (the heel lifts before the toes leave).
// `loop`: the clip is a cycle (a contact may run over its end). Errors: joint out of range, a
// non-positive rate or tolerance.
Result<std::vector<FootContact>> find_foot_contacts(const ClipSet& clips, ClipId clip, int foot_joint, int toe_joint = -1,
                                                    bool loop = true, const FootContactOptions& options = {});

// Sync markers at every touch-down of the two feet, starting with the left foot's first (so
// clips marked this way line up left with left, right with right), set on the clip. Returns how
// many. Errors: a foot that never touches down, or the feet not alternating (e.g. a hop).
Result<std::size_t> set_foot_down_markers(ClipSet& clips, ClipId clip, int left_foot, int right_foot,
                                          const FootContactOptions& options = {}, int left_toe = -1, int right_toe = -1);

}  // namespace anima::graph
