#include "anima/graph/clip_set.h"

#include <cmath>

namespace anima::graph {

Result<ClipSet> ClipSet::create(const Skeleton& skeleton, int root_joint) {
  const std::size_t n = skeleton.joint_count();
  if (n == 0) return make_error("the skeleton has no joints", "graph::ClipSet");
  if (root_joint < -1 || root_joint >= static_cast<int>(n))
    return make_error("root joint " + std::to_string(root_joint) + " is not a joint (the skeleton has " +
                          std::to_string(n) + ")",
                      "graph::ClipSet");
  ClipSet s;
  s.skeleton_ = &skeleton;
  s.root_joint_ = root_joint;
  s.rest_.resize(runtime::soa_size(n));
  (void)runtime::to_soa(skeleton.rest_pose(), s.rest_);  // sizes match
  return s;
}

Result<ClipId> ClipSet::add_entry(ClipEntry e, std::uint32_t joints) {
  const std::string where = "clip '" + e.name + "'";
  if (e.name.empty()) return make_error("a clip needs a name", "graph::ClipSet");
  if (find(e.name)) return make_error("a clip of that name is already in the set", where);
  if (clips_.size() >= 0xFFFF) return make_error("a clip set holds at most 65535 clips", where);
  if (joints != skeleton_->joint_count())
    return make_error("the clip has " + std::to_string(joints) + " joints, the skeleton " +
                          std::to_string(skeleton_->joint_count()),
                      where);
  if (!(e.duration_s > 0.0f) || !std::isfinite(e.duration_s))
    return make_error("the clip's duration must be positive", where);
  for (std::size_t k = 0; k < e.events.size(); ++k) {
    const float t = e.events[k].time_s;
    if (!std::isfinite(t) || t < 0.0f || t > e.duration_s + 1e-6f || (k > 0 && t < e.events[k - 1].time_s))
      return make_error("event " + std::to_string(k) + " ('" + e.events[k].name +
                            "') is not sorted by time inside the clip's duration",
                        where);
  }
  const ClipId id = static_cast<ClipId>(clips_.size());
  clips_.push_back(std::move(e));
  ClipEntry& c = clips_.back();
  if (root_joint_ >= 0) {
    const auto root = static_cast<std::uint32_t>(root_joint_);
    if (c.packed) {
      auto j = compress::find_packed_joint(*c.packed, root);
      if (!j) {
        clips_.pop_back();
        return j.error();
      }
      c.packed_root = *j;
    } else {
      auto j = compress::find_compressed_joint(*c.compressed, root);
      if (!j) {
        clips_.pop_back();
        return j.error();
      }
      c.compressed_root = *j;
    }
    c.root_begin = sample_root(id, 0.0f);
    c.root_end = sample_root(id, c.duration_s);
  }
  return id;
}

Result<ClipId> ClipSet::add(std::string name, const PackedClip& clip, std::span<const ClipEvent> events) {
  ClipEntry e;
  e.name = std::move(name);
  e.packed = &clip;
  e.events = events;
  e.duration_s = clip.duration_s();
  return add_entry(std::move(e), clip.joint_count());
}

Result<ClipId> ClipSet::add(std::string name, const CompressedClip& clip, std::span<const ClipEvent> events) {
  ClipEntry e;
  e.name = std::move(name);
  e.compressed = &clip;
  e.events = events;
  e.duration_s = clip.duration_s();
  return add_entry(std::move(e), clip.joint_count());
}

Status ClipSet::set_sync_markers(ClipId id, std::span<const float> times) {
  if (id >= clips_.size()) return make_error("no clip " + std::to_string(id) + " in the set", "graph::ClipSet");
  ClipEntry& c = clips_[id];
  const std::string where = "clip '" + c.name + "' sync markers";
  if (times.empty() || times.size() > 256) return make_error("a clip takes 1 to 256 sync markers", where);
  if (!std::isfinite(times[0]) || times[0] < 0.0f || times[0] >= c.duration_s)
    return make_error("marker 0 (" + std::to_string(times[0]) + " s) is not inside [0, duration)", where);
  for (std::size_t k = 1; k < times.size(); ++k)
    if (!std::isfinite(times[k]) || !(times[k] > times[k - 1]) || !(times[k] < times[0] + c.duration_s))
      return make_error("marker " + std::to_string(k) + " (" + std::to_string(times[k]) +
                            " s) is not after the previous one and within one cycle of marker 0",
                        where);
  c.markers.assign(times.begin(), times.end());
  return ok();
}

std::optional<ClipId> ClipSet::find(std::string_view name) const {
  for (std::size_t i = 0; i < clips_.size(); ++i)
    if (clips_[i].name == name) return static_cast<ClipId>(i);
  return std::nullopt;
}

Transform ClipSet::sample_root(ClipId id, float time_s) const {
  const ClipEntry& c = clips_[id];
  if (root_joint_ < 0) return Transform{};
  if (c.packed) return compress::sample_packed_joint(*c.packed, c.packed_root, time_s, false);
  const Transform& rest = skeleton_->rest_pose()[static_cast<std::size_t>(root_joint_)];
  return compress::sample_compressed_joint(*c.compressed, c.compressed_root, rest, time_s, false);
}

Status ClipSet::sample(ClipId id, float time_s, compress::DecompressionContext* context,
                       std::span<runtime::SoaTransform> out) const {
  const ClipEntry& c = clips_[id];
  if (c.packed) return compress::sample_packed(*c.packed, time_s, out);
  if (context) return compress::sample_soa(*c.compressed, rest_, time_s, *context, out);
  return compress::sample_soa(*c.compressed, rest_, time_s, out);
}

}  // namespace anima::graph
