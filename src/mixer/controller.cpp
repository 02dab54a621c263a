#include "anima/mixer/controller.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace anima::mixer {

namespace {

bool finite(double v) { return std::isfinite(v); }

}  // namespace

Result<Controller> Controller::create(const Skeleton& skeleton, ControllerOptions options) {
  const std::size_t n = skeleton.joint_count();
  if (n == 0) return make_error("the skeleton has no joints", "mixer::Controller");
  if (options.root_joint < -1 || options.root_joint >= static_cast<int>(n))
    return make_error("root_joint " + std::to_string(options.root_joint) + " is not a joint (skeleton has " +
                          std::to_string(n) + ")",
                      "mixer::Controller");
  if (options.max_events_per_update == 0)
    return make_error("max_events_per_update must be at least 1", "mixer::Controller");
  if (!std::isfinite(options.min_event_weight))
    return make_error("min_event_weight is not finite", "mixer::Controller");
  Controller c;
  c.skeleton_ = &skeleton;
  c.options_ = options;
  c.layers_.push_back(Layer{LayerDesc{"base", LayerMode::kOverride, 1.0f, {}, {}}, {}, {}});
  const std::size_t groups = runtime::soa_size(n);
  c.rest_.resize(groups);
  (void)runtime::to_soa(skeleton.rest_pose(), c.rest_);  // sizes match: cannot fail
  c.layer_pose_.resize(groups);
  c.low_.resize(groups);
  c.high_.resize(groups);
  c.delta_.resize(groups);
  c.out_soa_.resize(groups);
  c.events_.reserve(64);
  return c;
}

Result<int> Controller::add_layer(LayerDesc desc) {
  const std::size_t n = skeleton_->joint_count();
  const std::string where = "layer '" + desc.name + "'";
  if (!std::isfinite(desc.weight)) return make_error("layer weight is not finite", where);
  if (!desc.joint_weights.empty()) {
    if (desc.joint_weights.size() != n)
      return make_error("mask has " + std::to_string(desc.joint_weights.size()) + " weights, the skeleton " +
                            std::to_string(n) + " joints",
                        where);
    for (float w : desc.joint_weights)
      if (!std::isfinite(w) || w < 0.0f) return make_error("mask weights must be finite and non-negative", where);
  }
  if (desc.mode == LayerMode::kAdditive) {
    if (desc.reference_pose.empty()) {
      const auto rest = skeleton_->rest_pose();
      desc.reference_pose.assign(rest.begin(), rest.end());
    }
    if (desc.reference_pose.size() != n)
      return make_error("reference pose has " + std::to_string(desc.reference_pose.size()) +
                            " transforms, the skeleton " + std::to_string(n) + " joints",
                        where);
  } else if (!desc.reference_pose.empty()) {
    return make_error("only additive layers take a reference pose", where);
  }
  Layer layer{std::move(desc), {}, {}};
  layer.mask = soa_mask(layer.d.joint_weights, n);
  if (layer.d.mode == LayerMode::kAdditive) {
    layer.reference.resize(runtime::soa_size(n));
    (void)runtime::to_soa(layer.d.reference_pose, layer.reference);  // sizes checked above
  }
  layers_.push_back(std::move(layer));
  return static_cast<int>(layers_.size() - 1);
}

Controller::Group* Controller::group(int id) {
  for (Group& g : groups_)
    if (g.id == id) return &g;
  return nullptr;
}

namespace {

Status check_events(std::span<const ClipEvent> events, double duration, const std::string& where) {
  for (std::size_t k = 0; k < events.size(); ++k) {
    const float t = events[k].time_s;
    if (!std::isfinite(t) || t < 0.0f || t > duration + 1e-6 || (k > 0 && t < events[k - 1].time_s))
      return make_error("event " + std::to_string(k) + " ('" + events[k].name +
                            "') is not sorted by time inside the clip's duration",
                        where);
  }
  return ok();
}

}  // namespace

