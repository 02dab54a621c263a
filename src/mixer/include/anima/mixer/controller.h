#pragma once
// mixer::Controller: the animation controller of one character instance (what D3DX's
// ID3DXAnimationController did): tracks playing clips, layers, priorities, scheduled
// transitions on a global timeline, synchronized cycles, root motion and clip events.
//
// Model
//  - A track plays one clip (borrowed: the clip and the skeleton must outlive the controller):
//    a raw Clip (sampled through key cursors), a PackedClip (the fastest) or a CompressedClip
//    (the smallest), the last two with the events given beside them: a shipped game needs no
//    raw clip. It has weight, speed (negative plays backwards), enabled, priority, playback mode, layer and
//    an optional sync group. Its playback time is kept unwrapped (double, seconds) and mapped to
//    the clip by the mode: kLoop wraps, kClamp stops at 0 / duration, kPingPong bounces
//    (period 2 * duration). Disabled tracks are frozen (no advance, no events, no contribution;
//    synced tracks keep following their group's phase so they come back in step), and tracks
//    with weight <= 0 add nothing to the pose but still advance and fire events (unless below
//    ControllerOptions::min_event_weight).
//  - Layers are evaluated in order. Layer 0 is the base layer (override, weight 1, no mask),
//    created by create(). kOverride layers blend their result over what is below them by
//    weight * mask[j] (a mask = "upper body" layer); kAdditive layers add (layer - reference)
//    with weight * mask[j]. A layer with no enabled track contributes nothing.
//  - Inside a layer, low- and high-priority tracks are blended separately (weighted average,
//    missing weight up to 1 filled by the layer's fill pose: the rest pose for override layers,
//    the reference pose for additive layers), then combined as lerp(low, high,
//    priority_blend) when both groups have weight, else the group that has weight is used.
//    Joints no track animates hold the rest pose.
//  - Sync groups: tracks with the same sync_group >= 0 share a normalized phase u (cycles);
//    each member plays at u * its duration, and u advances by dt * sum(w_i s_i) / sum(w_i d_i)
//    over enabled members (w weight, s speed, d duration; plain averages when all weights are
//    0). Walk 1.1 s and run 0.7 s then stay in step at any blend.
//  - Scheduled changes (schedule_*, cross_fade) act on the global timeline time_s(): at each
//    update the global time advances first, then every change whose start has been reached is
//    applied at the new time (ramps interpolate linearly from the value the track had when
//    the ramp started), then tracks advance by dt with the resulting speeds and weights.
//  - Events: each time a track's playback crosses a ClipEvent of its clip, the event fires once
//    (forward playback fires an event when the unwrapped time reaches it, i.e. instants in
//    (t0, t1]; backward playback instants in [t1, t0)). Loop wraps, several loops in one update,
//    ping-pong turns (an event exactly at a turn fires once) and negative speed are all handled
//    analytically. Playback merely starting on an event does not fire it. seek() fires nothing
//    unless asked. Fired events are listed per update (events()) in playback order per track,
//    tracks in index order, and passed to the callback, if one is set.
//  - Root motion: per update, the root joint's horizontal (x, z) translation delta and yaw delta
//    (radians about +y), expressed in the root's heading frame at the start of the update (the
//    frame rotated by the root's yaw), blended with the weights the root joint gets in the pose.
//    Apply it as position += R_y(character_yaw) * translation; character_yaw += yaw_rad. Loops
//    compose one cycle's motion per wrap (exactly, for any dt and either sign of speed, turning
//    cycles included: four loops of a quarter turn come back to the start); clamp stops at the
//    ends; ping-pong moves back and forth. With remove_root_motion the evaluated pose has the
//    root's x, z set to the rest pose's and its yaw removed, so the character's transform
//    carries them instead.
//
// Evaluation runs on SoA poses (runtime::SoaTransform): tracks sample straight into SoA, layers
// blend, mask and add in SoA (pose_ops.h's *_soa jobs), and evaluate() hands out SoA for
// runtime::local_to_model_soa, or AoS transforms. Root motion samples the root joint alone.
//
// Per-frame calls (update, evaluate) do not allocate, except that the event list grows (and
// keeps its capacity) when more events fire in one update than ever before. All buffers are
// sized when tracks and layers are added.

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/clip/clip.h"
#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/compress/compressed_clip.h"
#include "anima/compress/packed_clip.h"
#include "anima/mixer/playback.h"
#include "anima/mixer/pose_ops.h"
#include "anima/runtime/pose.h"
#include "anima/runtime/sampling.h"
#include "anima/runtime/soa.h"
#include "anima/skeleton/skeleton.h"

