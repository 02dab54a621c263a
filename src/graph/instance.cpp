// GraphInstance: advance (phases, events, root motion, fades, transitions) and evaluate
// (sample, blend, inertialize, layers). See instance.h for the rules.
#include "anima/graph/instance.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "anima/mixer/pose_ops.h"

namespace anima::graph {

namespace {

constexpr const char* kWhere = "graph::GraphInstance";

float layer_weight(const Graph::Layer& layer, std::span<const float> params) {
  float w = layer.weight;
  if (layer.weight_parameter != kNone) w *= params[layer.weight_parameter];
  return std::isfinite(w) ? std::max(0.0f, w) : 0.0f;
}

// A sample's unwrapped clip time as a time inside the clip: loops wrap, one-shots clamp.
float in_clip(const Graph::Sample& s, double t) {
  const double d = s.duration_s;
  if (!s.loop) return static_cast<float>(std::clamp(t, 0.0, d));
  const double u = t - std::floor(t / d) * d;
  return static_cast<float>(std::clamp(u, 0.0, d));
}

}  // namespace

// ---- Scratch ----

EvaluationScratch EvaluationScratch::for_graph(const Graph& graph) {
  EvaluationScratch s;
  s.groups_ = runtime::soa_size(graph.skeleton().joint_count());
  s.max_leaves_ = std::max<std::uint32_t>(1, graph.max_leaves());
  s.poses_.resize(static_cast<std::size_t>(s.max_leaves_) * s.groups_);
  s.layer_.resize(s.groups_);
  s.delta_.resize(s.groups_);
  s.inputs_.resize(s.max_leaves_);
  return s;
}

// ---- Creation and parameters ----

GraphInstance GraphInstance::create(const Graph& graph) {
  GraphInstance g;
  g.graph_ = &graph;
  const auto params = graph.parameters();
  g.params_.resize(params.size());
  for (std::size_t i = 0; i < params.size(); ++i) g.params_[i] = params[i].default_value;
  g.trigger_age_.assign(params.size(), 0.0f);
  const std::size_t states = graph.states().size();
  g.phase_.assign(states, 0.0);
  g.prev_phase_.assign(states, 0.0);
  g.played_.assign(states, 0);
  g.sample_weight_.assign(graph.samples().size(), 0.0f);
  g.blend_hint_.assign(states, 0);
  g.root_cache_.assign(graph.samples().size(), RootCache{});
  g.stack_capacity_ = graph.options().max_fading_states + 1;
  g.stacks_.assign(graph.machines().size() * g.stack_capacity_, ActiveState{});
  g.stack_size_.assign(graph.machines().size(), 0);
  g.running_.assign(graph.machines().size(), 0);
  g.entered_.assign(graph.machines().size(), 0);
  const std::size_t groups = runtime::soa_size(graph.skeleton().joint_count());
  g.layers_.resize(graph.layers().size());
  for (std::size_t l = 0; l < graph.layers().size(); ++l) {
    if (!graph.layers()[l].inertializes) continue;
    LayerState& L = g.layers_[l];
    L.last.resize(groups);
    L.before_last.resize(groups);
    L.joints.resize(graph.skeleton().joint_count());
  }
  std::uint32_t leaves = 0;
  for (const Graph::Layer& layer : graph.layers()) {
    g.leaf_offset_.push_back(leaves);
    leaves += layer.max_leaves;
  }
  g.leaf_count_.assign(graph.layers().size(), 0);
  g.leaves_.resize(std::max<std::uint32_t>(1, leaves));
  g.moved_.resize(leaves);
  g.events_.resize(graph.options().max_events_per_advance);
  g.changes_.resize(graph.machines().size());  // at most one transition per machine per advance
  for (const Graph::Layer& layer : graph.layers()) {
    g.running_[layer.machine] = 1;
    g.reset_machine(layer.machine);
  }
  for (std::size_t m = 0; m < graph.machines().size(); ++m)
    if (g.running_[m]) g.compute_weights(static_cast<std::uint16_t>(m));
  for (std::size_t l = 0; l < graph.layers().size(); ++l) g.gather_layer(l);
  return g;
}

Status GraphInstance::set_float(std::uint16_t p, float v) {
  if (p >= params_.size()) return make_error("no parameter " + std::to_string(p), kWhere);
  const Graph::Parameter& d = graph_->parameters()[p];
  if (d.type != ParameterType::kFloat) return make_error("parameter '" + d.name + "' is a " + to_string(d.type), kWhere);
  if (!std::isfinite(v)) return make_error("parameter '" + d.name + "': value not finite", kWhere);
  params_[p] = v;
  return ok();
}

Status GraphInstance::set_bool(std::uint16_t p, bool v) {
  if (p >= params_.size()) return make_error("no parameter " + std::to_string(p), kWhere);
  const Graph::Parameter& d = graph_->parameters()[p];
  if (d.type != ParameterType::kBool) return make_error("parameter '" + d.name + "' is a " + to_string(d.type), kWhere);
  params_[p] = v ? 1.0f : 0.0f;
  return ok();
}

Status GraphInstance::set_trigger(std::uint16_t p) {
  if (p >= params_.size()) return make_error("no parameter " + std::to_string(p), kWhere);
  const Graph::Parameter& d = graph_->parameters()[p];
  if (d.type != ParameterType::kTrigger) return make_error("parameter '" + d.name + "' is a " + to_string(d.type), kWhere);
  params_[p] = 1.0f;
  trigger_age_[p] = 0.0f;
  return ok();
}

Status GraphInstance::reset_trigger(std::uint16_t p) {
  if (p >= params_.size()) return make_error("no parameter " + std::to_string(p), kWhere);
  if (graph_->parameters()[p].type != ParameterType::kTrigger)
    return make_error("parameter '" + graph_->parameters()[p].name + "' is not a trigger", kWhere);
  params_[p] = 0.0f;
  return ok();
}

float GraphInstance::value(std::uint16_t p) const { return p < params_.size() ? params_[p] : 0.0f; }

std::uint16_t GraphInstance::parameter_index(std::string_view name) const {
  const auto p = graph_->find_parameter(name);
  return p ? *p : kNone;
}

Status GraphInstance::set_float(std::string_view name, float v) {
  const std::uint16_t p = parameter_index(name);
  if (p == kNone) return make_error("no parameter '" + std::string(name) + "'", kWhere);
  return set_float(p, v);
}
Status GraphInstance::set_bool(std::string_view name, bool v) {
  const std::uint16_t p = parameter_index(name);
  if (p == kNone) return make_error("no parameter '" + std::string(name) + "'", kWhere);
  return set_bool(p, v);
}
Status GraphInstance::set_trigger(std::string_view name) {
  const std::uint16_t p = parameter_index(name);
  if (p == kNone) return make_error("no parameter '" + std::string(name) + "'", kWhere);
  return set_trigger(p);
}

// ---- Inspection ----

std::uint16_t GraphInstance::current_state(std::uint16_t machine) const {
  if (machine >= stack_size_.size() || stack_size_[machine] == 0) return kNone;
  return stacks_[machine * stack_capacity_ + stack_size_[machine] - 1].state;
}

std::span<const ActiveState> GraphInstance::active_states(std::uint16_t machine) const {
  if (machine >= stack_size_.size()) return {};
  return {stacks_.data() + machine * stack_capacity_, stack_size_[machine]};
}

bool GraphInstance::machine_running(std::uint16_t machine) const {
  return machine < running_.size() && running_[machine] != 0;
}

float GraphInstance::sample_time(std::uint32_t sample) const {
  const Graph::Sample& s = graph_->samples()[sample];
  return in_clip(s, clip_time(sample, phase_[s.state]));
}

bool GraphInstance::inertializing(std::uint16_t layer) const {
  return layer < layers_.size() && (layers_[layer].active || layers_[layer].pending);
}

// ---- Machines and phases ----

void GraphInstance::enter(std::uint16_t state, double phase) {
  phase_[state] = phase;
  prev_phase_[state] = phase;
  const Graph::State& st = graph_->states()[state];
  for (std::uint32_t k = 0; k < st.sample_count; ++k) root_cache_[st.first_sample + k] = RootCache{};
  if (st.kind == MotionKind::kMachine) {
    running_[st.sub_machine] = 1;
    reset_machine(st.sub_machine);
  }
}

void GraphInstance::reset_machine(std::uint16_t machine) {
  const Graph::Machine& m = graph_->machines()[machine];
  stack_size_[machine] = 1;
  stacks_[machine * stack_capacity_] = ActiveState{m.entry, kNone, 1.0f, 0.0f, 0.0f, 1.0f, 1.0f};
  entered_[machine] = advance_count_;
  enter(m.entry, 0.0);
  compute_weights(machine);
}

// Blend-space weights of the states a machine plays (and, below them, of their sub-machines).
void GraphInstance::compute_weights(std::uint16_t machine) {
  const Graph& g = *graph_;
  for (std::uint16_t e = 0; e < stack_size_[machine]; ++e) {
    const Graph::State& st = g.states()[stacks_[machine * stack_capacity_ + e].state];
    std::span<float> w(sample_weight_.data() + st.first_sample, st.sample_count);
    switch (st.kind) {
      case MotionKind::kClip: w[0] = 1.0f; break;
      case MotionKind::kBlend1D: blend_weights_1d(g.blend_x(st), g.blend_order(st), params_[st.x_parameter], w); break;
      case MotionKind::kBlend2D:
        blend_weights_2d(g.blend_points(st), g.blend_triangulation(st), vec2(params_[st.x_parameter], params_[st.y_parameter]),
                         w, &blend_hint_[stacks_[machine * stack_capacity_ + e].state]);
        break;
      case MotionKind::kMachine: compute_weights(st.sub_machine); break;
    }
  }
}

double GraphInstance::clip_time(std::uint32_t sample, double phase) const {
  const Graph::Sample& s = graph_->samples()[sample];
  const double d = s.duration_s;
  if (!s.loop) return std::clamp(phase, 0.0, 1.0) * d;
  if (s.marker_count == 1) return s.first_marker_s + phase * d;
  const auto& markers = graph_->clips()[s.clip].markers;
  const std::size_t M = markers.size();
  const double sm = phase * static_cast<double>(M);
  const double k = std::floor(sm);
  const double f = sm - k;
  const double cycle = std::floor(k / static_cast<double>(M));
  const auto kk = static_cast<std::size_t>(std::clamp(k - cycle * static_cast<double>(M), 0.0, static_cast<double>(M - 1)));
  const double m0 = markers[kk];
  const double m1 = kk + 1 < M ? markers[kk + 1] : markers[0] + d;
  return cycle * d + m0 + f * (m1 - m0);
}

// Cycles per second at `phase` (the sign is the speed's; backward playback takes the rate of
// the segment it moves into).
double GraphInstance::phase_rate(const Graph::State& st, double phase) const {
  const Graph& g = *graph_;
  float speed = st.speed;
  if (st.speed_parameter != kNone) speed *= params_[st.speed_parameter];
  if (speed == 0.0f || !std::isfinite(speed)) return 0.0;
  const float* w = sample_weight_.data() + st.first_sample;
  const Graph::Sample* samples = g.samples().data() + st.first_sample;
  float sws = 0.0f, swl = 0.0f;
  if (!st.loop || st.marker_count == 1) {  // the common case: whole cycles
    for (std::uint32_t i = 0; i < st.sample_count; ++i) {
      sws += w[i] * samples[i].speed;
      swl += w[i] * samples[i].duration_s;
    }
    return swl > 0.0f ? static_cast<double>(speed * sws) / swl : 0.0;
  }
  const double M = st.marker_count;
  const double sm = phase * M;
  const double k = speed > 0.0f ? std::floor(sm) : std::ceil(sm) - 1.0;
  const auto seg = static_cast<std::size_t>(std::clamp(k - std::floor(k / M) * M, 0.0, M - 1.0));  // in [0, M)
  for (std::uint32_t i = 0; i < st.sample_count; ++i) {
    if (!(w[i] > 0.0f)) continue;
    const auto& markers = g.clips()[samples[i].clip].markers;
    const double m0 = markers[seg];
    const double m1 = seg + 1 < markers.size() ? markers[seg + 1] : markers[0] + samples[i].duration_s;
    sws += w[i] * samples[i].speed;
    swl += w[i] * static_cast<float>((m1 - m0) * M);
  }
  return swl > 0.0f ? static_cast<double>(speed * sws) / swl : 0.0;
}

void GraphInstance::advance_phases(std::uint16_t machine, float dt) {
  const Graph& g = *graph_;
  for (std::uint16_t e = 0; e < stack_size_[machine]; ++e) {
    const std::uint16_t s = stacks_[machine * stack_capacity_ + e].state;
    if (played_[s] == advance_count_) continue;  // in the stack twice: one phase, moved once
    played_[s] = advance_count_;
    const Graph::State& st = g.states()[s];
    prev_phase_[s] = phase_[s];
    if (st.kind == MotionKind::kMachine) {
      advance_phases(st.sub_machine, dt);
      continue;
    }
    double u = phase_[s];
    if (!st.loop) {
      u = std::clamp(u + phase_rate(st, u) * dt, 0.0, 1.0);
    } else if (st.marker_count == 1) {
      u += phase_rate(st, u) * dt;
    } else {
      // Segment by segment: each has its own rate. Bounded; the remainder goes at the last rate.
      const double M = st.marker_count;
      double left = dt;
      for (int step = 0; step < 4 * static_cast<int>(M) + 4 && left > 0.0; ++step) {
        const double r = phase_rate(st, u);
        if (r == 0.0) {
          left = 0.0;
          break;
        }
        const double sm = u * M;
        const double edge = (r > 0.0 ? std::floor(sm) + 1.0 : std::ceil(sm) - 1.0) / M;
        const double need = (edge - u) / r;
        if (need >= left) {
          u += r * left;
          left = 0.0;
        } else {
          u = edge;
          left -= need;
        }
      }
      if (left > 0.0) u += phase_rate(st, u) * left;
    }
    phase_[s] = u;
  }
}

std::size_t GraphInstance::gather_leaves(std::uint16_t machine, float weight, Leaf* out, std::size_t count,
                                         std::size_t capacity) const {
  const Graph& g = *graph_;
  const std::uint16_t n = stack_size_[machine];
  const ActiveState* stack = stacks_.data() + machine * stack_capacity_;
  for (int e = n - 1; e >= 0; --e) {
    const float w = weight * stack[e].weight;
    if (!(w > 0.0f)) continue;
    const Graph::State& st = g.states()[stack[e].state];
    if (st.kind == MotionKind::kMachine) {
      count = gather_leaves(st.sub_machine, w, out, count, capacity);
      continue;
    }
    for (std::uint32_t k = 0; k < st.sample_count; ++k) {
      const float lw = w * sample_weight_[st.first_sample + k];
      if (!(lw > 0.0f)) continue;
      const std::uint32_t sample = st.first_sample + k;
      std::size_t i = 0;
      while (i < count && out[i].sample != sample) ++i;
      if (i == count) {
        if (count == capacity) continue;  // cannot happen: max_leaves bounds distinct samples
        out[count++] = Leaf{sample, 0.0f};
      }
      out[i].weight += lw;
    }
  }
  return count;
}

void GraphInstance::gather_layer(std::size_t l) {
  const Graph::Layer& layer = graph_->layers()[l];
  leaf_count_[l] = static_cast<std::uint32_t>(
      gather_leaves(layer.machine, 1.0f, leaves_.data() + leaf_offset_[l], 0, layer.max_leaves));
}

void GraphInstance::fire_events(std::uint16_t layer) {
  const Graph& g = *graph_;
  const Leaf* leaves = leaves_.data() + leaf_offset_[layer];
  const std::size_t leaf_count = leaf_count_[layer];
  const ClipSet& clips = g.clips();
  // Layers that cannot move the root (no root joint, weight 0, masked off) record nothing.
  const Graph::Layer& L = g.layers()[layer];
  const bool root_moves = clips.root_joint() >= 0 && (layer == 0 || layer_weight(L, params_) * L.root_mask > 0.0f);
  for (std::size_t i = 0; i < leaf_count; ++i) {
    const Leaf& leaf = leaves[i];
    const Graph::Sample& s = g.samples()[leaf.sample];
    const Graph::State& st = g.states()[s.state];
    const ClipEntry& c = clips[s.clip];
    const double t0 = clip_time(leaf.sample, prev_phase_[s.state]);
    const double t1 = clip_time(leaf.sample, phase_[s.state]);
    if (root_moves && t0 != t1 && moved_count_ < moved_.size()) {
      moved_[moved_count_++] = Moved{leaf.sample, layer, leaf.weight, t0, t1};
      // Where the last advance ended is where this one starts.
      RootCache& rc = root_cache_[leaf.sample];
      rc.start_valid = rc.end_valid && rc.end_time == t0;
      rc.start = rc.end, rc.start_time = t0;
      rc.end_valid = false;
    }
    if (c.events.empty() || leaf.weight < g.options().min_event_weight) continue;
    // Events: the state's dominant sample only (the first of equals).
    bool dominant = true;
    const float w = sample_weight_[leaf.sample];
    for (std::uint32_t k = 0; k < st.sample_count && dominant; ++k) {
      const float o = sample_weight_[st.first_sample + k];
      dominant = !(o > w || (o == w && st.first_sample + k < leaf.sample));
    }
    if (!dominant) continue;
    const auto mode = st.loop ? mixer::PlaybackMode::kLoop : mixer::PlaybackMode::kClamp;
    dropped_events_ += mixer::for_each_crossed_event(
        c.events, c.duration_s, mode, t0, t1, events_.size() - event_count_, [&](std::size_t index, bool backwards) {
          events_[event_count_++] = GraphEvent{layer, s.state, s.clip, static_cast<std::uint32_t>(index), &c.events[index],
                                               leaf.weight, backwards};
        });
  }
}

const mixer::RootMotion& GraphInstance::root_motion() {
  if (root_motion_ready_) return root_motion_;
  root_motion_ready_ = true;
  const Graph& g = *graph_;
  const ClipSet& clips = g.clips();
  root_motion_ = {};
  std::size_t k = 0;
  for (std::size_t l = 0; l < g.layers().size(); ++l) {
    mixer::RootMotion m;
    bool moved = false;
    for (; k < moved_count_ && moved_[k].layer == l; ++k) {
      const Moved& mv = moved_[k];
      const Graph::Sample& s = g.samples()[mv.sample];
      const ClipEntry& c = clips[s.clip];
      const auto mode = g.states()[s.state].loop ? mixer::PlaybackMode::kLoop : mixer::PlaybackMode::kClamp;
      RootCache& rc = root_cache_[mv.sample];
      auto root_at = [&](double t) {
        return clips.sample_root(s.clip, static_cast<float>(mixer::map_time(t, c.duration_s, mode).position));
      };
      if (!rc.start_valid) rc.start = root_at(mv.t0), rc.start_valid = true;
      if (!(rc.end_valid && rc.end_time == mv.t1)) rc.end = root_at(mv.t1), rc.end_time = mv.t1, rc.end_valid = true;
      // Headings relative to the root's rest rotation: a root whose own axes are not upright (a
      // Biped pelvis) still turns and moves about +y as the body does.
      const quat rest_inv = glm::conjugate(g.skeleton().rest_pose()[static_cast<std::size_t>(clips.root_joint())].rotation);
      auto rel = [&](Transform x) {
        x.rotation = x.rotation * rest_inv;
        return x;
      };
      const mixer::RootMotion d = mixer::root_motion_between(rel(rc.start), rel(rc.end), mv.t0, mv.t1, c.duration_s, mode,
                                                             rel(c.root_begin), rel(c.root_end));
      m.translation += mv.weight * d.translation;
      m.yaw_rad += mv.weight * d.yaw_rad;
      moved = true;
    }
    if (!moved) continue;
    const Graph::Layer& layer = g.layers()[l];
    const float w = l == 0 ? 1.0f : layer_weight(layer, params_) * layer.root_mask;
    if (layer.mode == LayerBlend::kOverride) {
      const float f = std::clamp(w, 0.0f, 1.0f);
      root_motion_.translation += (m.translation - root_motion_.translation) * f;
      root_motion_.yaw_rad += (m.yaw_rad - root_motion_.yaw_rad) * f;
    } else {
      root_motion_.translation += w * m.translation;
      root_motion_.yaw_rad += w * m.yaw_rad;
    }
  }
  return root_motion_;
}

// ---- Fades and transitions ----

void GraphInstance::progress_fades(std::uint16_t machine, float dt) {
  ActiveState* stack = stacks_.data() + machine * stack_capacity_;
  std::uint16_t& n = stack_size_[machine];
  const Graph& g = *graph_;
  ActiveState& top = stack[n - 1];
  if (top.fade < 1.0f) {
    top.elapsed_s += dt;
    top.fade = top.duration_s > 0.0f ? std::min(1.0f, top.elapsed_s / top.duration_s) : 1.0f;
  }
  if (top.fade >= 1.0f && n > 1) {  // done: the states beneath are gone
    for (std::uint16_t k = 0; k + 1 < n; ++k) {
      const Graph::State& st = g.states()[stack[k].state];
      if (st.kind == MotionKind::kMachine && stack[k].state != top.state) running_[st.sub_machine] = 0;
    }
    stack[0] = top;
    n = 1;
  }
  update_weights(machine);
  for (std::uint16_t e = 0; e < n; ++e) {
    const Graph::State& st = g.states()[stack[e].state];
    if (st.kind == MotionKind::kMachine) progress_fades(st.sub_machine, dt);
  }
}

void GraphInstance::update_weights(std::uint16_t machine) {
  ActiveState* stack = stacks_.data() + machine * stack_capacity_;
  const std::uint16_t n = stack_size_[machine];
  if (n == 1) {
    stack[0].weight = 1.0f;
    return;
  }
  const float a = std::clamp(stack[n - 1].fade, 0.0f, 1.0f);
  for (std::uint16_t e = 0; e + 1 < n; ++e) stack[e].weight = stack[e].start_weight * (1.0f - a);
  stack[n - 1].weight = a;
}

bool GraphInstance::exit_passed(std::uint16_t state, float exit_phase) const {
  const Graph::State& st = graph_->states()[state];
  if (st.kind == MotionKind::kMachine) {
    const std::uint16_t cur = current_state(st.sub_machine);
    return cur != kNone && exit_passed(cur, exit_phase);
  }
  const double u0 = prev_phase_[state], u1 = phase_[state];
  const double e = exit_phase;
  if (!st.loop) return u1 >= e;  // one-shot: once at least that far
  // Looping: the instants e + k crossed by this advance, (u0, u1] forward, [u1, u0) backward.
  if (u1 > u0) return std::floor(u1 - e) > std::floor(u0 - e);
  if (u1 < u0) return std::ceil(u1 - e) < std::ceil(u0 - e);
  return false;
}

bool GraphInstance::conditions_hold(const Graph::Transition& t) const {
  const auto conds = graph_->conditions();
  for (std::uint32_t i = 0; i < t.condition_count; ++i) {
    const Graph::Condition& c = conds[t.first_condition + i];
    const float v = params_[c.parameter];
    bool holds = false;
    switch (c.op) {
      case Compare::kGreater: holds = v > c.value; break;
      case Compare::kGreaterEqual: holds = v >= c.value; break;
      case Compare::kLess: holds = v < c.value; break;
      case Compare::kLessEqual: holds = v <= c.value; break;
      case Compare::kEqual: holds = v == c.value; break;
      case Compare::kNotEqual: holds = v != c.value; break;
      case Compare::kIsTrue: holds = v != 0.0f; break;
      case Compare::kIsFalse: holds = v == 0.0f; break;
      case Compare::kTriggered: holds = v != 0.0f; break;
    }
    if (!holds) return false;
  }
  return true;
}

double GraphInstance::source_phase(std::uint16_t state) const {
  const Graph::State& st = graph_->states()[state];
  if (st.kind == MotionKind::kMachine) {
    const std::uint16_t cur = current_state(st.sub_machine);
    return cur == kNone ? 0.0 : source_phase(cur);
  }
  const double u = phase_[state];
  return st.loop ? u - std::floor(u) : std::clamp(u, 0.0, 1.0);
}

void GraphInstance::try_transitions(std::uint16_t machine) {
  const Graph& g = *graph_;
  ActiveState* stack = stacks_.data() + machine * stack_capacity_;
  std::uint16_t& n = stack_size_[machine];
  const ActiveState top = stack[n - 1];
  bool locked = false;
  if (top.fade < 1.0f && top.transition != kNone && !g.transitions()[top.transition].interruptible) locked = true;
  const Graph::State& st = g.states()[top.state];
  for (std::uint32_t o = 0; o < st.outgoing_count && !locked; ++o) {
    const std::uint16_t ti = g.outgoing()[st.first_outgoing + o];
    const Graph::Transition& t = g.transitions()[ti];
    if (!conditions_hold(t)) continue;
    if (t.exit_phase >= 0.0f && !exit_passed(top.state, t.exit_phase)) continue;
    // Fire.
    for (std::uint32_t c = 0; c < t.condition_count; ++c) {
      const Graph::Condition& cond = g.conditions()[t.first_condition + c];
      if (cond.op == Compare::kTriggered) params_[cond.parameter] = 0.0f;
    }
    if (change_count_ < changes_.size()) changes_[change_count_++] = StateChange{machine, top.state, t.to, ti};
    bool in_stack = false;
    for (std::uint16_t e = 0; e < n; ++e) in_stack = in_stack || stack[e].state == t.to;
    const bool restart = t.to == top.state;  // to_self
    if (restart || !in_stack) enter(t.to, t.sync ? source_phase(top.state) : static_cast<double>(t.start_phase));
    const bool instant = t.duration_s <= 0.0f;
    if (t.blend == TransitionBlend::kInertialize || instant) {
      stack[0] = ActiveState{t.to, ti, 1.0f, 0.0f, t.duration_s, 1.0f, 1.0f};
      n = 1;
      if (t.blend == TransitionBlend::kInertialize && !instant) {
        LayerState& L = layers_[g.machines()[machine].layer];
        L.pending = true;
        L.duration_s = t.duration_s;
      }
    } else {
      // What is on screen fades out as it is now: freeze the current weights.
      for (std::uint16_t e = 0; e < n; ++e) stack[e].start_weight = stack[e].weight;
      if (n == stack_capacity_) {
        // Full: the lightest state goes, the others share its weight.
        std::uint16_t lightest = 0;
        for (std::uint16_t e = 1; e < n; ++e)
          if (stack[e].start_weight < stack[lightest].start_weight) lightest = e;
        const float rest = 1.0f - stack[lightest].start_weight;
        std::copy(stack + lightest + 1, stack + n, stack + lightest);
        --n;
        for (std::uint16_t e = 0; e < n; ++e)
          stack[e].start_weight = rest > 1e-6f ? stack[e].start_weight / rest : 1.0f / static_cast<float>(n);
      }
      stack[n++] = ActiveState{t.to, ti, 0.0f, 0.0f, t.duration_s, 0.0f, 0.0f};
    }
    update_weights(machine);
    // States that stopped playing: their sub-machines stop running.
    for (std::uint16_t s = g.machines()[machine].first_state; s < g.machines()[machine].first_state + g.machines()[machine].state_count;
         ++s) {
      const Graph::State& ss = g.states()[s];
      if (ss.kind != MotionKind::kMachine) continue;
      bool playing = false;
      for (std::uint16_t e = 0; e < n; ++e) playing = playing || stack[e].state == s;
      if (!playing) running_[ss.sub_machine] = 0;
    }
    break;
  }
  // Then the machines running below (a sub-machine may switch in the same advance as its parent).
  for (std::uint16_t e = 0; e < n; ++e) {
    const Graph::State& s = g.states()[stack[e].state];
    // A machine started in this advance plays its entry state first.
    if (s.kind == MotionKind::kMachine && running_[s.sub_machine] && entered_[s.sub_machine] != advance_count_)
      try_transitions(s.sub_machine);
  }
}

// ---- Advance ----

Status GraphInstance::advance(float dt_s) {
  if (!std::isfinite(dt_s) || dt_s < 0.0f)
    return make_error("dt " + std::to_string(dt_s) + " s must be finite and >= 0", "graph::GraphInstance::advance");
  const Graph& g = *graph_;
  event_count_ = 0;
  dropped_events_ = 0;
  change_count_ = 0;
  clock_ += dt_s;
  ++advance_count_;
  if (advance_count_ == 0) {  // wrapped: clear the stamps so no state looks played already
    std::fill(played_.begin(), played_.end(), 0u);
    advance_count_ = 1;
  }
  const auto layers = g.layers();
  // Per layer: weights, phases, fades, then events and what moved the root (root_motion()
  // adds it up) from what played, then transitions. The leaves gathered here are what
  // evaluate() blends, gathered again only where a transition changed them.
  moved_count_ = 0;
  root_motion_ready_ = false;
  for (std::size_t l = 0; l < layers.size(); ++l) {
    const Graph::Layer& layer = layers[l];
    compute_weights(layer.machine);
    advance_phases(layer.machine, dt_s);
    progress_fades(layer.machine, dt_s);
    gather_layer(l);
    fire_events(static_cast<std::uint16_t>(l));
    const std::size_t before = change_count_;
    try_transitions(layer.machine);
    if (change_count_ != before) {  // the state that started needs its weights and leaves
      compute_weights(layer.machine);
      gather_layer(l);
    }
  }
  // 6: triggers not consumed expire.
  for (std::size_t p = 0; p < params_.size(); ++p) {
    if (g.parameters()[p].type != ParameterType::kTrigger || params_[p] == 0.0f) continue;
    trigger_age_[p] += dt_s;
    if (trigger_age_[p] > g.options().trigger_lifetime_s) params_[p] = 0.0f;
  }
  return ok();
}

// ---- Inertialization ----

float GraphInstance::Inertia::value(float t) const {
  if (!(t < t1)) return 0.0f;
  const float t2 = t * t, t3 = t2 * t;
  return A * t3 * t2 + B * t2 * t2 + C * t3 + 0.5f * a0 * t2 + v0 * t + x0;
}

namespace {

// Bollo's quintic for an offset x0 >= 0 moving at v0: reaches 0 with zero velocity and
// acceleration at t1 <= duration, without overshoot (v0 clamped to point toward 0, t1 shortened
// so a fast start does not turn back, a0 >= 0).
void fit(float x0, float v0, float duration, float& out_v0, float& a0, float& A, float& B, float& C, float& t1) {
  out_v0 = a0 = A = B = C = t1 = 0.0f;
  if (!(x0 > 1e-7f) || !(duration > 0.0f)) return;
  v0 = std::isfinite(v0) ? std::min(v0, 0.0f) : 0.0f;
  t1 = duration;
  if (v0 < 0.0f) t1 = std::min(duration, -5.0f * x0 / v0);
  if (!(t1 > 1e-6f)) {
    t1 = 0.0f;
    return;
  }
  const float t2 = t1 * t1;
  a0 = std::max(0.0f, (-8.0f * v0 * t1 - 20.0f * x0) / t2);
  A = -(a0 * t2 + 6.0f * v0 * t1 + 12.0f * x0) / (2.0f * t2 * t2 * t1);
  B = (3.0f * a0 * t2 + 16.0f * v0 * t1 + 30.0f * x0) / (2.0f * t2 * t2);
  C = -(3.0f * a0 * t2 + 12.0f * v0 * t1 + 20.0f * x0) / (2.0f * t2 * t1);
  out_v0 = v0;
}

quat lane_q(const runtime::SoaTransform& g, std::size_t l) { return quat(g.qw[l], g.qx[l], g.qy[l], g.qz[l]); }
vec3 lane_t(const runtime::SoaTransform& g, std::size_t l) { return vec3(g.tx[l], g.ty[l], g.tz[l]); }

}  // namespace

void GraphInstance::start_inertialization(LayerState& L, std::span<const runtime::SoaTransform> target) {
  L.active = false;
  if (L.last_time < 0.0) return;  // nothing shown yet: nothing to blend from
  const bool have_velocity = L.before_last_time >= 0.0 && L.last_time > L.before_last_time;
  const float dt = have_velocity ? static_cast<float>(L.last_time - L.before_last_time) : 1.0f;
  const std::size_t n = L.joints.size();
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t gi = j / runtime::kLanes, l = j % runtime::kLanes;
    JointInertia& J = L.joints[j];
    // Rotation: the offset last * inverse(target) as an angle about a fixed axis.
    const quat qt = lane_q(target[gi], l);
    quat off = lane_q(L.last[gi], l) * glm::conjugate(qt);
    if (off.w < 0.0f) off = -off;
    const vec3 v(off.x, off.y, off.z);
    const float s = glm::length(v);
    float x0 = 2.0f * std::atan2(s, off.w);
    J.axis = s > 1e-8f ? v / s : vec3(0.0f);
    float xp = x0;
    if (have_velocity && s > 1e-8f) {
      quat o0 = lane_q(L.before_last[gi], l) * glm::conjugate(qt);
      if (o0.w < 0.0f) o0 = -o0;
      xp = 2.0f * std::atan2(glm::dot(vec3(o0.x, o0.y, o0.z), J.axis), o0.w);
    }
    Inertia& R = J.rotation;
    R.x0 = x0;
    fit(x0, have_velocity ? (x0 - xp) / dt : 0.0f, L.duration_s, R.v0, R.a0, R.A, R.B, R.C, R.t1);
    // Translation: the offset vector's length along its direction.
    const vec3 d = lane_t(L.last[gi], l) - lane_t(target[gi], l);
    const float len = glm::length(d);
    J.dir = len > 1e-8f ? d / len : vec3(0.0f);
    const float tp = have_velocity ? glm::dot(lane_t(L.before_last[gi], l) - lane_t(target[gi], l), J.dir) : len;
    Inertia& T = J.translation;
    T.x0 = len;
    fit(len, have_velocity ? (len - tp) / dt : 0.0f, L.duration_s, T.v0, T.a0, T.A, T.B, T.C, T.t1);
  }
  L.start_time = L.last_time;
  L.active = true;
}

