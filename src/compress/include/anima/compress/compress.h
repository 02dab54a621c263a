#pragma once
// Error-bounded clip compression and sampling straight from the compressed data.
//
// Error metric (ACL's): every joint carries three virtual vertices at vertex_distance_cm from
// its origin, on the +x, +y and +z axes of its model-space frame (scale applied, so a scaled
// joint's vertices move with it). The error of one joint at one sample is the largest model-space
// distance between where those vertices land under the raw clip and under the compressed clip.
// Samples are the source-rate grid: sample_count frames spaced evenly over [0, duration_s],
// the rate (unless given) being the lowest common rate (24, 25, 30, 48, 50, 60, 90, 100, 120,
// 240 Hz) on whose frames at least 99% of the key times lie, else the lowest common rate at or
// above 30 Hz and the median key rate. (The pab FBX files, with keys on every other frame or
// between frames, come out at their 30 Hz; 01_01.bvh at 120 Hz; CesiumMan at 24 Hz.)
// Errors are reported in centimetres: file units times unit_m (metres per file unit) times 100.
//
// Compressed layout (one allocation, read in place by sample()): per track (translation,
// rotation, scale of each joint) one of
//   default   the skeleton's rest value (costs nothing)
//   constant  one value, 3 floats (rotations as x, y, z with w >= 0)
//   animated  the kept keys of the source-rate grid (a bitset with per-word ranks, left out
//             when every key is kept), each key quantized with the track's own bit rate
//             (3..20 bits per component, or 32 = float): rotations smallest-three (2-bit index
//             of the dropped largest component plus three components), translations and scales
//             per component; values range-reduced over the track and, where that is smaller,
//             again per 16-frame segment (8-bit segment bounds inside the track range).
//             Where that is smaller, the bit rate is chosen per 16-frame segment instead (one
//             byte per segment, plus per 64 frames the bit offset of the first key, so a key is
//             still found in constant time): quiet stretches of a long take use fewer bits.
//             Between kept keys: lerp, rotations nlerp (shortest path).
// compress::sample decodes into Transforms (the reference); compress::sample_soa decodes into
// runtime::SoaTransform groups through a per-clip decode plan, four tracks at a time with SSE2.
// Only joint tracks are compressed: morph-weight tracks are not part of a CompressedClip.
// The builder picks per track the cheapest form it can verify against the bound, joint by joint
// from the root down, measuring each choice on the joint's whole subtree with the already
// compressed ancestors (so error propagation through the hierarchy is measured, not estimated),
// and finally re-measures the result with measure_error(); it never returns a clip whose
// measured max error exceeds the bound.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "anima/clip/clip.h"
#include "anima/core/result.h"
#include "anima/runtime/runtime.h"
#include "anima/skeleton/skeleton.h"

namespace anima {

// Immutable compressed clip: one heap block. Move-only.
class CompressedClip {
 public:
  CompressedClip() = default;
  CompressedClip(CompressedClip&&) noexcept = default;
  CompressedClip& operator=(CompressedClip&&) noexcept = default;

  bool empty() const { return size_ == 0; }
  std::string_view name() const;
  float duration_s() const;
  float sample_rate_hz() const;       // spacing of the grid: (sample_count - 1) / duration
  std::uint32_t sample_count() const;
  std::uint32_t joint_count() const;
  std::size_t size_bytes() const { return size_; }  // everything, headers and name included
  std::span<const std::uint8_t> bytes() const { return {data_.get(), size_}; }

  // Track statistics (for reports and tests).
  struct Stats {
    std::uint32_t default_tracks = 0, constant_tracks = 0, animated_tracks = 0;
    std::uint64_t kept_keys = 0;      // over all animated tracks
    std::uint64_t grid_keys = 0;      // animated tracks * sample_count
    float mean_bits = 0.0f;           // per component, over animated tracks
    std::uint32_t segment_rate_tracks = 0;  // animated tracks with a bit rate per segment
  };
  Stats stats() const;

  // Checks a block from outside (a file) against everything sample() relies on: header, track
  // kinds and counts, table offsets and sizes, bit rates, finite ranges and constants, key
  // bitsets and ranks, the key stream's length. On success the clip owns a copy.
  static Result<CompressedClip> from_bytes(std::span<const std::uint8_t> bytes);

  // Internal: wraps a block made by the builder (its layout is private to compress.cpp) and
  // builds the decode plan (per-track table pointers and stream offsets, per SoA group and channel
  // the animated tracks in batches of four with their ranges, the constant values) that sample_soa
  // reads instead of walking the block.
  static CompressedClip adopt(std::unique_ptr<std::uint8_t[]> data, std::size_t size);

  struct Plan;  // internal to compress.cpp
  const Plan* plan() const { return plan_.get(); }

 private:
  struct PlanDeleter {
    void operator()(const Plan* p) const;
  };
  std::unique_ptr<std::uint8_t[]> data_;
  std::size_t size_ = 0;
  std::unique_ptr<const Plan, PlanDeleter> plan_;
};

// Per-instance sampling state for one compressed clip: for every animated track the two kept
// keys last used and their decoded values, so forward playback decodes each key once instead of
// at every frame. Random seeks cost what sample() without a context costs (no scan from the
// start: kept keys are found through a bitset with per-word ranks). bind() allocates; sampling
// with a bound context does not.
class SamplingContext {
 public:
  void bind(const CompressedClip& clip);
  bool bound_to(const CompressedClip& clip) const { return clip_ != nullptr && clip_ == clip.bytes().data(); }