namespace anima::mixer {

enum class Priority : std::uint8_t { kLow = 0, kHigh = 1 };
enum class LayerMode : std::uint8_t { kOverride = 0, kAdditive = 1 };

struct ControllerOptions {
  int root_joint = 0;               // joint that carries root motion; -1 = no root motion
  bool remove_root_motion = false;  // strip root x/z and yaw from evaluated poses
  float min_event_weight = 0.0f;    // tracks with a smaller weight fire no events
  std::size_t max_events_per_update = 1u << 16;  // further firings are counted in dropped_events()
};

struct LayerDesc {
  std::string name;
  LayerMode mode = LayerMode::kOverride;
  float weight = 1.0f;
  std::vector<float> joint_weights;     // empty = 1 for every joint, else one per joint
  std::vector<Transform> reference_pose;  // kAdditive: empty = the skeleton's rest pose
};

struct TrackDesc {
  float weight = 1.0f;
  float speed = 1.0f;
  double position_s = 0.0;  // starting playback time (unwrapped)
  bool enabled = true;
  Priority priority = Priority::kLow;
  PlaybackMode mode = PlaybackMode::kLoop;
  int layer = 0;
  int sync_group = -1;  // >= 0: joins that group (the group's phase wins over position_s once
                        // the group exists)
};

// What a track plays.
enum class ClipKind : std::uint8_t { kRaw = 0, kPacked = 1, kCompressed = 2 };

// State of a track, as seen by the caller.
struct TrackState {
  ClipKind kind = ClipKind::kRaw;
  const Clip* clip = nullptr;  // the raw clip (null for packed and compressed tracks)
  std::string_view name;       // the clip's name
  float duration_s = 0.0f;
  float weight = 0.0f;
  float speed = 0.0f;
  bool enabled = false;
  Priority priority = Priority::kLow;
  PlaybackMode mode = PlaybackMode::kLoop;
  int layer = 0;
  int sync_group = -1;
  double time_s = 0.0;      // unwrapped playback time
  float position_s = 0.0f;  // time inside the clip, [0, duration]
};

struct FiredEvent {
  int track = 0;
  std::size_t event_index = 0;       // into the track's events
  const ClipEvent* event = nullptr;  // points into the track's events (the clip's, or those given)
  bool backwards = false;            // crossed while the clip played backwards
};

class Controller {
 public:
  static constexpr int kBaseLayer = 0;

  // Errors: root_joint out of range, max_events_per_update 0, non-finite min_event_weight.
  static Result<Controller> create(const Skeleton& skeleton, ControllerOptions options = {});

  // Returns the layer index. Errors: mask size != joint count or non-finite/negative values,
  // reference size != joint count, non-finite weight.
  Result<int> add_layer(LayerDesc desc);

  // Validates the clip against the skeleton (Clip::validate; packed and compressed clips: the
  // joint count) and the description (layer exists, finite values, sync tracks need a positive
  // duration). Packed and compressed clips carry no events: pass them (borrowed, sorted by time,
  // inside [0, duration]; e.g. the raw clip's, or an .anima file's). Returns the track index.
  Result<int> add_track(const Clip& clip, TrackDesc desc = {});
  Result<int> add_track(const PackedClip& clip, TrackDesc desc = {}, std::span<const ClipEvent> events = {});
  Result<int> add_track(const CompressedClip& clip, TrackDesc desc = {}, std::span<const ClipEvent> events = {});

  std::size_t track_count() const { return tracks_.size(); }
  std::size_t layer_count() const { return layers_.size(); }
  TrackState track(int track) const;  // out of range: a default TrackState

  // Immediate changes. Errors: unknown track/layer, non-finite value.
  Status set_weight(int track, float weight);
  Status set_speed(int track, float speed);
  Status set_enabled(int track, bool enabled);
  Status set_mode(int track, PlaybackMode mode);
  Status set_priority(int track, Priority priority);
  Status set_layer_weight(int layer, float weight);
  // priority_blend in [0, 1] (clamped): 0 = low-priority tracks only, 1 = high only.
  Status set_priority_blend(float priority_blend);
  float priority_blend() const { return priority_blend_; }

  // Moves a track's playback time (unwrapped; a synced track moves its whole group). Fires
  // nothing unless fire_events, in which case the events crossed going directly from the old
  // to the new time (as if played at that speed) are fired and listed in events() until the
  // next update. Root motion is not affected.
  Status seek(int track, double time_s, bool fire_events = false);

  // Scheduled changes at global time start_s (may be in the past: applied at the next update).
  // duration_s 0 = a step at start_s; > 0 = linear ramp from the value at start_s.
  Status schedule_weight(int track, float weight, double start_s, double duration_s = 0.0);
  Status schedule_speed(int track, float speed, double start_s, double duration_s = 0.0);
  Status schedule_enabled(int track, bool enabled, double start_s);
  // Cross-fade: at start_s enables `to`; over duration_s `from` ramps from its weight w0 to 0
  // and `to` gets 1 - weight(from) at every step (so the two sum to 1 from start to end); at the
  // end `from` is disabled when disable_from.
  Status cross_fade(int from, int to, double start_s, double duration_s, bool disable_from = true);
  std::size_t pending_changes() const { return schedule_.size(); }
  void clear_schedule() { schedule_.clear(); }

