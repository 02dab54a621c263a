// Graph files: JSON <-> GraphDesc, errors by JSON path.
#include "anima/graph/graph_json.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <initializer_list>

#include "anima/core/file.h"
#include "anima/graph/detail/json_reader.h"

namespace anima::graph {

namespace {

using json = nlohmann::json;
using json_detail::Node;
using json_detail::Reader;

bool read_condition(Reader& r, const Node& n, ConditionDesc& c) {
  if (!r.object(n, {"parameter", "op", "value"}) || !r.string(n, "parameter", c.parameter, true)) return false;
  std::string op;
  if (!r.string(n, "op", op, true)) return false;
  static const std::pair<const char*, Compare> ops[] = {
      {">", Compare::kGreater},   {">=", Compare::kGreaterEqual}, {"<", Compare::kLess},
      {"<=", Compare::kLessEqual}, {"==", Compare::kEqual},        {"!=", Compare::kNotEqual},
      {"true", Compare::kIsTrue}, {"false", Compare::kIsFalse},   {"triggered", Compare::kTriggered}};
  bool found = false;
  for (const auto& [name, value] : ops)
    if (op == name) c.op = value, found = true;
  if (!found) return r.fail(n.at("op"), "unknown op '" + op + "' (>, >=, <, <=, ==, !=, true, false, triggered)");
  const bool needs_value = c.op != Compare::kIsTrue && c.op != Compare::kIsFalse && c.op != Compare::kTriggered;
  if (needs_value && !n.has("value")) return r.fail(n, "op '" + op + "' compares with a \"value\"");
  if (!needs_value && n.has("value")) return r.fail(n.at("value"), "op '" + op + "' takes no value");
  return r.number(n, "value", c.value);
}

bool read_samples(Reader& r, const Node& n, bool two, StateDesc& s) {
  if (!n.has("samples")) return r.fail(n, "missing \"samples\"");
  const Node list = n.at("samples");
  if (!r.array(list)) return false;
  for (std::size_t i = 0; i < list.j.size(); ++i) {
    const Node sn = list.at(i);
    BlendSampleDesc b;
    if (two ? !r.object(sn, {"clip", "x", "y", "speed"}) : !r.object(sn, {"clip", "x", "speed"})) return false;
    if (!r.string(sn, "clip", b.clip, true)) return false;
    if (!sn.has("x")) return r.fail(sn, "missing \"x\"");
    if (two && !sn.has("y")) return r.fail(sn, "missing \"y\"");
    if (!r.number(sn, "x", b.x) || !r.number(sn, "y", b.y) || !r.number(sn, "speed", b.speed)) return false;
    s.samples.push_back(std::move(b));
  }
  return true;
}

bool read_state(Reader& r, const Node& n, StateDesc& s) {
  if (!r.object(n, {"name", "clip", "blend1d", "blend2d", "machine", "speed", "speed_parameter", "loop"})) return false;
  if (!r.string(n, "name", s.name, true)) return false;
  const int kinds = n.has("clip") + n.has("blend1d") + n.has("blend2d") + n.has("machine");
  if (kinds != 1) return r.fail(n, "a state has exactly one of \"clip\", \"blend1d\", \"blend2d\", \"machine\"");
  if (n.has("clip")) {
    s.kind = MotionKind::kClip;
    if (!r.string(n, "clip", s.clip, true)) return false;
  } else if (n.has("machine")) {
    s.kind = MotionKind::kMachine;
    if (!r.string(n, "machine", s.machine, true)) return false;
  } else if (n.has("blend1d")) {
    s.kind = MotionKind::kBlend1D;
    const Node b = n.at("blend1d");
    if (!r.object(b, {"parameter", "samples"}) || !r.string(b, "parameter", s.x_parameter, true)) return false;
    if (!read_samples(r, b, false, s)) return false;
  } else {
    s.kind = MotionKind::kBlend2D;
    const Node b = n.at("blend2d");
    if (!r.object(b, {"x", "y", "samples"}) || !r.string(b, "x", s.x_parameter, true) || !r.string(b, "y", s.y_parameter, true))
      return false;
    if (!read_samples(r, b, true, s)) return false;
  }
  return r.number(n, "speed", s.speed) && r.string(n, "speed_parameter", s.speed_parameter, false) &&
         r.boolean(n, "loop", s.loop);
}

bool read_transition(Reader& r, const Node& n, TransitionDesc& t) {
  if (!r.object(n, {"from", "to", "when", "exit_phase", "duration", "blend", "sync", "start_phase", "interruptible", "to_self"}))
    return false;
  if (!r.string(n, "from", t.from, true) || !r.string(n, "to", t.to, true)) return false;
  if (n.has("when")) {
    const Node w = n.at("when");
    if (!r.array(w)) return false;
    for (std::size_t i = 0; i < w.j.size(); ++i) {
      ConditionDesc c;
      if (!read_condition(r, w.at(i), c)) return false;
      t.conditions.push_back(std::move(c));
    }
  }
  std::string blend;
  if (!r.string(n, "blend", blend, false)) return false;
  if (blend == "inertialize")
    t.blend = TransitionBlend::kInertialize;
  else if (!blend.empty() && blend != "cross-fade")
    return r.fail(n.at("blend"), "unknown blend '" + blend + "' (cross-fade, inertialize)");
  return r.number(n, "exit_phase", t.exit_phase) && r.number(n, "duration", t.duration_s) && r.boolean(n, "sync", t.sync) &&
         r.number(n, "start_phase", t.start_phase) && r.boolean(n, "interruptible", t.interruptible) &&
         r.boolean(n, "to_self", t.to_self);
}

bool read_graph(Reader& r, const Node& top, GraphFile& out) {
  if (!r.object(top, {"parameters", "machines", "layers", "options"})) return false;
  if (top.has("parameters")) {
    const Node list = top.at("parameters");
    if (!r.array(list)) return false;
    for (std::size_t i = 0; i < list.j.size(); ++i) {
      const Node n = list.at(i);
      ParameterDesc p;
      std::string type = "float";
      if (!r.object(n, {"name", "type", "default"}) || !r.string(n, "name", p.name, true) || !r.string(n, "type", type, false))
        return false;
      if (type == "float")
        p.type = ParameterType::kFloat;
      else if (type == "bool")
        p.type = ParameterType::kBool;
      else if (type == "trigger")
        p.type = ParameterType::kTrigger;
      else
        return r.fail(n.at("type"), "unknown type '" + type + "' (float, bool, trigger)");
      if (p.type == ParameterType::kBool && n.has("default")) {
        bool b = false;
        if (!r.boolean(n, "default", b)) return false;
        p.default_value = b ? 1.0f : 0.0f;
      } else if (p.type == ParameterType::kTrigger && n.has("default")) {
        return r.fail(n.at("default"), "triggers start unset (no default)");
      } else if (!r.number(n, "default", p.default_value)) {
        return false;
      }
      out.desc.parameters.push_back(std::move(p));
    }
  }
  if (!top.has("machines")) return r.fail(top, "missing \"machines\"");
  const Node machines = top.at("machines");
  if (!r.array(machines)) return false;
  for (std::size_t i = 0; i < machines.j.size(); ++i) {
    const Node n = machines.at(i);
    MachineDesc m;
    if (!r.object(n, {"name", "entry", "states", "transitions"}) || !r.string(n, "name", m.name, true) ||
        !r.string(n, "entry", m.entry, false))
      return false;
    if (!n.has("states")) return r.fail(n, "missing \"states\"");
    const Node states = n.at("states");
    if (!r.array(states)) return false;
    for (std::size_t s = 0; s < states.j.size(); ++s) {
      StateDesc st;
      if (!read_state(r, states.at(s), st)) return false;
      m.states.push_back(std::move(st));
    }
    if (n.has("transitions")) {
      const Node ts = n.at("transitions");
      if (!r.array(ts)) return false;
      for (std::size_t t = 0; t < ts.j.size(); ++t) {
        TransitionDesc td;
        if (!read_transition(r, ts.at(t), td)) return false;
        m.transitions.push_back(std::move(td));
      }
    }
    out.desc.machines.push_back(std::move(m));
  }
  if (!top.has("layers")) return r.fail(top, "missing \"layers\"");
  const Node layers = top.at("layers");
  if (!r.array(layers)) return false;
  for (std::size_t i = 0; i < layers.j.size(); ++i) {
    const Node n = layers.at(i);
    LayerDesc l;
    std::string mode;
    if (!r.object(n, {"name", "machine", "mode", "weight", "weight_parameter", "mask", "reference_clip"}) ||
        !r.string(n, "name", l.name, false) || !r.string(n, "machine", l.machine, true) || !r.string(n, "mode", mode, false) ||
        !r.number(n, "weight", l.weight) || !r.string(n, "weight_parameter", l.weight_parameter, false) ||
        !r.string(n, "mask", l.mask_joint, false) || !r.string(n, "reference_clip", l.reference_clip, false))
      return false;
    if (mode == "additive")
      l.mode = LayerBlend::kAdditive;
    else if (!mode.empty() && mode != "override")
      return r.fail(n.at("mode"), "unknown mode '" + mode + "' (override, additive)");
    out.desc.layers.push_back(std::move(l));
  }
  if (top.has("options")) {
    const Node o = top.at("options");
    GraphOptions& g = out.options;
    if (!r.object(o, {"trigger_lifetime_s", "min_event_weight", "max_events_per_advance", "max_fading_states"}) ||
        !r.number(o, "trigger_lifetime_s", g.trigger_lifetime_s) || !r.number(o, "min_event_weight", g.min_event_weight) ||
        !r.count(o, "max_events_per_advance", g.max_events_per_advance) || !r.count(o, "max_fading_states", g.max_fading_states))
      return false;
  }
  return true;
}

const char* op_name(Compare c) { return to_string(c); }

}  // namespace

Result<GraphFile> parse_graph_json(std::string_view text, const std::string& name) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) return make_error("not valid JSON", "", name);
  Reader r{name, {}, false};
  GraphFile out;
  if (!read_graph(r, Node{j, ""}, out)) return r.error;
  return out;
}

