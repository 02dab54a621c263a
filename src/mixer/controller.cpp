#include "anima/mixer/controller.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <string>

namespace anima::mixer {

const char* to_string(PlaybackMode m) {
  switch (m) {
    case PlaybackMode::kLoop: return "loop";
    case PlaybackMode::kClamp: return "clamp";
    case PlaybackMode::kPingPong: return "ping-pong";
  }
  return "?";
}

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double wrap_pi(double a) {
  a = std::fmod(a, kTwoPi);
  if (a > std::numbers::pi) a -= kTwoPi;
  if (a <= -std::numbers::pi) a += kTwoPi;
  return a;
}

// Playback time -> time inside the clip. The cycle index c is returned so that callers that
// accumulate per cycle (root motion) use the same split as the mapping.
struct Mapped {
  double position;
  double cycle;
  bool mirrored;  // second half of a ping-pong cycle (clip plays backwards there)
};

Mapped map_time(double t, double d, PlaybackMode mode) {
  if (!(d > 0.0)) return {0.0, 0.0, false};
  switch (mode) {
    case PlaybackMode::kClamp: return {std::clamp(t, 0.0, d), 0.0, false};
    case PlaybackMode::kLoop: {
      const double c = std::floor(t / d);
      return {std::clamp(t - c * d, 0.0, d), c, false};
    }
    case PlaybackMode::kPingPong: {
      const double c = std::floor(t / (2.0 * d));
      const double u = std::clamp(t - c * 2.0 * d, 0.0, 2.0 * d);
      return u <= d ? Mapped{u, c, false} : Mapped{2.0 * d - u, c, true};
    }
  }
  return {0.0, 0.0, false};
}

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
  c.layers_.push_back(Layer{LayerDesc{"base", LayerMode::kOverride, 1.0f, {}, {}}});
  c.accum_.resize(n);
  c.layer_pose_.resize(n);
  c.low_.resize(n);
  c.high_.resize(n);
  c.delta_.resize(n);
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
  layers_.push_back(Layer{std::move(desc)});
  return static_cast<int>(layers_.size() - 1);
}

Controller::Group* Controller::group(int id) {
  for (Group& g : groups_)
    if (g.id == id) return &g;
  return nullptr;
}

Result<int> Controller::add_track(const Clip& clip, TrackDesc desc) {
  const std::string where = "track for clip '" + clip.name + "'";
  ANIMA_CHECK(clip.validate(*skeleton_));
  if (desc.layer < 0 || static_cast<std::size_t>(desc.layer) >= layers_.size())
    return make_error("layer " + std::to_string(desc.layer) + " does not exist", where);
  if (!std::isfinite(desc.weight) || !std::isfinite(desc.speed) || !finite(desc.position_s))
    return make_error("weight, speed and position must be finite", where);
  if (desc.sync_group >= 0 && !(clip.duration_s > 0.0f))
    return make_error("a synchronized track needs a clip with a positive duration", where);
  if (desc.packed != nullptr &&
      (desc.packed->joint_count() != skeleton_->joint_count() || std::abs(desc.packed->duration_s() - clip.duration_s) > 1e-4f))
    return make_error("the packed clip does not match the clip (joint count or duration differ)", where);
  Track t;
  t.clip = &clip;
  t.d = desc;
  t.time = desc.position_s;
  if (desc.mode == PlaybackMode::kClamp) t.time = std::clamp(t.time, 0.0, static_cast<double>(clip.duration_s));
  t.pose.resize(skeleton_->joint_count());
  if (desc.packed == nullptr) t.cursors.bind(clip);
  soa_.resize(runtime::soa_size(skeleton_->joint_count()));
  if (desc.sync_group >= 0) {
    if (Group* g = group(desc.sync_group)) {
      t.time = g->phase * clip.duration_s;
    } else {
      groups_.push_back(Group{desc.sync_group, desc.position_s / clip.duration_s});
    }
  }
  tracks_.push_back(std::move(t));
  inputs_.reserve(tracks_.size());
  track_deltas_.resize(tracks_.size());
  old_times_.resize(tracks_.size());
  return static_cast<int>(tracks_.size() - 1);
}