Result<int> Controller::add_track(const Clip& clip, TrackDesc desc) {
  const std::string where = "track for clip '" + clip.name + "'";
  ANIMA_CHECK(clip.validate(*skeleton_));
  Track t;
  t.kind = ClipKind::kRaw;
  t.raw = &clip;
  t.events = clip.events;
  t.name = clip.name;
  t.duration = clip.duration_s;
  t.d = desc;
  t.cursors.bind(clip);
  return add_track_impl(std::move(t), where);
}

namespace {

// What packed and compressed tracks share: a clip of the skeleton's joints, events that fit it.
template <class RuntimeClip>
Status check_runtime_clip(const RuntimeClip& clip, const char* kind, std::size_t joints, std::span<const ClipEvent> events,
                          const std::string& where) {
  if (clip.empty()) return make_error(std::string("the ") + kind + " clip is empty", where);
  if (clip.joint_count() != joints)
    return make_error(std::string("the ") + kind + " clip has " + std::to_string(clip.joint_count()) +
                          " joints, the skeleton " + std::to_string(joints),
                      where);
  return check_events(events, clip.duration_s(), where);
}

}  // namespace

Result<int> Controller::add_track(const PackedClip& clip, TrackDesc desc, std::span<const ClipEvent> events) {
  const std::string where = "track for packed clip '" + std::string(clip.name()) + "'";
  ANIMA_CHECK(check_runtime_clip(clip, "packed", skeleton_->joint_count(), events, where));
  Track t{ClipKind::kPacked, nullptr, &clip, nullptr, events, clip.name(), clip.duration_s(), desc};
  if (options_.root_joint >= 0) {
    ANIMA_TRY(t.packed_root, compress::find_packed_joint(clip, static_cast<std::uint32_t>(options_.root_joint)));
  }
  return add_track_impl(std::move(t), where);
}

Result<int> Controller::add_track(const CompressedClip& clip, TrackDesc desc, std::span<const ClipEvent> events) {
  const std::string where = "track for compressed clip '" + std::string(clip.name()) + "'";
  ANIMA_CHECK(check_runtime_clip(clip, "compressed", skeleton_->joint_count(), events, where));
  Track t{ClipKind::kCompressed, nullptr, nullptr, &clip, events, clip.name(), clip.duration_s(), desc};
  t.decompression.bind(clip);
  if (options_.root_joint >= 0) {
    ANIMA_TRY(t.compressed_root, compress::find_compressed_joint(clip, static_cast<std::uint32_t>(options_.root_joint)));
  }
  return add_track_impl(std::move(t), where);
}

Result<int> Controller::add_track_impl(Track t, const std::string& where) {
  const TrackDesc& desc = t.d;
  if (desc.layer < 0 || static_cast<std::size_t>(desc.layer) >= layers_.size())
    return make_error("layer " + std::to_string(desc.layer) + " does not exist", where);
  if (!std::isfinite(desc.weight) || !std::isfinite(desc.speed) || !finite(desc.position_s))
    return make_error("weight, speed and position must be finite", where);
  if (desc.sync_group >= 0 && !(t.duration > 0.0))
    return make_error("a synchronized track needs a clip with a positive duration", where);
  t.time = desc.position_s;
  if (desc.mode == PlaybackMode::kClamp) t.time = std::clamp(t.time, 0.0, t.duration);
  t.pose.resize(runtime::soa_size(skeleton_->joint_count()));
  if (options_.root_joint >= 0) {
    t.root_begin = sample_root(t, 0.0);
    t.root_end = sample_root(t, t.duration);
  }
  if (desc.sync_group >= 0) {
    if (Group* g = group(desc.sync_group)) {
      t.time = g->phase * t.duration;
    } else {
      groups_.push_back(Group{desc.sync_group, desc.position_s / t.duration});
    }
  }
  tracks_.push_back(std::move(t));
  inputs_.reserve(tracks_.size());
  inputs_high_.reserve(tracks_.size());
  track_deltas_.resize(tracks_.size());
  old_times_.resize(tracks_.size());
  return static_cast<int>(tracks_.size() - 1);
}