Result<GraphFile> read_graph_file(const std::filesystem::path& path) {
  ANIMA_TRY(const auto bytes, read_file(path));
  return parse_graph_json(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()), path.string());
}

std::string to_json(const GraphFile& file) {
  const GraphDesc& d = file.desc;
  json top = json::object();
  json params = json::array();
  for (const ParameterDesc& p : d.parameters) {
    json o = {{"name", p.name}, {"type", to_string(p.type)}};
    if (p.type == ParameterType::kFloat) o["default"] = p.default_value;
    if (p.type == ParameterType::kBool) o["default"] = p.default_value != 0.0f;
    params.push_back(std::move(o));
  }
  top["parameters"] = std::move(params);
  json machines = json::array();
  for (const MachineDesc& m : d.machines) {
    json states = json::array();
    for (const StateDesc& s : m.states) {
      json o = {{"name", s.name}};
      auto samples = [&](bool two) {
        json list = json::array();
        for (const BlendSampleDesc& b : s.samples) {
          json so = {{"clip", b.clip}, {"x", b.x}};
          if (two) so["y"] = b.y;
          if (b.speed != 1.0f) so["speed"] = b.speed;
          list.push_back(std::move(so));
        }
        return list;
      };
      switch (s.kind) {
        case MotionKind::kClip: o["clip"] = s.clip; break;
        case MotionKind::kMachine: o["machine"] = s.machine; break;
        case MotionKind::kBlend1D: o["blend1d"] = {{"parameter", s.x_parameter}, {"samples", samples(false)}}; break;
        case MotionKind::kBlend2D: o["blend2d"] = {{"x", s.x_parameter}, {"y", s.y_parameter}, {"samples", samples(true)}}; break;
      }
      if (s.speed != 1.0f) o["speed"] = s.speed;
      if (!s.speed_parameter.empty()) o["speed_parameter"] = s.speed_parameter;
      if (!s.loop) o["loop"] = false;
      states.push_back(std::move(o));
    }
    json transitions = json::array();
    for (const TransitionDesc& t : m.transitions) {
      json o = {{"from", t.from}, {"to", t.to}, {"duration", t.duration_s}};
      if (!t.conditions.empty()) {
        json when = json::array();
        for (const ConditionDesc& c : t.conditions) {
          json co = {{"parameter", c.parameter}, {"op", op_name(c.op)}};
          if (c.op != Compare::kIsTrue && c.op != Compare::kIsFalse && c.op != Compare::kTriggered) co["value"] = c.value;
          when.push_back(std::move(co));
        }
        o["when"] = std::move(when);
      }
      if (t.exit_phase >= 0.0f) o["exit_phase"] = t.exit_phase;
      if (t.blend != TransitionBlend::kCrossFade) o["blend"] = to_string(t.blend);
      if (t.sync) o["sync"] = true;
      if (t.start_phase != 0.0f) o["start_phase"] = t.start_phase;
      if (!t.interruptible) o["interruptible"] = false;
      if (t.to_self) o["to_self"] = true;
      transitions.push_back(std::move(o));
    }
    json mo = {{"name", m.name}};
    if (!m.entry.empty()) mo["entry"] = m.entry;
    mo["states"] = std::move(states);
    mo["transitions"] = std::move(transitions);
    machines.push_back(std::move(mo));
  }
  top["machines"] = std::move(machines);
  json layers = json::array();
  for (const LayerDesc& l : d.layers) {
    json o = {{"machine", l.machine}};
    if (!l.name.empty()) o["name"] = l.name;
    if (l.mode != LayerBlend::kOverride) o["mode"] = to_string(l.mode);
    if (l.weight != 1.0f) o["weight"] = l.weight;
    if (!l.weight_parameter.empty()) o["weight_parameter"] = l.weight_parameter;
    if (!l.mask_joint.empty()) o["mask"] = l.mask_joint;
    if (!l.reference_clip.empty()) o["reference_clip"] = l.reference_clip;
    layers.push_back(std::move(o));
  }
  top["layers"] = std::move(layers);
  const GraphOptions defaults;
  const GraphOptions& g = file.options;
  json options = json::object();
  if (g.trigger_lifetime_s != defaults.trigger_lifetime_s) options["trigger_lifetime_s"] = g.trigger_lifetime_s;
  if (g.min_event_weight != defaults.min_event_weight) options["min_event_weight"] = g.min_event_weight;
  if (g.max_events_per_advance != defaults.max_events_per_advance) options["max_events_per_advance"] = g.max_events_per_advance;
  if (g.max_fading_states != defaults.max_fading_states) options["max_fading_states"] = g.max_fading_states;
  if (!options.empty()) top["options"] = std::move(options);
  return top.dump(2) + "\n";
}

Status write_graph_file(const std::filesystem::path& path, const GraphFile& graph) {
  const std::string text = to_json(graph);
  return write_file_atomic(path, std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

}  // namespace anima::graph
