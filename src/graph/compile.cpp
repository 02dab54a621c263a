// compile_graph: names resolved to indices and the description checked as a whole.
#include <algorithm>
#include <cmath>
#include <string>

#include "anima/graph/graph.h"
#include "anima/mixer/pose_ops.h"

namespace anima::graph {

const char* to_string(ParameterType t) {
  switch (t) {
    case ParameterType::kFloat: return "float";
    case ParameterType::kBool: return "bool";
    case ParameterType::kTrigger: return "trigger";
  }
  return "?";
}

const char* to_string(Compare c) {
  switch (c) {
    case Compare::kGreater: return ">";
    case Compare::kGreaterEqual: return ">=";
    case Compare::kLess: return "<";
    case Compare::kLessEqual: return "<=";
    case Compare::kEqual: return "==";
    case Compare::kNotEqual: return "!=";
    case Compare::kIsTrue: return "true";
    case Compare::kIsFalse: return "false";
    case Compare::kTriggered: return "triggered";
  }
  return "?";
}

const char* to_string(TransitionBlend b) { return b == TransitionBlend::kCrossFade ? "cross-fade" : "inertialize"; }

const char* to_string(MotionKind k) {
  switch (k) {
    case MotionKind::kClip: return "clip";
    case MotionKind::kBlend1D: return "blend1d";
    case MotionKind::kBlend2D: return "blend2d";
    case MotionKind::kMachine: return "machine";
  }
  return "?";
}

const char* to_string(LayerBlend b) { return b == LayerBlend::kOverride ? "override" : "additive"; }

std::span<const float> Graph::blend_x(const State& s) const { return xs_[s.blend_space]; }
std::span<const vec2> Graph::blend_points(const State& s) const { return points_[s.blend_space]; }

std::optional<std::uint16_t> Graph::find_parameter(std::string_view name) const {
  for (std::size_t i = 0; i < parameters_.size(); ++i)
    if (parameters_[i].name == name) return static_cast<std::uint16_t>(i);
  return std::nullopt;
}

std::optional<std::uint16_t> Graph::find_machine(std::string_view name) const {
  for (std::size_t i = 0; i < machines_.size(); ++i)
    if (machines_[i].name == name) return static_cast<std::uint16_t>(i);
  return std::nullopt;
}

std::optional<std::uint16_t> Graph::find_state(std::uint16_t machine, std::string_view name) const {
  if (machine >= machines_.size()) return std::nullopt;
  const Machine& m = machines_[machine];
  for (std::uint16_t s = m.first_state; s < m.first_state + m.state_count; ++s)
    if (states_[s].name == name) return s;
  return std::nullopt;
}

std::uint32_t Graph::max_leaves() const {
  std::uint32_t n = 0;
  for (const Layer& l : layers_) n = std::max(n, l.max_leaves);
  return n;
}

namespace {

std::string at(std::string_view list, std::size_t i) { return std::string(list) + "[" + std::to_string(i) + "]"; }

bool finite(float v) { return std::isfinite(v); }

// Looks up a parameter of one of the given types for a use described by `use`.
Result<std::uint16_t> parameter_of(const Graph& g, const std::string& name, std::initializer_list<ParameterType> types,
                                   const char* use, const std::string& where) {
  const auto p = g.find_parameter(name);
  if (!p) return make_error("no parameter '" + name + "'", where);
  const ParameterType t = g.parameters()[*p].type;
  if (std::find(types.begin(), types.end(), t) == types.end())
    return make_error("parameter '" + name + "' is a " + to_string(t) + "; " + use, where);
  return *p;
}

}  // namespace

Result<Graph> compile_graph(const GraphDesc& desc, const ClipSet& clips, GraphOptions options) {
  Graph g;
  g.clips_ = &clips;
  if (!finite(options.trigger_lifetime_s) || options.trigger_lifetime_s < 0.0f)
    return make_error("trigger_lifetime_s must be finite and >= 0", "graph options");
  if (!finite(options.min_event_weight)) return make_error("min_event_weight must be finite", "graph options");
  if (options.max_events_per_advance == 0) return make_error("max_events_per_advance must be at least 1", "graph options");
  if (options.max_fading_states == 0 || options.max_fading_states > 16)
    return make_error("max_fading_states must be in [1, 16]", "graph options");
  g.options_ = options;

  // ---- Parameters ----
  for (std::size_t i = 0; i < desc.parameters.size(); ++i) {
    const ParameterDesc& p = desc.parameters[i];
    const std::string where = at("parameters", i);
    if (p.name.empty()) return make_error("a parameter needs a name", where + ".name");
    if (g.find_parameter(p.name)) return make_error("parameter '" + p.name + "' is defined twice", where + ".name");
    if (!finite(p.default_value)) return make_error("the default is not finite", where + ".default");
    if (p.type == ParameterType::kBool && p.default_value != 0.0f && p.default_value != 1.0f)
      return make_error("a bool's default is 0 or 1", where + ".default");
    if (g.parameters_.size() >= kNone) return make_error("too many parameters", where);
    g.parameters_.push_back(Graph::Parameter{p.name, p.type, p.type == ParameterType::kTrigger ? 0.0f : p.default_value});
  }

  // ---- Machines: names, and the tree layers and machine states make of them ----
  if (desc.machines.empty()) return make_error("the graph has no state machine", "machines");
  if (desc.layers.empty()) return make_error("the graph has no layer", "layers");
  auto machine_index = [&](const std::string& name) -> int {
    for (std::size_t i = 0; i < desc.machines.size(); ++i)
      if (desc.machines[i].name == name) return static_cast<int>(i);
    return -1;
  };
  std::size_t state_total = 0;
  for (std::size_t i = 0; i < desc.machines.size(); ++i) {
    const MachineDesc& m = desc.machines[i];
    const std::string where = at("machines", i);
    if (m.name.empty()) return make_error("a machine needs a name", where + ".name");
    if (machine_index(m.name) != static_cast<int>(i))
      return make_error("machine '" + m.name + "' is defined twice", where + ".name");
    if (m.states.empty()) return make_error("machine '" + m.name + "' has no state", where + ".states");
    for (std::size_t s = 0; s < m.states.size(); ++s) {
      const StateDesc& st = m.states[s];
      const std::string sw = where + "." + at("states", s);
      if (st.name.empty()) return make_error("a state needs a name", sw + ".name");
      for (std::size_t t = 0; t < s; ++t)
        if (m.states[t].name == st.name) return make_error("state '" + st.name + "' is defined twice", sw + ".name");
    }
    state_total += m.states.size();
  }
  if (state_total >= kNone || desc.machines.size() >= kNone) return make_error("too many states", "machines");

  // Which layer or state uses each machine (exactly one of them).
  struct Use {
    int layer = -1;
    int machine = -1, state = -1;  // a state of another machine (description indices)
    int count = 0;
  };
  std::vector<Use> uses(desc.machines.size());
  for (std::size_t l = 0; l < desc.layers.size(); ++l) {
    const std::string where = at("layers", l) + ".machine";
    const int m = machine_index(desc.layers[l].machine);
    if (m < 0) return make_error("no machine '" + desc.layers[l].machine + "'", where);
    if (uses[static_cast<std::size_t>(m)].count++ > 0)
      return make_error("machine '" + desc.layers[l].machine + "' is used more than once (each machine runs in one place)",
                        where);
    uses[static_cast<std::size_t>(m)].layer = static_cast<int>(l);
  }
  for (std::size_t i = 0; i < desc.machines.size(); ++i)
    for (std::size_t s = 0; s < desc.machines[i].states.size(); ++s) {
      const StateDesc& st = desc.machines[i].states[s];
      if (st.kind != MotionKind::kMachine) continue;
      const std::string where = at("machines", i) + "." + at("states", s) + ".machine";
      const int m = machine_index(st.machine);
      if (m < 0) return make_error("no machine '" + st.machine + "'", where);
      if (uses[static_cast<std::size_t>(m)].count++ > 0)
        return make_error("machine '" + st.machine + "' is used more than once (each machine runs in one place)", where);
      uses[static_cast<std::size_t>(m)].machine = static_cast<int>(i);
      uses[static_cast<std::size_t>(m)].state = static_cast<int>(s);
    }
  // Each machine's layer, following the uses up; a machine no layer reaches is unused (or
  // part of a loop of machines nesting each other).
  std::vector<int> machine_layer(desc.machines.size(), -1);
  for (std::size_t i = 0; i < desc.machines.size(); ++i) {
    int m = static_cast<int>(i);
    for (std::size_t steps = 0; steps <= desc.machines.size() && m >= 0; ++steps) {
      const Use& u = uses[static_cast<std::size_t>(m)];
      if (u.layer >= 0) {
        machine_layer[i] = u.layer;
        break;
      }
      m = u.machine;
    }
    if (machine_layer[i] < 0)
      return make_error(uses[i].count == 0 ? "machine '" + desc.machines[i].name + "' is used by no layer and no state"
                                           : "machine '" + desc.machines[i].name +
                                                 "' is nested inside itself (machines must form a tree)",
                        at("machines", i));
  }

  // ---- States ----
  std::vector<std::uint16_t> first_state(desc.machines.size());
  {
    std::uint16_t next = 0;
    for (std::size_t i = 0; i < desc.machines.size(); ++i) {
      first_state[i] = next;
      next = static_cast<std::uint16_t>(next + desc.machines[i].states.size());
    }
  }
  for (std::size_t i = 0; i < desc.machines.size(); ++i) {
    const MachineDesc& md = desc.machines[i];
    Graph::Machine m;
    m.name = md.name;
    m.first_state = first_state[i];
    m.state_count = static_cast<std::uint16_t>(md.states.size());
    m.layer = static_cast<std::uint16_t>(machine_layer[i]);
    if (uses[i].machine >= 0)
      m.parent_state = static_cast<std::uint16_t>(first_state[static_cast<std::size_t>(uses[i].machine)] + uses[i].state);
    m.entry = m.first_state;
    if (!md.entry.empty()) {
      bool found = false;
      for (std::size_t s = 0; s < md.states.size(); ++s)
        if (md.states[s].name == md.entry) m.entry = static_cast<std::uint16_t>(m.first_state + s), found = true;
      if (!found) return make_error("no state '" + md.entry + "' in machine '" + md.name + "'", at("machines", i) + ".entry");
    }
    g.machines_.push_back(std::move(m));
  }
  const char* float_use = "it must be a float";
  for (std::size_t i = 0; i < desc.machines.size(); ++i) {
    for (std::size_t s = 0; s < desc.machines[i].states.size(); ++s) {
      const StateDesc& sd = desc.machines[i].states[s];
      const std::string where = at("machines", i) + "." + at("states", s);
      Graph::State st;
      st.name = sd.name;
      st.kind = sd.kind;
      st.machine = static_cast<std::uint16_t>(i);
      st.loop = sd.loop;
      if (!finite(sd.speed)) return make_error("speed is not finite", where + ".speed");
      st.speed = sd.speed;
      if (!sd.speed_parameter.empty()) {
        ANIMA_TRY(st.speed_parameter, parameter_of(g, sd.speed_parameter, {ParameterType::kFloat}, float_use,
                                                   where + ".speed_parameter"));
      }
      auto add_sample = [&](const std::string& clip, vec2 pos, float speed, const std::string& w) -> Status {
        const auto c = clips.find(clip);
        if (!c) return make_error("no clip '" + clip + "' in the clip set", w + ".clip");
        if (!finite(speed) || !finite(pos.x) || !finite(pos.y)) return make_error("not finite", w);
        if (g.samples_.size() >= 0xFFFFFFu) return make_error("too many samples", w);
        if (g.samples_.size() > st.first_sample && clips[*c].markers.size() != st.marker_count)
          return make_error("clip '" + clip + "' has " + std::to_string(clips[*c].markers.size()) +
                                " sync markers, the state's first sample " + std::to_string(st.marker_count) +
                                " (the clips of a blend space are kept in step marker by marker)",
                            w + ".clip");
        if (g.samples_.size() == st.first_sample) st.marker_count = static_cast<std::uint16_t>(clips[*c].markers.size());
        const ClipEntry& e = clips[*c];
        g.samples_.push_back(Graph::Sample{*c, static_cast<std::uint16_t>(g.states_.size()), pos, speed, e.duration_s,
                                           e.markers[0], static_cast<std::uint16_t>(e.markers.size()), sd.loop});
        return ok();
      };
      st.first_sample = static_cast<std::uint32_t>(g.samples_.size());
      switch (sd.kind) {
        case MotionKind::kClip:
          if (sd.clip.empty()) return make_error("a clip state names its clip", where + ".clip");
          ANIMA_CHECK(add_sample(sd.clip, vec2(0.0f), 1.0f, where));
          st.sample_count = 1;
          break;
        case MotionKind::kBlend1D:
        case MotionKind::kBlend2D: {
          const bool two = sd.kind == MotionKind::kBlend2D;
          // Places as in a graph file: states[i].blend1d.samples[k], states[i].blend2d.x.
          const std::string bw = where + (two ? ".blend2d" : ".blend1d");
          if (sd.samples.size() < (two ? 3u : 1u))
            return make_error(std::string("a ") + (two ? "2D blend space needs at least 3" : "1D blend space needs at least 1") +
                                  " samples",
                              bw + ".samples");
          if (sd.samples.size() > 256) return make_error("a blend space takes at most 256 samples", bw + ".samples");
          ANIMA_TRY(st.x_parameter,
                    parameter_of(g, sd.x_parameter, {ParameterType::kFloat}, float_use, bw + (two ? ".x" : ".parameter")));
          if (two) {
            ANIMA_TRY(st.y_parameter,
                      parameter_of(g, sd.y_parameter, {ParameterType::kFloat}, float_use, bw + ".y"));
          }
          std::vector<float> xs;
          std::vector<vec2> pts;
          for (std::size_t k = 0; k < sd.samples.size(); ++k) {
            const BlendSampleDesc& b = sd.samples[k];
            const std::string sw = bw + "." + at("samples", k);
            ANIMA_CHECK(add_sample(b.clip, vec2(b.x, two ? b.y : 0.0f), b.speed, sw));
            if (!(b.speed > 0.0f)) return make_error("a sample's speed must be positive", sw + ".speed");
            xs.push_back(b.x);
            pts.push_back(vec2(b.x, two ? b.y : 0.0f));
          }
          st.sample_count = static_cast<std::uint16_t>(sd.samples.size());
          st.blend_space = static_cast<std::uint16_t>(g.points_.size());
          Triangulation tri;
          std::vector<std::uint16_t> order;
          if (two) {
            auto t = triangulate(pts);
            if (!t) return make_error(t.error().what, bw + ".samples");
            tri = std::move(t).value();
          } else {
            order = sort_1d(xs);
            for (std::size_t k = 1; k < order.size(); ++k)
              if (xs[order[k]] == xs[order[k - 1]])
                return make_error("two samples at x = " + std::to_string(xs[order[k]]), bw + ".samples");
          }
          g.xs_.push_back(std::move(xs));
          g.orders_.push_back(std::move(order));
          g.points_.push_back(std::move(pts));
          g.triangulations_.push_back(std::move(tri));
          break;
        }
        case MotionKind::kMachine: st.sub_machine = static_cast<std::uint16_t>(machine_index(sd.machine)); break;
      }
      g.states_.push_back(std::move(st));
    }
  }

  // ---- Transitions ----
  for (std::size_t i = 0; i < desc.machines.size(); ++i) {
    const MachineDesc& md = desc.machines[i];
    const Graph::Machine& m = g.machines_[i];
    std::vector<std::uint16_t> local;  // this machine's transitions (graph indices), declared order
    for (std::size_t k = 0; k < md.transitions.size(); ++k) {
      const TransitionDesc& td = md.transitions[k];
      const std::string where = at("machines", i) + "." + at("transitions", k);
      Graph::Transition t;
      if (td.from != "*") {
        const auto f = g.find_state(static_cast<std::uint16_t>(i), td.from);
        if (!f) return make_error("no state '" + td.from + "' in machine '" + md.name + "'", where + ".from");
        t.from = *f;
        if (td.to_self) return make_error("to_self is for \"*\" transitions", where + ".to_self");
      }
      const auto to = g.find_state(static_cast<std::uint16_t>(i), td.to);
      if (!to) return make_error("no state '" + td.to + "' in machine '" + md.name + "'", where + ".to");
      t.to = *to;
      if (td.to_self && td.blend == TransitionBlend::kCrossFade && td.duration_s > 0.0f)
        return make_error("a state cannot cross-fade with itself (it has one playback time): restart it with "
                          "blend \"inertialize\" or duration 0",
                          where + ".blend");
      if (t.from == t.to) return make_error("a transition from a state to itself (use from \"*\" with to_self)", where);
      if (!finite(td.duration_s) || td.duration_s < 0.0f)
        return make_error("duration must be finite and >= 0", where + ".duration");
      if (!finite(td.exit_phase) || td.exit_phase > 1.0f)
        return make_error("exit phase must be a fraction of the cycle in [0, 1] (or negative: none)", where + ".exit_phase");
      if (!finite(td.start_phase) || td.start_phase < 0.0f || td.start_phase > 1.0f)
        return make_error("start phase must be in [0, 1]", where + ".start_phase");
      t.duration_s = td.duration_s;
      t.exit_phase = td.exit_phase < 0.0f ? -1.0f : td.exit_phase;
      t.start_phase = td.start_phase;
      t.blend = td.blend;
      t.sync = td.sync;
      t.interruptible = td.interruptible;
      t.to_self = td.to_self;
      t.first_condition = static_cast<std::uint32_t>(g.conditions_.size());
      for (std::size_t c = 0; c < td.conditions.size(); ++c) {
        const ConditionDesc& cd = td.conditions[c];
        const std::string cw = where + "." + at("when", c);
        Graph::Condition cond;
        cond.op = cd.op;
        cond.value = cd.value;
        if (!finite(cd.value)) return make_error("the value is not finite", cw + ".value");
        switch (cd.op) {
          case Compare::kTriggered: {
            ANIMA_TRY(cond.parameter, parameter_of(g, cd.parameter, {ParameterType::kTrigger},
                                                   "only triggers are tested with 'triggered'", cw + ".parameter"));
            break;
          }
          case Compare::kIsTrue:
          case Compare::kIsFalse: {
            ANIMA_TRY(cond.parameter, parameter_of(g, cd.parameter, {ParameterType::kBool},
                                                   "only bools are tested true or false", cw + ".parameter"));
            break;
          }
          case Compare::kEqual:
          case Compare::kNotEqual: {
            ANIMA_TRY(cond.parameter, parameter_of(g, cd.parameter, {ParameterType::kFloat, ParameterType::kBool},
                                                   "triggers are tested with 'triggered'", cw + ".parameter"));
            break;
          }
          default: {
            ANIMA_TRY(cond.parameter, parameter_of(g, cd.parameter, {ParameterType::kFloat},
                                                   "only floats are compared with < and >", cw + ".parameter"));
            break;
          }
        }
        g.conditions_.push_back(cond);
      }
      t.condition_count = static_cast<std::uint16_t>(td.conditions.size());
      if (g.transitions_.size() >= kNone) return make_error("too many transitions", where);
      local.push_back(static_cast<std::uint16_t>(g.transitions_.size()));
      g.transitions_.push_back(t);
    }
    // The transitions tried in each state, in declared order.
    for (std::uint16_t s = m.first_state; s < m.first_state + m.state_count; ++s) {
      Graph::State& st = g.states_[s];
      st.first_outgoing = static_cast<std::uint32_t>(g.outgoing_.size());
      for (std::uint16_t ti : local) {
        const Graph::Transition& t = g.transitions_[ti];
        if (t.from == s || (t.from == kNone && (t.to != s || t.to_self))) g.outgoing_.push_back(ti);
      }
      st.outgoing_count = static_cast<std::uint16_t>(g.outgoing_.size() - st.first_outgoing);
    }
    // Reachability from the entry.
    std::vector<char> seen(m.state_count, 0);
    std::vector<std::uint16_t> stack{m.entry};
    seen[m.entry - m.first_state] = 1;
    while (!stack.empty()) {
      const std::uint16_t s = stack.back();
      stack.pop_back();
      const Graph::State& st = g.states_[s];
      for (std::uint32_t o = 0; o < st.outgoing_count; ++o) {
        const std::uint16_t to = g.transitions_[g.outgoing_[st.first_outgoing + o]].to;
        if (!seen[to - m.first_state]) seen[to - m.first_state] = 1, stack.push_back(to);
      }
    }
    for (std::uint16_t k = 0; k < m.state_count; ++k)
      if (!seen[k])
        return make_error("state '" + md.states[k].name + "' cannot be reached from the entry state '" +
                              g.states_[m.entry].name + "'",
                          at("machines", i) + "." + at("states", k));
    // Instant transitions (no duration, no exit phase, not gated by a trigger, which a firing
    // consumes) must not form a cycle: it would switch states forever.
    auto instant = [&](const Graph::Transition& t) {
      if (t.duration_s > 0.0f || t.exit_phase >= 0.0f) return false;
      for (std::uint32_t c = 0; c < t.condition_count; ++c)
        if (g.conditions_[t.first_condition + c].op == Compare::kTriggered) return false;
      return true;
    };
    std::vector<char> color(m.state_count, 0);  // 0 new, 1 on the path, 2 done
    std::vector<std::uint16_t> path;
    std::string cycle;
    auto visit = [&](auto&& self, std::uint16_t s) -> bool {
      color[s - m.first_state] = 1;
      path.push_back(s);
      const Graph::State& st = g.states_[s];
      for (std::uint32_t o = 0; o < st.outgoing_count; ++o) {
        const Graph::Transition& t = g.transitions_[g.outgoing_[st.first_outgoing + o]];
        if (!instant(t)) continue;
        const char c = color[t.to - m.first_state];
        if (c == 1) {
          auto it = std::find(path.begin(), path.end(), t.to);
          for (; it != path.end(); ++it) cycle += "'" + g.states_[*it].name + "' -> ";
          cycle += "'" + g.states_[t.to].name + "'";
          return true;
        }
        if (c == 0 && self(self, t.to)) return true;
      }
      color[s - m.first_state] = 2;
      path.pop_back();
      return false;
    };
    for (std::uint16_t s = m.first_state; s < m.first_state + m.state_count; ++s)
      if (color[s - m.first_state] == 0 && visit(visit, s))
        return make_error("instant transitions (duration 0, no exit phase) form a cycle: " + cycle,
                          at("machines", i) + ".transitions");
  }

  // ---- Layers ----
  const Skeleton& skeleton = clips.skeleton();
  const std::size_t n = skeleton.joint_count();
  for (std::size_t l = 0; l < desc.layers.size(); ++l) {
    const LayerDesc& ld = desc.layers[l];
    const std::string where = at("layers", l);
    Graph::Layer layer;
    layer.name = ld.name.empty() ? "layer " + std::to_string(l) : ld.name;
    layer.machine = static_cast<std::uint16_t>(machine_index(ld.machine));
    layer.mode = ld.mode;
    if (!finite(ld.weight) || ld.weight < 0.0f) return make_error("weight must be finite and >= 0", where + ".weight");
    layer.weight = ld.weight;
    if (l == 0 && (ld.mode != LayerBlend::kOverride || ld.weight != 1.0f || !ld.weight_parameter.empty() ||
                   !ld.mask_joint.empty()))
      return make_error("the base layer overrides with weight 1 and no mask", where);
    if (!ld.weight_parameter.empty()) {
      ANIMA_TRY(layer.weight_parameter,
                parameter_of(g, ld.weight_parameter, {ParameterType::kFloat}, float_use, where + ".weight_parameter"));
    }
    if (!ld.mask_joint.empty()) {
      auto mask = mixer::joint_subtree_mask(skeleton, ld.mask_joint);
      if (!mask) return make_error("no joint '" + ld.mask_joint + "' in the skeleton", where + ".mask");
      if (clips.root_joint() >= 0) layer.root_mask = (*mask)[static_cast<std::size_t>(clips.root_joint())];
      layer.mask = mixer::soa_mask(*mask, n);
    }
    if (ld.mode == LayerBlend::kAdditive) {
      layer.reference.assign(clips.rest_soa().begin(), clips.rest_soa().end());
      if (!ld.reference_clip.empty()) {
        const auto c = clips.find(ld.reference_clip);
        if (!c) return make_error("no clip '" + ld.reference_clip + "' in the clip set", where + ".reference_clip");
        ANIMA_CHECK(clips.sample(*c, 0.0f, nullptr, layer.reference));
      }
    } else if (!ld.reference_clip.empty()) {
      return make_error("only additive layers take a reference clip", where + ".reference_clip");
    }
    for (std::size_t i = 0; i < desc.machines.size(); ++i) {
      if (machine_layer[i] != static_cast<int>(l)) continue;
      const Graph::Machine& m = g.machines_[i];
      for (std::uint16_t s = m.first_state; s < m.first_state + m.state_count; ++s) {
        layer.max_leaves += g.states_[s].kind == MotionKind::kMachine ? 0u : g.states_[s].sample_count;
        const Graph::State& st = g.states_[s];
        for (std::uint32_t o = 0; o < st.outgoing_count; ++o)
          if (g.transitions_[g.outgoing_[st.first_outgoing + o]].blend == TransitionBlend::kInertialize)
            layer.inertializes = true;
      }
    }
    g.layers_.push_back(std::move(layer));
  }
  return g;
}

}  // namespace anima::graph