TrackState Controller::track(int i) const {
  if (!valid_track(i)) return {};
  const Track& t = tracks_[static_cast<std::size_t>(i)];
  TrackState s;
  s.clip = t.clip;
  s.weight = t.d.weight;
  s.speed = t.d.speed;
  s.enabled = t.d.enabled;
  s.priority = t.d.priority;
  s.mode = t.d.mode;
  s.layer = t.d.layer;
  s.sync_group = t.d.sync_group;
  s.time_s = t.time;
  s.position_s = static_cast<float>(map_time(t.time, t.clip->duration_s, t.d.mode).position);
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
  if (mode == PlaybackMode::kClamp && tr.d.sync_group < 0)
    tr.time = std::clamp(tr.time, 0.0, static_cast<double>(tr.clip->duration_s));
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
    g->phase = time_s / tr.clip->duration_s;
    for (Track& m : tracks_)
      if (m.d.sync_group == tr.d.sync_group) m.time = g->phase * m.clip->duration_s;
  } else {
    tr.time = tr.d.mode == PlaybackMode::kClamp ? std::clamp(time_s, 0.0, static_cast<double>(tr.clip->duration_s))
                                                 : time_s;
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
  const Clip& clip = *tracks_[static_cast<std::size_t>(track)].clip;
  events_.push_back(FiredEvent{track, event_index, &clip.events[event_index], backwards});
  if (callback_) callback_(events_.back());
}

void Controller::fire(int ti, double a, double b) {
  const Track& t = tracks_[static_cast<std::size_t>(ti)];
  const auto& evs = t.clip->events;
  const double d = t.clip->duration_s;
  if (evs.empty() || !(d > 0.0) || a == b) return;
  const PlaybackMode mode = t.d.mode;
  const bool forward = b > a;
  if (mode == PlaybackMode::kClamp) {
    a = std::clamp(a, 0.0, d);
    b = std::clamp(b, 0.0, d);
  }
  // Instants of one cycle, in increasing time: k < n: events[k] at base + e; ping-pong also
  // k >= n: events[2n-1-k] mirrored at base + 2d - e (skipped at the turns 0 and d, which the
  // first half already has).
  const std::size_t n = evs.size();
  const bool pp = mode == PlaybackMode::kPingPong;
  const double period = mode == PlaybackMode::kClamp ? 0.0 : (pp ? 2.0 * d : d);
  const std::size_t per_cycle = pp ? 2 * n : n;
  auto instant = [&](std::size_t k, double base, std::size_t* index, bool* mirrored) -> double {
    if (k < n) {
      *index = k;
      *mirrored = false;
      return base + evs[k].time_s;
    }
    const std::size_t i = 2 * n - 1 - k;
    *index = i;
    *mirrored = true;
    const double e = evs[i].time_s;
    if (e <= 0.0 || e >= d) return std::numeric_limits<double>::quiet_NaN();
    return base + 2.0 * d - e;
  };
  const double lo = std::min(a, b), hi = std::max(a, b);
  const double c_first = period > 0.0 ? std::floor(lo / period) : 0.0;
  const double c_last = period > 0.0 ? std::floor(hi / period) : 0.0;
  // Every event has at least one instant per cycle, so once the event cap is reached the
  // remaining whole cycles are counted, not walked.
  auto in_range = [&](double x) { return forward ? (x > a && x <= b) : (x >= b && x < a); };
  auto count_valid = [&]() {
    std::size_t c = 0;
    for (std::size_t k = 0; k < per_cycle; ++k) {
      std::size_t idx;
      bool m;
      if (!std::isnan(instant(k, 0.0, &idx, &m))) ++c;
    }
    return c;
  };
  const double cycles = c_last - c_first + 1.0;
  for (double step = 0.0; step < cycles; step += 1.0) {
    const double c = forward ? c_first + step : c_last - step;
    // Normally the cap is what stops the walk; the step limit covers times so large that the
    // instants of a cycle round onto its boundaries and nothing fires.
    const bool capped = events_.size() >= options_.max_events_per_update ||
                        step > static_cast<double>(options_.max_events_per_update);
    if (capped && step >= 1.0 && cycles - step > 2.0) {
      // Cycles strictly between the first and the last are whole: count them as dropped and
      // skip to the last one (saturating: absurd steps must not overflow the counter).
      const double skipped = std::min(cycles - step - 1.0, 1e15);
      dropped_events_ += static_cast<std::size_t>(skipped) * count_valid();
      step = cycles - 1.0 - 1.0;  // loop increment lands on the last cycle
      continue;
    }
    const double base = c * period;
    for (std::size_t kk = 0; kk < per_cycle; ++kk) {
      const std::size_t k = forward ? kk : per_cycle - 1 - kk;
      std::size_t idx;
      bool mirrored;
      const double x = instant(k, base, &idx, &mirrored);
      if (std::isnan(x) || !in_range(x)) continue;
      emit(ti, idx, mirrored == forward);
    }
  }
}

