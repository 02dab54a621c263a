#pragma once
// Clip: keyframed animation of one skeleton (and, optionally, morph weights of its meshes).
// This is the raw, editable form that importers produce and that sampling reads directly;
// keys keep their own times, and interpolation follows glTF 2.0 exactly:
//   STEP         value of the last key at or before t
//   LINEAR       lerp for vectors, slerp (shortest path) for rotations
//   CUBICSPLINE  Hermite with per-key in/out tangents; values are stored as
//                (in_tangent, value, out_tangent) triples, tangents scaled by the key interval.
// Before the first key the first value holds; after the last key the last value holds.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/skeleton/skeleton.h"

namespace anima {

enum class Interpolation : std::uint8_t { kStep = 0, kLinear = 1, kCubicSpline = 2 };
const char* to_string(Interpolation i);

// One animated property: times (seconds, strictly increasing) and values (one per key, three
// per key for kCubicSpline).
template <class V>
struct Keyframes {
  Interpolation interpolation = Interpolation::kLinear;
  std::vector<float> times;
  std::vector<V> values;

  bool empty() const { return times.empty(); }
  std::size_t key_count() const { return times.size(); }
  std::size_t values_per_key() const { return interpolation == Interpolation::kCubicSpline ? 3 : 1; }
};

// The tracks of one joint. An empty Keyframes means "holds the rest pose".
struct JointTrack {
  Keyframes<vec3> translation;
  Keyframes<quat> rotation;
  Keyframes<vec3> scale;
};

// Weights of all morph targets of one mesh: `target_count` floats per key (three groups of
// target_count per key for kCubicSpline: in-tangents, values, out-tangents).
struct MorphWeightTrack {
  std::uint32_t mesh = 0;  // index into Asset::meshes
  std::uint32_t target_count = 0;
  Interpolation interpolation = Interpolation::kLinear;
  std::vector<float> times;
  std::vector<float> values;
};

// A named marker on a clip's timeline (footstep, sound cue, ...). payload is free-form text for
// the game (JSON, a sound name, ...); the mixer delivers the event each time playback crosses
// time_s (see anima/mixer/controller.h).
struct ClipEvent {
  float time_s = 0.0f;   // in [0, duration_s]
  std::string name;      // non-empty
  std::string payload;
};

struct Clip {
  std::string name;
  float duration_s = 0.0f;
  std::vector<JointTrack> joints;  // one per skeleton joint
  std::vector<MorphWeightTrack> morph_weights;
  std::vector<ClipEvent> events;  // sorted by time_s (ties allowed); saved in .anima (v2)

  // Total keys over all joint tracks (for reporting).
  std::size_t key_count() const;

  // Checks counts and times: one track per joint, values match keys, times finite, strictly
  // increasing and within [0, duration], rotations finite and non-zero; events have finite times in
  // [0, duration], sorted, and non-empty names. Errors say which joint, channel or event.
  Status validate(const Skeleton& skeleton) const;
};

namespace clip {

// Samples one property at time t (no wrapping: callers map time into the clip first).
vec3 sample(const Keyframes<vec3>& keys, float t);
quat sample(const Keyframes<quat>& keys, float t);

// Sampling job: local transforms of every joint at time t (clamped to [0, duration]).
// out_local must have skeleton.joint_count() elements. Joints without a track take the rest pose.
Status sample(const Clip& clip, const Skeleton& skeleton, float time_s,
              std::span<Transform> out_local);

// Morph weights of one mesh at time t; out_weights keeps its values where the clip has no track
// for that mesh. Returns an error when out_weights has the wrong size for the track.
Status sample_morph_weights(const Clip& clip, std::uint32_t mesh, float time_s,
                            std::span<float> out_weights);

}  // namespace clip
}  // namespace anima