TrackState Controller::track(int i) const {
  if (!valid_track(i)) return {};
  const Track& t = tracks_[static_cast<std::size_t>(i)];
  TrackState s;
  s.kind = t.kind;
  s.clip = t.raw;
  s.name = t.name;
  s.duration_s = static_cast<float>(t.duration);
  s.weight = t.d.weight;
  s.speed = t.d.speed;
  s.enabled = t.d.enabled;
  s.priority = t.d.priority;
  s.mode = t.d.mode;
  s.layer = t.d.layer;
  s.sync_group = t.d.sync_group;
  s.time_s = t.time;
  s.position_s = static_cast<float>(map_time(t.time, t.duration, t.d.mode).position);
  return s;
}

Status Controller::check_track(int i) const {
  if (valid_track(i)) return ok();
  return make_error("track " + std::to_string(i) + " does not exist (" + std::to_string(tracks_.size()) + " tracks)",
                    "mixer::Controller");
}

Status Controller::set_weight(int i, float weight) {
  ANIMA_CHECK(check_track(i));
  Track& tr = tracks_[static_cast<std::size_t>(i)];
  if (!std::isfinite(weight)) return make_error("weight is not finite", "mixer::Controller::set_weight");
  tr.d.weight = weight;
  return ok();
}

Status Controller::set_speed(int i, float speed) {
  ANIMA_CHECK(check_track(i));
  Track& tr = tracks_[static_cast<std::size_t>(i)];
  if (!std::isfinite(speed)) return make_error("speed is not finite", "mixer::Controller::set_speed");
  tr.d.speed = speed;
  return ok();
}

Status Controller::set_enabled(int i, bool enabled) {
  ANIMA_CHECK(check_track(i));
  Track& tr = tracks_[static_cast<std::size_t>(i)];
  tr.d.enabled = enabled;
  return ok();
}

Status Controller::set_mode(int i, PlaybackMode mode) {
  ANIMA_CHECK(check_track(i));
  Track& tr = tracks_[static_cast<std::size_t>(i)];
  tr.d.mode = mode;
  if (mode == PlaybackMode::kClamp && tr.d.sync_group < 0) tr.time = std::clamp(tr.time, 0.0, tr.duration);
  // The same playback time maps elsewhere in the clip now.
  tr.pose_valid = false;
  tr.root_last_valid = false;
  return ok();
}

Status Controller::set_priority(int i, Priority priority) {
  ANIMA_CHECK(check_track(i));
  Track& tr = tracks_[static_cast<std::size_t>(i)];
  tr.d.priority = priority;
  return ok();
}

Status Controller::set_layer_weight(int layer, float weight) {
  if (layer < 0 || static_cast<std::size_t>(layer) >= layers_.size())
    return make_error("layer " + std::to_string(layer) + " does not exist", "mixer::Controller");
  if (!std::isfinite(weight)) return make_error("layer weight is not finite", "mixer::Controller");
  layers_[static_cast<std::size_t>(layer)].d.weight = weight;
  return ok();
}

Status Controller::set_priority_blend(float b) {
  if (!std::isfinite(b)) return make_error("priority blend is not finite", "mixer::Controller");
  priority_blend_ = std::clamp(b, 0.0f, 1.0f);
  return ok();
}

Status Controller::seek(int i, double time_s, bool fire_events) {
  ANIMA_CHECK(check_track(i));
  Track& tr = tracks_[static_cast<std::size_t>(i)];
  if (!finite(time_s)) return make_error("seek time is not finite", "mixer::Controller::seek");
  const double old = tr.time;
  if (tr.d.sync_group >= 0) {
    Group* g = group(tr.d.sync_group);
    g->phase = time_s / tr.duration;
    for (Track& m : tracks_)
      if (m.d.sync_group == tr.d.sync_group) m.time = g->phase * m.duration;
  } else {
    tr.time = tr.d.mode == PlaybackMode::kClamp ? std::clamp(time_s, 0.0, tr.duration) : time_s;
  }
  if (fire_events) fire(i, old, tr.time);
  return ok();
}