RootMotion Controller::track_root_delta(const Track& t, double t0, double t1) const {
  // Horizontal motion as complex numbers w = z + i x, so that a yaw psi about +y is a product
  // with e^(i psi). A motion (delta, psi) is expressed in the root's heading frame where it
  // starts; motions compose as (d1, p1) then (d2, p2) = (d1 + e^(i p1) d2, p1 + p2).
  RootMotion r;
  const int root = options_.root_joint;
  const double d = t.clip->duration_s;
  if (root < 0 || t0 == t1 || !(d > 0.0)) return r;
  using C = std::complex<double>;
  const JointTrack& jt = t.clip->joints[static_cast<std::size_t>(root)];
  const Transform& rest = skeleton_->rest_pose()[static_cast<std::size_t>(root)];
  auto w_at = [&](double p) {
    const vec3 v = jt.translation.empty() ? rest.translation : clip::sample(jt.translation, static_cast<float>(p));
    return C(v.z, v.x);
  };
  auto yaw_at = [&](double p) {
    return static_cast<double>(yaw_of(jt.rotation.empty() ? rest.rotation : clip::sample(jt.rotation, static_cast<float>(p))));
  };
  struct Motion {
    C delta;
    double yaw;
  };
  // Motion between two clip times: path independent inside the clip (it telescopes).
  auto segment = [&](double a, double b) {
    const double ya = yaw_at(a);
    return Motion{std::polar(1.0, -ya) * (w_at(b) - w_at(a)), wrap_pi(yaw_at(b) - ya)};
  };
  auto then = [](const Motion& m1, const Motion& m2) {
    return Motion{m1.delta + std::polar(1.0, m1.yaw) * m2.delta, m1.yaw + m2.yaw};
  };
  const Mapped m0 = map_time(t0, d, t.d.mode), m1 = map_time(t1, d, t.d.mode);
  Motion total{};
  if (t.d.mode != PlaybackMode::kLoop || m0.cycle == m1.cycle) {
    // Clamp and ping-pong (and a loop inside one cycle) only move along the clip.
    total = segment(m0.position, m1.position);
  } else {
    const bool forward = m1.cycle > m0.cycle;
    const double whole = std::abs(m1.cycle - m0.cycle) - 1.0;  // complete cycles in between
    const Motion cycle = forward ? segment(0.0, d) : segment(d, 0.0);
    // n cycles: delta * sum_k e^(i k psi) = delta * (1 - e^(i n psi)) / (1 - e^(i psi)).
    Motion cycles{C(0.0), whole * cycle.yaw};
    if (whole > 0.0) {
      const C q = std::polar(1.0, cycle.yaw);
      cycles.delta = std::abs(1.0 - q) < 1e-9 ? whole * cycle.delta
                                              : cycle.delta * (1.0 - std::polar(1.0, whole * cycle.yaw)) / (1.0 - q);
    }
    total = then(then(segment(m0.position, forward ? d : 0.0), cycles), segment(forward ? 0.0 : d, m1.position));
  }
  r.translation = vec3(static_cast<float>(total.delta.imag()), 0.0f, static_cast<float>(total.delta.real()));
  r.yaw_rad = static_cast<float>(total.yaw);
  return r;
}