  // Advances the global time by dt_s (finite and >= 0: play backwards with negative track
  // speeds), applies scheduled changes, advances tracks, fires events and computes
  // root_motion(). No allocation (see the header comment).
  Status update(float dt_s);

  // The local pose at the current playback times: SoA groups (runtime::soa_size(joint_count),
  // what local_to_model_soa takes) or joint_count transforms. Tracks whose pose update()
  // already sampled at this time are not sampled again.
  Status evaluate(std::span<runtime::SoaTransform> out_local);
  Status evaluate(std::span<Transform> out_local);

  double time_s() const { return time_s_; }
  const RootMotion& root_motion() const { return root_motion_; }
  std::span<const FiredEvent> events() const { return events_; }
  std::size_t dropped_events() const { return dropped_events_; }
  void set_event_callback(std::function<void(const FiredEvent&)> callback) { callback_ = std::move(callback); }
  const Skeleton& skeleton() const { return *skeleton_; }

 private:
  struct Track {
    ClipKind kind = ClipKind::kRaw;
    const Clip* raw = nullptr;
    const PackedClip* packed = nullptr;
    const CompressedClip* compressed = nullptr;
    std::span<const ClipEvent> events;
    std::string_view name;
    double duration = 0.0;
    TrackDesc d;
    double time = 0.0;
    std::vector<runtime::SoaTransform> pose;
    double pose_time = 0.0;            // playback time `pose` was sampled at
    bool pose_valid = false;
    runtime::SamplingContext cursors;  // raw: key cursors (forward playback finds keys in O(1))
    compress::DecompressionContext decompression;  // compressed: the keys last decoded
    compress::PackedJoint packed_root;
    compress::CompressedJoint compressed_root;
    // Root joint at the last playback time root motion saw, and at both ends of the clip.
    Transform root_last, root_begin, root_end;
    double root_last_time = 0.0;
    bool root_last_valid = false;
  };
  struct Layer {
    LayerDesc d;
    std::vector<float> mask;                      // per SoA lane (empty: 1 everywhere)
    std::vector<runtime::SoaTransform> reference;  // additive: the reference pose in SoA
  };
  struct Change {
    enum Kind : std::uint8_t { kWeight, kSpeed, kEnabled, kCrossFade } kind;
    int track = 0;
    int other = 0;  // cross-fade target
    double start = 0.0, duration = 0.0;
    float target = 0.0f;
    float from = 0.0f;  // captured at start
    bool started = false;
    bool flag = false;  // kEnabled value / cross-fade disable_from
  };
  struct Group {
    int id = 0;
    double phase = 0.0;
    double old_phase = 0.0;  // before the current update (restored when it fails)
  };

  Controller() = default;
  Result<int> add_track_impl(Track t, const std::string& where);
  bool valid_track(int t) const { return t >= 0 && static_cast<std::size_t>(t) < tracks_.size(); }
  Status check_track(int t) const;
  // Shared by schedule_weight / schedule_speed: validates and queues a step or linear ramp.
  Status schedule_ramp(int kind, int track, float target, double start_s, double duration_s, const char* what);
  Group* group(int id);
  void apply_schedule();
  void fire(int track, double t0, double t1);
  void emit(int track, std::size_t event_index, bool backwards);
  // The root joint of a track at a time inside its clip.
  Transform sample_root(Track& t, double position) const;
  RootMotion track_root_delta(Track& t, double t0, double t1) const;
  // Samples a track's pose at its current time unless it already holds it.
  Status sample_pose(Track& t);
  // A layer's tracks blended (empty when no enabled track has weight): a track's own pose, or
  // `scratch` holding the blend.
  std::span<const runtime::SoaTransform> layer_pose(int layer, std::span<const runtime::SoaTransform> fill,
                                                   std::span<runtime::SoaTransform> scratch);
  // The layer's root-motion delta from the per-track deltas (false when no track has weight).
  bool layer_root_delta(int layer, RootMotion& out) const;

  const Skeleton* skeleton_ = nullptr;
  ControllerOptions options_;
  std::vector<Track> tracks_;
  std::vector<Layer> layers_;
  std::vector<Change> schedule_;
  std::vector<Group> groups_;
  double time_s_ = 0.0;
  float priority_blend_ = 0.5f;
  RootMotion root_motion_;
  std::vector<FiredEvent> events_;
  std::size_t dropped_events_ = 0;
  std::function<void(const FiredEvent&)> callback_;
  // Scratch, sized at setup.
  std::vector<runtime::SoaTransform> rest_, layer_pose_, low_, high_, delta_, out_soa_;
  std::vector<RootMotion> track_deltas_;
  std::vector<double> old_times_;
  std::vector<runtime::BlendInput> inputs_, inputs_high_;
};

}  // namespace anima::mixer