Status Controller::schedule_ramp(int kind, int i, float target, double start_s, double duration_s,
                                 const char* what) {
  ANIMA_CHECK(check_track(i));
  if (!std::isfinite(target) || !finite(start_s) || !finite(duration_s) || duration_s < 0.0)
    return make_error(std::string(what) + ", start and a non-negative duration must be finite",
                      std::string("mixer::Controller::schedule_") + what);
  Change c{static_cast<Change::Kind>(kind)};
  c.track = i;
  c.start = start_s;
  c.duration = duration_s;
  c.target = target;
  schedule_.push_back(c);
  return ok();
}

Status Controller::schedule_weight(int i, float weight, double start_s, double duration_s) {
  return schedule_ramp(Change::kWeight, i, weight, start_s, duration_s, "weight");
}

Status Controller::schedule_speed(int i, float speed, double start_s, double duration_s) {
  return schedule_ramp(Change::kSpeed, i, speed, start_s, duration_s, "speed");
}

Status Controller::schedule_enabled(int i, bool enabled, double start_s) {
  ANIMA_CHECK(check_track(i));
  if (!finite(start_s)) return make_error("start is not finite", "mixer::Controller::schedule_enabled");
  Change c{Change::kEnabled};
  c.track = i;
  c.start = start_s;
  c.flag = enabled;
  schedule_.push_back(c);
  return ok();
}

Status Controller::cross_fade(int from, int to, double start_s, double duration_s, bool disable_from) {
  ANIMA_CHECK(check_track(from));
  if (!valid_track(to) || to == from)
    return make_error("cross-fade target track " + std::to_string(to) + " does not exist or is the source",
                      "mixer::Controller::cross_fade");
  if (!finite(start_s) || !finite(duration_s) || duration_s < 0.0)
    return make_error("start and a non-negative duration must be finite", "mixer::Controller::cross_fade");
  Change c{Change::kCrossFade};
  c.track = from;
  c.other = to;
  c.start = start_s;
  c.duration = duration_s;
  c.flag = disable_from;
  schedule_.push_back(c);
  return ok();
}

void Controller::apply_schedule() {
  // Changes apply in the order they were scheduled, so a later change of the same property wins.
  for (Change& c : schedule_) {
    if (time_s_ < c.start) continue;
    Track& t = tracks_[static_cast<std::size_t>(c.track)];
    if (!c.started) {
      c.started = true;
      c.from = c.kind == Change::kSpeed ? t.d.speed : t.d.weight;
      if (c.kind == Change::kCrossFade) tracks_[static_cast<std::size_t>(c.other)].d.enabled = true;
    }
    const double u = c.duration > 0.0 ? std::clamp((time_s_ - c.start) / c.duration, 0.0, 1.0) : 1.0;
    const float uf = static_cast<float>(u);
    switch (c.kind) {
      case Change::kWeight: t.d.weight = u >= 1.0 ? c.target : c.from + (c.target - c.from) * uf; break;
      case Change::kSpeed: t.d.speed = u >= 1.0 ? c.target : c.from + (c.target - c.from) * uf; break;
      case Change::kEnabled: t.d.enabled = c.flag; break;
      case Change::kCrossFade: {
        Track& o = tracks_[static_cast<std::size_t>(c.other)];
        t.d.weight = u >= 1.0 ? 0.0f : c.from * (1.0f - uf);
        o.d.weight = 1.0f - t.d.weight;
        if (u >= 1.0 && c.flag) t.d.enabled = false;
        break;
      }
    }
    if (u >= 1.0) c.duration = -1.0;  // done: removed below
  }
  schedule_.erase(std::remove_if(schedule_.begin(), schedule_.end(), [](const Change& c) { return c.duration < 0.0; }),
                  schedule_.end());
}

void Controller::emit(int track, std::size_t event_index, bool backwards) {
  if (events_.size() >= options_.max_events_per_update) {
    ++dropped_events_;
    return;
  }
  const Track& t = tracks_[static_cast<std::size_t>(track)];
  events_.push_back(FiredEvent{track, event_index, &t.events[event_index], backwards});
  if (callback_) callback_(events_.back());
}

