#pragma once
// Graph: an animation graph compiled from its description (graph_desc.h) against a ClipSet.
// Immutable and shared: every GraphInstance (instance.h) running it holds only its own state.
// Names are resolved to indices here, blend spaces are sorted or triangulated, masks and
// reference poses are laid out for the SoA jobs, and the description is checked as a whole:
// compile_graph either returns a graph that runs or an Error saying what is wrong and where
// ("machines[0].states[2].clip: no clip 'walk2' in the clip set"), never half a graph.
//
// Checked: unique non-empty names; every reference (clip, parameter, state, machine, mask
// joint) resolves; parameter types fit their use (blend axes, speeds and layer weights are
// floats; bools are tested true/false; triggers are tested triggered); finite numbers in range;
// every machine used exactly once (by a layer or by one state: the machines form a tree, no
// recursion); every state reachable from its machine's entry; no cycle of instant transitions
// (duration 0, no exit phase), which would switch forever inside one update; 2D blend spaces
// with samples that span an area.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "anima/core/math.h"
#include "anima/core/result.h"
#include "anima/graph/blend_space.h"
#include "anima/graph/clip_set.h"
#include "anima/graph/graph_desc.h"
#include "anima/runtime/soa.h"

namespace anima::graph {

inline constexpr std::uint16_t kNone = 0xFFFF;

struct GraphOptions {
  // How long a trigger stays set when no transition consumes it (an input buffer).
  float trigger_lifetime_s = 0.25f;
  // Clips playing with a smaller weight fire no events.
  float min_event_weight = 0.0f;
  // Events per advance (beyond: counted in GraphInstance::dropped_events()).
  std::uint32_t max_events_per_advance = 64;
  // How many states a machine may still be fading out of at once; a new transition when all
  // are in use folds the oldest into the next (its weight moves there, unsampled).
  std::uint32_t max_fading_states = 4;
};

class Graph {
 public:
  struct Parameter {
    std::string name;
    ParameterType type = ParameterType::kFloat;
    float default_value = 0.0f;
  };
  struct Condition {
    std::uint16_t parameter = 0;
    Compare op = Compare::kGreater;
    float value = 0.0f;
  };
  struct Transition {
    std::uint16_t from = kNone;  // kNone: any state of the machine
    std::uint16_t to = 0;        // states are indexed across the whole graph
    std::uint32_t first_condition = 0;
    std::uint16_t condition_count = 0;
    bool sync = false, interruptible = true, to_self = false;
    TransitionBlend blend = TransitionBlend::kCrossFade;
    float exit_phase = -1.0f;
    float duration_s = 0.0f;
    float start_phase = 0.0f;
  };
  struct Sample {
    ClipId clip = 0;
    std::uint16_t state = 0;  // the state playing it
    vec2 at{0.0f};
    float speed = 1.0f;
    // Copied from the clip set, so that per-frame timing reads one small record.
    float duration_s = 0.0f;
    float first_marker_s = 0.0f;
    std::uint16_t marker_count = 1;
    bool loop = true;  // the state's
  };
  struct State {
    std::string name;
    MotionKind kind = MotionKind::kClip;
    std::uint16_t machine = 0;      // the machine it belongs to
    std::uint16_t sub_machine = kNone;
    std::uint32_t first_sample = 0;  // kClip: one sample; blend spaces: theirs
    std::uint16_t sample_count = 0;
    std::uint16_t x_parameter = kNone, y_parameter = kNone, speed_parameter = kNone;
    float speed = 1.0f;
    bool loop = true;
    std::uint32_t first_outgoing = 0;  // into outgoing(): the transitions tried in this state
    std::uint16_t outgoing_count = 0;
    std::uint16_t blend_space = kNone;  // into the 1D orders or 2D triangulations
    std::uint16_t marker_count = 1;     // sync markers per cycle, the same in every sample
  };
  struct Machine {
    std::string name;
    std::uint16_t first_state = 0, state_count = 0, entry = 0;  // entry: a graph-wide index
    std::uint16_t layer = 0;
    std::uint16_t parent_state = kNone;  // kNone: the machine of a layer
  };
  struct Layer {
    std::string name;
    std::uint16_t machine = 0;
    LayerBlend mode = LayerBlend::kOverride;
    float weight = 1.0f;
    std::uint16_t weight_parameter = kNone;
    std::vector<float> mask;  // per SoA lane (mixer::soa_mask), empty = every joint
    float root_mask = 1.0f;   // the mask's value at the root joint (root motion)
    std::vector<runtime::SoaTransform> reference;  // additive layers
    bool inertializes = false;  // some transition in its machines inertializes
    std::uint32_t max_leaves = 0;  // clips it may sample at once (the scratch it needs)
  };

  const ClipSet& clips() const { return *clips_; }
  const Skeleton& skeleton() const { return clips_->skeleton(); }
  const GraphOptions& options() const { return options_; }
  std::span<const Parameter> parameters() const { return parameters_; }
  std::span<const Condition> conditions() const { return conditions_; }
  std::span<const Transition> transitions() const { return transitions_; }
  std::span<const std::uint16_t> outgoing() const { return outgoing_; }
  std::span<const Sample> samples() const { return samples_; }
  std::span<const State> states() const { return states_; }
  std::span<const Machine> machines() const { return machines_; }
  std::span<const Layer> layers() const { return layers_; }
  // 1D blend spaces: sample x positions and their order (blend_weights_1d); 2D: positions and
  // the triangulation (blend_weights_2d). Indexed by State::blend_space.
  std::span<const float> blend_x(const State& s) const;
  std::span<const std::uint16_t> blend_order(const State& s) const { return orders_[s.blend_space]; }
  std::span<const vec2> blend_points(const State& s) const;
  const Triangulation& blend_triangulation(const State& s) const { return triangulations_[s.blend_space]; }

  std::optional<std::uint16_t> find_parameter(std::string_view name) const;
  std::optional<std::uint16_t> find_machine(std::string_view name) const;
  // A state by name inside a machine.
  std::optional<std::uint16_t> find_state(std::uint16_t machine, std::string_view name) const;
  std::uint32_t max_leaves() const;  // over all layers

 private:
  friend Result<Graph> compile_graph(const GraphDesc&, const ClipSet&, GraphOptions);
  const ClipSet* clips_ = nullptr;
  GraphOptions options_;
  std::vector<Parameter> parameters_;
  std::vector<Condition> conditions_;
  std::vector<Transition> transitions_;
  std::vector<std::uint16_t> outgoing_;
  std::vector<Sample> samples_;
  std::vector<State> states_;
  std::vector<Machine> machines_;
  std::vector<Layer> layers_;
  std::vector<std::vector<float>> xs_;
  std::vector<std::vector<std::uint16_t>> orders_;
  std::vector<std::vector<vec2>> points_;
  std::vector<Triangulation> triangulations_;
};

// Compiles `desc` against `clips` (borrowed: the set, its clips and skeleton must outlive the
// graph). Errors name the place in the description.
Result<Graph> compile_graph(const GraphDesc& desc, const ClipSet& clips, GraphOptions options = {});

}  // namespace anima::graph