bool Controller::blend_layer_tracks(int layer, std::span<const Transform> fill, std::span<Transform> out,
                                    const std::vector<RootMotion>* deltas, RootMotion* delta_out, bool poses) {
  bool have[2] = {false, false};
  RootMotion gd[2];
  for (int g = 0; g < 2; ++g) {
    inputs_.clear();
    float total = 0.0f;
    for (std::size_t i = 0; i < tracks_.size(); ++i) {
      const Track& t = tracks_[i];
      if (t.d.layer != layer || !t.d.enabled || !(t.d.weight > 0.0f) || static_cast<int>(t.d.priority) != g) continue;
      total += t.d.weight;
      if (poses) inputs_.push_back(BlendInput{t.pose, t.d.weight, {}});
      if (deltas) {
        gd[g].translation += t.d.weight * (*deltas)[i].translation;
        gd[g].yaw_rad += t.d.weight * (*deltas)[i].yaw_rad;
      }
    }
    if (!(total > 0.0f)) continue;
    have[g] = true;
    const float inv = 1.0f / std::max(total, 1.0f);  // missing weight: the fill, which does not move
    gd[g].translation *= inv;
    gd[g].yaw_rad *= inv;
    // Cannot fail: sizes are fixed at setup.
    if (poses) (void)blend(inputs_, fill, g == 0 ? std::span<Transform>(low_) : std::span<Transform>(high_));
  }
  if (!have[0] && !have[1]) return false;
  const float pb = have[0] && have[1] ? priority_blend_ : (have[1] ? 1.0f : 0.0f);
  if (poses) (void)blend_layer(low_, high_, pb, {}, out);
  if (delta_out) {
    delta_out->translation = gd[0].translation + (gd[1].translation - gd[0].translation) * pb;
    delta_out->yaw_rad = gd[0].yaw_rad + (gd[1].yaw_rad - gd[0].yaw_rad) * pb;
  }
  return true;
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
      const double w = std::max(0.0f, t.d.weight), d = t.clip->duration_s;
      sw += w;
      sws += w * t.d.speed;
      swd += w * d;
      ss += t.d.speed;
      sd += d;
    }
    if (sd > 0.0) g.phase += dt * (sw > 0.0 ? sws / swd : ss / sd);
    // Synced tracks follow the phase even while disabled, so they come back in step.
    for (Track& t : tracks_)
      if (t.d.sync_group == g.id) t.time = g.phase * t.clip->duration_s;
  }
  for (Track& t : tracks_) {
    if (t.d.sync_group >= 0 || !t.d.enabled) continue;
    t.time += static_cast<double>(t.d.speed) * dt;
    if (t.d.mode == PlaybackMode::kClamp) t.time = std::clamp(t.time, 0.0, static_cast<double>(t.clip->duration_s));
  }
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    if (std::isfinite(tracks_[i].time)) continue;
    // Only absurd speed * dt gets here; leave the tracks where they were.
    for (std::size_t k = 0; k < tracks_.size(); ++k) tracks_[k].time = old_times_[k];
    for (Group& g : groups_) g.phase = g.old_phase;
    return make_error("track " + std::to_string(i) + " ('" + tracks_[i].clip->name +
                          "'): playback time overflows (speed * dt too large)",
                      "mixer::Controller::update");
  }

  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const Track& t = tracks_[i];
    const bool live = t.d.enabled;
    if (live && t.d.weight >= options_.min_event_weight) fire(static_cast<int>(i), old_times_[i], t.time);
    track_deltas_[i] = live ? track_root_delta(t, old_times_[i], t.time) : RootMotion{};
  }

  // Root motion, combined with the weights the root joint gets in evaluate().
  root_motion_ = RootMotion{};
  if (options_.root_joint >= 0) {
    const std::size_t root = static_cast<std::size_t>(options_.root_joint);
    for (std::size_t l = 0; l < layers_.size(); ++l) {
      RootMotion ld;
      if (!blend_layer_tracks(static_cast<int>(l), {}, {}, &track_deltas_, &ld, false)) continue;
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

Status Controller::evaluate(std::span<Transform> out) {
  const std::size_t n = skeleton_->joint_count();
  if (out.size() != n)
    return make_error("mixer::Controller::evaluate: output has " + std::to_string(out.size()) +
                      " transforms, the skeleton " + std::to_string(n) + " joints");
  for (Track& t : tracks_) {
    if (!t.d.enabled || !(t.d.weight > 0.0f)) continue;
    const float p = static_cast<float>(map_time(t.time, t.clip->duration_s, t.d.mode).position);
    if (t.d.packed != nullptr) {
      ANIMA_CHECK(compress::sample_packed(*t.d.packed, p, soa_));
      ANIMA_CHECK(runtime::from_soa(soa_, t.pose));
      continue;
    }
    if (!t.cursors.bound_to(*t.clip)) t.cursors.bind(*t.clip);  // bound in add_track; clips must not change
    ANIMA_CHECK(runtime::sample(*t.clip, *skeleton_, p, t.cursors, t.pose));
  }
  const auto rest = skeleton_->rest_pose();
  std::copy(rest.begin(), rest.end(), out.begin());
  for (std::size_t l = 0; l < layers_.size(); ++l) {
    const LayerDesc& L = layers_[l].d;
    const bool additive = L.mode == LayerMode::kAdditive;
    const std::span<const Transform> fill = additive ? std::span<const Transform>(L.reference_pose) : rest;
    if (!blend_layer_tracks(static_cast<int>(l), fill, layer_pose_, nullptr, nullptr, true)) continue;
    if (additive) {
      ANIMA_CHECK(additive_delta(layer_pose_, L.reference_pose, delta_));
      ANIMA_CHECK(apply_additive(out, delta_, L.weight, L.joint_weights, out));
    } else {
      ANIMA_CHECK(blend_layer(out, layer_pose_, L.weight, L.joint_weights, out));
    }
  }
  if (options_.remove_root_motion && options_.root_joint >= 0) {
    const std::size_t r = static_cast<std::size_t>(options_.root_joint);
    out[r].translation.x = rest[r].translation.x;
    out[r].translation.z = rest[r].translation.z;
    out[r].rotation = remove_yaw(out[r].rotation);
  }
  return ok();
}

}  // namespace anima::mixer