void GraphInstance::apply_inertialization(LayerState& L, std::span<runtime::SoaTransform> pose) const {
  const float t = static_cast<float>(clock_ - L.start_time);
  const std::size_t n = L.joints.size();
  for (std::size_t j = 0; j < n; ++j) {
    const JointInertia& J = L.joints[j];
    const std::size_t gi = j / runtime::kLanes, l = j % runtime::kLanes;
    runtime::SoaTransform& g = pose[gi];
    const float angle = J.rotation.value(t);
    if (angle != 0.0f) {
      const quat q = glm::normalize(glm::angleAxis(angle, J.axis) * lane_q(g, l));
      g.qx[l] = q.x, g.qy[l] = q.y, g.qz[l] = q.z, g.qw[l] = q.w;
    }
    const float x = J.translation.value(t);
    if (x != 0.0f) {
      g.tx[l] += J.dir.x * x;
      g.ty[l] += J.dir.y * x;
      g.tz[l] += J.dir.z * x;
    }
  }
}

// ---- Evaluate ----

Status GraphInstance::evaluate(EvaluationScratch& scratch, std::span<runtime::SoaTransform> out) {
  const Graph& g = *graph_;
  const ClipSet& clips = g.clips();
  const std::size_t groups = runtime::soa_size(g.skeleton().joint_count());
  if (out.size() != groups)
    return make_error("output has " + std::to_string(out.size()) + " SoA groups, the skeleton needs " + std::to_string(groups),
                      "graph::GraphInstance::evaluate");
  if (scratch.groups_ != groups || scratch.max_leaves_ < g.max_leaves())
    return make_error("the scratch was made for another graph (groups or leaves differ)", "graph::GraphInstance::evaluate");
  const auto rest = clips.rest_soa();
  const int root = clips.root_joint();
  bool started = false;
  for (std::size_t l = 0; l < g.layers().size(); ++l) {
    const Graph::Layer& layer = g.layers()[l];
    LayerState& L = layers_[l];
    const float w = l == 0 ? 1.0f : layer_weight(layer, params_);
    if (!(w > 0.0f) && !layer.inertializes) continue;
    const Leaf* leaves = leaves_.data() + leaf_offset_[l];
    const std::size_t count = leaf_count_[l];
    for (std::size_t i = 0; i < count; ++i) {
      const Leaf& leaf = leaves[i];
      const std::span<runtime::SoaTransform> pose(scratch.poses_.data() + i * groups, groups);
      const Graph::Sample& s = g.samples()[leaf.sample];
      const double t = clip_time(leaf.sample, phase_[s.state]);
      const float at = in_clip(s, t);
      ANIMA_CHECK(clips.sample(s.clip, at, nullptr, pose));
      scratch.inputs_[i] = runtime::BlendInput{pose, leaf.weight};
      if (root >= 0) {  // the root where it was sampled, for root_motion()
        const runtime::SoaTransform& rg = pose[static_cast<std::size_t>(root) / runtime::kLanes];
        const std::size_t rl = static_cast<std::size_t>(root) % runtime::kLanes;
        Transform x;
        x.translation = vec3(rg.tx[rl], rg.ty[rl], rg.tz[rl]);
        x.rotation = quat(rg.qw[rl], rg.qx[rl], rg.qy[rl], rg.qz[rl]);
        RootCache& rc = root_cache_[leaf.sample];
        rc.end = x, rc.end_time = t, rc.end_valid = true;
      }
    }
    const bool additive = layer.mode == LayerBlend::kAdditive;
    const std::span<const runtime::SoaTransform> fill = additive ? std::span<const runtime::SoaTransform>(layer.reference) : rest;
    // The base layer blends straight into out.
    const std::span<runtime::SoaTransform> target = l == 0 ? out : std::span<runtime::SoaTransform>(scratch.layer_);
    const std::span<const runtime::BlendInput> inputs(scratch.inputs_.data(), count);
    if (count == 1 && inputs[0].weight >= 1.0f)
      std::copy(inputs[0].pose.begin(), inputs[0].pose.end(), target.begin());
    else
      ANIMA_CHECK(runtime::blend_soa_filled(inputs, fill, target));
    if (layer.inertializes) {
      if (L.pending) {
        L.pending = false;
        start_inertialization(L, target);
      }
      if (L.active) {
        if (static_cast<float>(clock_ - L.start_time) >= L.duration_s)
          L.active = false;
        else
          apply_inertialization(L, target);
      }
      if (L.last_time != clock_) {  // evaluating twice in one frame keeps the history
        L.before_last.swap(L.last);
        L.before_last_time = L.last_time;
      }
      std::copy(target.begin(), target.end(), L.last.begin());
      L.last_time = clock_;
    }
    if (l == 0) {
      started = true;
      continue;
    }
    if (!(w > 0.0f)) continue;
    if (!started) std::copy(rest.begin(), rest.end(), out.begin());
    started = true;
    if (additive) {
      ANIMA_CHECK(mixer::additive_delta_soa(target, layer.reference, scratch.delta_));
      ANIMA_CHECK(mixer::apply_additive_soa(out, scratch.delta_, w, layer.mask, out));
    } else {
      ANIMA_CHECK(mixer::blend_layer_soa(out, target, w, layer.mask, out));
    }
  }
  if (!started) std::copy(rest.begin(), rest.end(), out.begin());
  return ok();
}

}  // namespace anima::graph