void Controller::fire(int ti, double a, double b) {
  const Track& t = tracks_[static_cast<std::size_t>(ti)];
  const std::size_t budget = options_.max_events_per_update - std::min(events_.size(), options_.max_events_per_update);
  dropped_events_ += for_each_crossed_event(t.events, t.duration, t.d.mode, a, b, budget,
                                            [&](std::size_t index, bool backwards) { emit(ti, index, backwards); });
}

Transform Controller::sample_root(Track& t, double position) const {
  const std::size_t root = static_cast<std::size_t>(options_.root_joint);
  const Transform& rest = skeleton_->rest_pose()[root];
  const float p = static_cast<float>(position);
  switch (t.kind) {
    case ClipKind::kRaw: {
      const JointTrack& jt = t.raw->joints[root];
      Transform x = rest;
      if (!jt.translation.empty()) x.translation = clip::sample(jt.translation, p);
      if (!jt.rotation.empty()) x.rotation = clip::sample(jt.rotation, p);
      return x;
    }
    case ClipKind::kPacked: return compress::sample_packed_joint(*t.packed, t.packed_root, p, false);
    case ClipKind::kCompressed: return compress::sample_compressed_joint(*t.compressed, t.compressed_root, rest, p, false);
  }
  return rest;
}

RootMotion Controller::track_root_delta(Track& t, double t0, double t1) const {
  if (options_.root_joint < 0 || t0 == t1 || !(t.duration > 0.0)) return {};
  // The root where the update starts is where the last one ended (sampled then), unless the
  // track was moved in between; the ends of the clip were sampled when the track was added.
  const Transform a = t.root_last_valid && t.root_last_time == t0 ? t.root_last
                                                                   : sample_root(t, map_time(t0, t.duration, t.d.mode).position);
  const Transform b = sample_root(t, map_time(t1, t.duration, t.d.mode).position);
  t.root_last = b;
  t.root_last_time = t1;
  t.root_last_valid = true;
  return root_motion_between(a, b, t0, t1, t.duration, t.d.mode, t.root_begin, t.root_end);
}

bool Controller::layer_root_delta(int layer, RootMotion& out) const {
  bool have[2] = {false, false};
  RootMotion gd[2];
  for (int g = 0; g < 2; ++g) {
    float total = 0.0f;
    for (std::size_t i = 0; i < tracks_.size(); ++i) {
      const Track& t = tracks_[i];
      if (t.d.layer != layer || !t.d.enabled || !(t.d.weight > 0.0f) || static_cast<int>(t.d.priority) != g) continue;
      total += t.d.weight;
      gd[g].translation += t.d.weight * track_deltas_[i].translation;
      gd[g].yaw_rad += t.d.weight * track_deltas_[i].yaw_rad;
    }
    if (!(total > 0.0f)) continue;
    have[g] = true;
    const float inv = 1.0f / std::max(total, 1.0f);  // missing weight: the fill, which does not move
    gd[g].translation *= inv;
    gd[g].yaw_rad *= inv;
  }
  if (!have[0] && !have[1]) return false;
  const float pb = have[0] && have[1] ? priority_blend_ : (have[1] ? 1.0f : 0.0f);
  out.translation = gd[0].translation + (gd[1].translation - gd[0].translation) * pb;
  out.yaw_rad = gd[0].yaw_rad + (gd[1].yaw_rad - gd[0].yaw_rad) * pb;
  return true;
}

std::span<const runtime::SoaTransform> Controller::layer_pose(int layer, std::span<const runtime::SoaTransform> fill,
                                                             std::span<runtime::SoaTransform> scratch) {
  // The layer's tracks by priority group, then per group a blend (fill for missing weight), and
  // lerp(low, high, priority_blend) when both have weight. No copies where there is nothing to
  // blend: one full-weight track alone is its own pose.
  std::vector<runtime::BlendInput>* lists[2] = {&inputs_, &inputs_high_};
  float total[2] = {0.0f, 0.0f};
  for (int g = 0; g < 2; ++g) {
    lists[g]->clear();
    for (const Track& t : tracks_) {
      if (t.d.layer != layer || !t.d.enabled || !(t.d.weight > 0.0f) || static_cast<int>(t.d.priority) != g) continue;
      lists[g]->push_back(runtime::BlendInput{t.pose, t.d.weight});
      total[g] += t.d.weight;
    }
  }
  const bool have[2] = {total[0] > 0.0f, total[1] > 0.0f};
  if (!have[0] && !have[1]) return {};
  // Cannot fail below: sizes are fixed at setup and weights are finite and positive.
  if (have[0] != have[1]) {
    const std::vector<runtime::BlendInput>& in = *lists[have[1] ? 1 : 0];
    if (in.size() == 1 && in[0].weight >= 1.0f) return in[0].pose;
    (void)runtime::blend_soa_filled(in, fill, scratch);
    return scratch;
  }
  (void)runtime::blend_soa_filled(inputs_, fill, low_);
  (void)runtime::blend_soa_filled(inputs_high_, fill, high_);
  (void)blend_layer_soa(low_, high_, priority_blend_, {}, scratch);
  return scratch;
}

