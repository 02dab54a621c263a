#pragma once
// ClipSet: the named clips a graph plays (packed or compressed, with their events), and what
// playing them needs beside the samplers: the root joint located in each clip and sampled at
// both ends (root motion across loop wraps). Built once per character type and shared,
// read-only, by every graph compiled against it and every instance running one. The clips and
// the skeleton are borrowed: they must outlive the set.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/clip/clip.h"
#include "anima/compress/compressed_clip.h"
#include "anima/compress/packed_clip.h"
#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/runtime/soa.h"
#include "anima/skeleton/skeleton.h"

namespace anima::graph {

using ClipId = std::uint16_t;

struct ClipEntry {
  std::string name;
  const PackedClip* packed = nullptr;          // exactly one of packed and compressed
  const CompressedClip* compressed = nullptr;
  std::span<const ClipEvent> events;           // sorted by time inside [0, duration]
  float duration_s = 0.0f;
  compress::PackedJoint packed_root;
  compress::CompressedJoint compressed_root;
  Transform root_begin, root_end;  // the root joint at time 0 and at the duration
  // Sync markers: clip times that split the cycle into segments (e.g. left foot down, right
  // foot down); phase 0 is the first. Cycles blended together advance segment by segment, so
  // each marker is reached by every clip at the same moment even where the clips put it at
  // different fractions of their cycle. The first is inside [0, duration), the others strictly
  // increasing and less than a cycle after it (a time past the duration stands for the next
  // cycle's: a run whose left foot lands at 0.45 s and right at 0.1 s of 0.7 is {0.45, 0.8}).
  // Default: one marker at 0 (plain normalized time).
  std::vector<float> markers{0.0f};
};

class ClipSet {
 public:
  // root_joint carries root motion (-1: none). Errors: an empty skeleton, root out of range.
  static Result<ClipSet> create(const Skeleton& skeleton, int root_joint = 0);

  // Adds a clip under `name` (unique, non-empty). Errors: joint count differs from the
  // skeleton's, duration not positive, events unsorted or outside the clip.
  Result<ClipId> add(std::string name, const PackedClip& clip, std::span<const ClipEvent> events = {});
  Result<ClipId> add(std::string name, const CompressedClip& clip, std::span<const ClipEvent> events = {});

  // Replaces a clip's sync markers (ClipEntry::markers; see foot_contacts.h to find them).
  // Errors: unknown clip, no marker or more than 256, times out of order (as above).
  Status set_sync_markers(ClipId id, std::span<const float> times);

  std::optional<ClipId> find(std::string_view name) const;
  std::size_t size() const { return clips_.size(); }
  const ClipEntry& operator[](ClipId id) const { return clips_[id]; }
  std::span<const ClipEntry> clips() const { return clips_; }
  const Skeleton& skeleton() const { return *skeleton_; }
  int root_joint() const { return root_joint_; }
  // The skeleton's rest pose in SoA (fill for missing weight, compressed clips' defaults).
  std::span<const runtime::SoaTransform> rest_soa() const { return rest_; }

  // The root joint of a clip at a time inside it (translation and rotation; scale 1).
  Transform sample_root(ClipId id, float time_s) const;
  // A whole local pose into SoA groups; `context` is used by compressed clips (forward
  // playback decodes each key once) and may be null.
  Status sample(ClipId id, float time_s, compress::DecompressionContext* context,
                std::span<runtime::SoaTransform> out) const;

 private:
  ClipSet() = default;
  Result<ClipId> add_entry(ClipEntry e, std::uint32_t joints);
  const Skeleton* skeleton_ = nullptr;
  int root_joint_ = 0;
  std::vector<ClipEntry> clips_;
  std::vector<runtime::SoaTransform> rest_;
};

}  // namespace anima::graph
