#pragma once
// PackedClip: the runtime's clip format, built offline for the fastest sampling.
//
// CompressedClip (compress.h) is the smallest form (ACL-level ratios; a random 67-joint pab pose
// decodes in about 0.6 us with compress::sample_soa). PackedClip trades size for speed: every key
// of the source-rate grid is kept, so a sample at any time reads two whole frames at a computed
// address. There is no key search and no per-instance context, and forward playback and random
// seeks cost the same.
//
// Layout (one 64-byte aligned block, read in place). Joints are packed in SoA groups of four, as
// runtime::SoaTransform holds them. Each (group, channel) pair, where the channel is
// translation, rotation or scale, takes one of three forms:
//   constant  four lanes' values stored once (rest values included: the clip needs no skeleton);
//   q16       four lanes x 3 (or 4 for a quaternion) unsigned 16-bit codes per frame, each
//             range-reduced over its own track (min + code * extent / 65535);
//   f32       plain floats per frame, where 16 bits cannot meet the error bound.
// Frame f holds every q16 and f32 pair's codes back to back (frame-major), so sampling touches
// two runs of contiguous memory. Rotations are stored with consecutive frames in the same
// hemisphere; between frames they are lerped and renormalized (nlerp), as the raw keys are at
// the source rate.
//
// The builder checks its result with ACL's error metric (compress::measure_packed_error) and
// stores as f32 whatever 16 bits cannot hold within the bound.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>

#include "anima/clip/clip.h"
#include "anima/compress/compress.h"
#include "anima/core/result.h"
#include "anima/runtime/runtime.h"
#include "anima/skeleton/skeleton.h"

namespace anima {

class PackedClip {
 public:
  PackedClip() = default;
  PackedClip(PackedClip&&) noexcept = default;
  PackedClip& operator=(PackedClip&&) noexcept = default;

  bool empty() const { return size_ == 0; }
  std::string_view name() const;
  float duration_s() const;
  float sample_rate_hz() const;  // grid spacing: (sample_count - 1) / duration
  std::uint32_t sample_count() const;
  std::uint32_t joint_count() const;
  std::size_t size_bytes() const { return size_; }
  std::span<const std::uint8_t> bytes() const { return {data_.get(), size_}; }

  struct Stats {
    std::uint32_t constant_pairs = 0, q16_pairs = 0, f32_pairs = 0;  // (group, channel) pairs
    std::size_t frame_bytes = 0;                                     // per grid frame
  };
  Stats stats() const;

  // Checks a block from outside (a file) before it is used: header, counts, offsets and sizes
  // against `size`, op records inside their tables. On success the clip owns a copy.
  static Result<PackedClip> from_bytes(std::span<const std::uint8_t> bytes);

  struct Deleter {
    void operator()(std::uint8_t* p) const;
  };
  // Internal: wraps a block made by the builder (64-byte aligned, from allocate()).
  static PackedClip adopt(std::unique_ptr<std::uint8_t[], Deleter> data, std::size_t size);
  static std::unique_ptr<std::uint8_t[], Deleter> allocate(std::size_t size);

 private:
  std::unique_ptr<std::uint8_t[], Deleter> data_;
  std::size_t size_ = 0;
};

namespace compress {

// Raw clip -> packed clip within options.error_cm by ACL's metric (options as compress_clip's;
// the grid is the source rate unless options.sample_rate_hz says otherwise). Errors as
// compress_clip's, plus clips that need more than 65535 frames.
Result<PackedClip> pack_clip(const Clip& clip, const Skeleton& skeleton, const Options& options = {});

// Local pose at time t (clamped to [0, duration]) into SoA groups; out must have
// runtime::soa_size(joint_count) groups. No allocation, no state: any time costs the same.
// kScalar is the reference; kSse2 and kAvx2 agree with it within 1e-6.
Status sample_packed(const PackedClip& clip, float time_s, std::span<runtime::SoaTransform> out,
                     runtime::SimdPath path = runtime::SimdPath::kAuto);

// ACL's metric (as measure_error) for a packed clip against its raw source.
Result<ErrorStats> measure_packed_error(const Clip& raw, const PackedClip& packed, const Skeleton& skeleton,
                                        const Options& options = {}, std::size_t max_samples = 0);

}  // namespace compress
}  // namespace anima