Status Controller::update(float dt_s) {
  if (!std::isfinite(dt_s) || dt_s < 0.0f)
    return make_error("dt " + std::to_string(dt_s) + " s must be finite and >= 0 (use negative track speeds to play backwards)",
                      "mixer::Controller::update");
  events_.clear();
  dropped_events_ = 0;
  const double dt = dt_s;
  time_s_ += dt;
  apply_schedule();

  for (std::size_t i = 0; i < tracks_.size(); ++i) old_times_[i] = tracks_[i].time;
  for (Group& g : groups_) {
    g.old_phase = g.phase;
    double sw = 0, sws = 0, swd = 0, ss = 0, sd = 0;
    for (const Track& t : tracks_) {
      if (t.d.sync_group != g.id || !t.d.enabled) continue;
      const double w = std::max(0.0f, t.d.weight), d = t.duration;
      sw += w;
      sws += w * t.d.speed;
      swd += w * d;
      ss += t.d.speed;
      sd += d;
    }
    if (sd > 0.0) g.phase += dt * (sw > 0.0 ? sws / swd : ss / sd);
    // Synced tracks follow the phase even while disabled, so they come back in step.
    for (Track& t : tracks_)
      if (t.d.sync_group == g.id) t.time = g.phase * t.duration;
  }
  for (Track& t : tracks_) {
    if (t.d.sync_group >= 0 || !t.d.enabled) continue;
    t.time += static_cast<double>(t.d.speed) * dt;
    if (t.d.mode == PlaybackMode::kClamp) t.time = std::clamp(t.time, 0.0, t.duration);
  }
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    if (std::isfinite(tracks_[i].time)) continue;
    // Only absurd speed * dt gets here; leave the tracks where they were.
    for (std::size_t k = 0; k < tracks_.size(); ++k) tracks_[k].time = old_times_[k];
    for (Group& g : groups_) g.phase = g.old_phase;
    return make_error("track " + std::to_string(i) + " ('" + std::string(tracks_[i].name) +
                          "'): playback time overflows (speed * dt too large)",
                      "mixer::Controller::update");
  }

  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    Track& t = tracks_[i];
    const bool live = t.d.enabled;
    if (live && t.d.weight >= options_.min_event_weight) fire(static_cast<int>(i), old_times_[i], t.time);
    // Only tracks that add to the pose move the root (their weights blend the deltas).
    track_deltas_[i] = live && t.d.weight > 0.0f ? track_root_delta(t, old_times_[i], t.time) : RootMotion{};
  }

  // Root motion, combined with the weights the root joint gets in evaluate().
  root_motion_ = RootMotion{};
  if (options_.root_joint >= 0) {
    const std::size_t root = static_cast<std::size_t>(options_.root_joint);
    for (std::size_t l = 0; l < layers_.size(); ++l) {
      RootMotion ld;
      if (!layer_root_delta(static_cast<int>(l), ld)) continue;
      const LayerDesc& L = layers_[l].d;
      const float m = L.joint_weights.empty() ? 1.0f : L.joint_weights[root];
      if (L.mode == LayerMode::kOverride) {
        const float w = std::clamp(L.weight * m, 0.0f, 1.0f);
        root_motion_.translation += (ld.translation - root_motion_.translation) * w;
        root_motion_.yaw_rad += (ld.yaw_rad - root_motion_.yaw_rad) * w;
      } else {
        const float w = std::max(0.0f, L.weight * m);
        root_motion_.translation += w * ld.translation;
        root_motion_.yaw_rad += w * ld.yaw_rad;
      }
    }
  }
  return ok();
}