  struct Cursor {
    std::uint32_t k0 = 0, k1 = 0;  // grid frames of the cached keys (k0 == k1: none cached)
    vec4 v0{0.0f}, v1{0.0f};       // decoded values (quat as x, y, z, w)
  };
  // Internal to compress::sample.
  std::span<Cursor> cursors() { return cursors_; }

  // The same cache for compress::sample_soa, laid out as SoA lanes: one per batch of four animated
  // tracks the sampler decodes together; components x, y, z (, w) by lane. k0 == k1: none cached.
  struct alignas(16) LaneCache {
    float v0[4][4], v1[4][4];
    std::int32_t k0[4], k1[4];
  };
  // Internal to compress::sample_soa.
  std::span<LaneCache> lane_caches() { return lanes_; }

 private:
  const std::uint8_t* clip_ = nullptr;
  std::vector<Cursor> cursors_;
  std::vector<LaneCache> lanes_;
};

namespace compress {

struct Options {
  float error_cm = 0.01f;          // max virtual-vertex error; finite and > 0
  float unit_m = 1.0f;             // metres per file unit (Asset::unit_m); finite and > 0
  float vertex_distance_cm = 3.0f; // virtual vertex distance; finite and > 0
  float sample_rate_hz = 0.0f;     // 0: the source rate found from the key times (see above)
};

// Raw clip + bound -> compressed clip. Errors: bad options (NaN, <= 0), a clip that fails
// Clip::validate, a clip without any key, more than 65535 samples or 4M samples x joints.
// Compressing 01_01.bvh (2752 samples x 38 joints) takes about 2 s in Release here.
Result<CompressedClip> compress_clip(const Clip& clip, const Skeleton& skeleton, const Options& options = {});

// Local transforms at time t (clamped to [0, duration]) decoded from the compressed data;
// out_local must have skeleton.joint_count() == clip.joint_count() elements. No allocation.
Status sample(const CompressedClip& clip, const Skeleton& skeleton, float time_s, std::span<Transform> out_local);
// Same result, bit for bit, using and updating `context` (bound to `clip`, else an Error).
Status sample(const CompressedClip& clip, const Skeleton& skeleton, float time_s, SamplingContext& context,
              std::span<Transform> out_local);

// Local pose at time t decoded straight into SoA groups (lane l of group g is joint 4 g + l), as
// runtime::sample_soa and compress::sample_packed write them, so blend_soa / local_to_model_soa run
// on it unchanged. `rest` is the skeleton's rest pose in SoA form (runtime::to_soa; it supplies the
// default tracks and the padding lanes); rest and out have soa_size(joint_count) groups. Equal to
// compress::sample within 1e-6 (kScalar and kSse2 alike; kAvx2 runs the SSE2 path). No allocation.
Status sample_soa(const CompressedClip& clip, std::span<const runtime::SoaTransform> rest, float time_s,
                  std::span<runtime::SoaTransform> out, runtime::SimdPath path = runtime::SimdPath::kAuto);
// Same, using and updating `context` (bound to `clip`): forward playback decodes each key once.
Status sample_soa(const CompressedClip& clip, std::span<const runtime::SoaTransform> rest, float time_s,
                  SamplingContext& context, std::span<runtime::SoaTransform> out,
                  runtime::SimdPath path = runtime::SimdPath::kAuto);

struct ErrorStats {
  float max_cm = 0.0f;
  float p99_cm = 0.0f;        // 99th percentile over all (joint, sample) errors
  std::size_t samples = 0;    // grid samples measured
  int worst_joint = -1;
  float worst_time_s = 0.0f;
};

// The metric above, comparing clip::sample of `raw` with compress::sample of `compressed` on
// the compressed clip's grid (or the first `max_samples` samples when > 0).
Result<ErrorStats> measure_error(const Clip& raw, const CompressedClip& compressed, const Skeleton& skeleton,
                                 const Options& options = {}, std::size_t max_samples = 0);

// The metric for any sampler of `raw` on a grid of sample_count frames over [0, duration_s]:
// sample(t, out_local) fills a local pose. measure_error and measure_packed_error use it.
using PoseSampler = std::function<Status(float time_s, std::span<Transform> out_local)>;
Result<ErrorStats> measure_sampler_error(const Clip& raw, const Skeleton& skeleton, std::uint32_t sample_count,
                                         float duration_s, const PoseSampler& sample, const Options& options = {},
                                         std::size_t max_samples = 0);

// The source frame rate the builders use when Options::sample_rate_hz is 0 (see the top).
float source_rate_hz(const Clip& clip);

// ACL's raw size: joint_count * sample_count * 10 floats (translation, rotation, scale).
std::size_t raw_size_bytes(const CompressedClip& compressed);

}  // namespace compress
}  // namespace anima