Status Controller::sample_pose(Track& t) {
  if (t.pose_valid && t.pose_time == t.time) return ok();
  const float p = static_cast<float>(map_time(t.time, t.duration, t.d.mode).position);
  switch (t.kind) {
    case ClipKind::kRaw: ANIMA_CHECK(runtime::sample_soa(*t.raw, *skeleton_, p, t.cursors, t.pose)); break;
    case ClipKind::kPacked: ANIMA_CHECK(compress::sample_packed(*t.packed, p, t.pose)); break;
    case ClipKind::kCompressed: ANIMA_CHECK(compress::sample_soa(*t.compressed, rest_, p, t.decompression, t.pose)); break;
  }
  t.pose_time = t.time;
  t.pose_valid = true;
  return ok();
}

Status Controller::evaluate(std::span<runtime::SoaTransform> out) {
  if (out.size() != rest_.size())
    return make_error("mixer::Controller::evaluate: output has " + std::to_string(out.size()) +
                      " SoA groups, the skeleton needs " + std::to_string(rest_.size()));
  for (Track& t : tracks_)
    if (t.d.enabled && t.d.weight > 0.0f) ANIMA_CHECK(sample_pose(t));
  bool started = false;  // out holds the layers below (else nothing yet: the rest pose)
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const Layer& L = layers_[l];
    const bool additive = L.d.mode == LayerMode::kAdditive;
    const std::span<const runtime::SoaTransform> fill = additive ? std::span<const runtime::SoaTransform>(L.reference)
                                                                 : std::span<const runtime::SoaTransform>(rest_);
    // A full-weight, unmasked override layer over nothing is its own blend: written in place.
    const bool direct = !additive && !started && L.mask.empty() && L.d.weight >= 1.0f;
    const auto pose = layer_pose(static_cast<int>(l), fill, direct ? out : std::span<runtime::SoaTransform>(layer_pose_));
    if (pose.empty()) continue;
    if (direct) {
      if (pose.data() != out.data()) std::copy(pose.begin(), pose.end(), out.begin());
      started = true;
      continue;
    }
    if (!started) std::copy(rest_.begin(), rest_.end(), out.begin());
    started = true;
    if (additive) {
      ANIMA_CHECK(additive_delta_soa(pose, L.reference, delta_));
      ANIMA_CHECK(apply_additive_soa(out, delta_, L.d.weight, L.mask, out));
    } else {
      ANIMA_CHECK(blend_layer_soa(out, pose, L.d.weight, L.mask, out));
    }
  }
  if (!started) std::copy(rest_.begin(), rest_.end(), out.begin());
  if (options_.remove_root_motion && options_.root_joint >= 0) {
    const std::size_t r = static_cast<std::size_t>(options_.root_joint);
    runtime::SoaTransform& g = out[r / runtime::kLanes];
    const std::size_t l = r % runtime::kLanes;
    const Transform& rest = skeleton_->rest_pose()[r];
    g.tx[l] = rest.translation.x;
    g.tz[l] = rest.translation.z;
    const quat q = remove_yaw(quat(g.qw[l], g.qx[l], g.qy[l], g.qz[l]));
    g.qx[l] = q.x, g.qy[l] = q.y, g.qz[l] = q.z, g.qw[l] = q.w;
  }
  return ok();
}

Status Controller::evaluate(std::span<Transform> out) {
  const std::size_t n = skeleton_->joint_count();
  if (out.size() != n)
    return make_error("mixer::Controller::evaluate: output has " + std::to_string(out.size()) +
                      " transforms, the skeleton " + std::to_string(n) + " joints");
  ANIMA_CHECK(evaluate(std::span<runtime::SoaTransform>(out_soa_)));
  return runtime::from_soa(out_soa_, out);
}

}  // namespace anima::mixer
