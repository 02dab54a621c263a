#pragma once
// GraphInstance: one character's run of a compiled Graph (graph.h): its parameters, the states
// each machine is in or fading out of, every state's playback phase, the inertialization in
// flight. The graph, its clips and skeleton are shared and read-only; the instance is small and
// owns no pose sampling buffers: evaluate() borrows an EvaluationScratch, one per thread.
//
// A frame:
//   instance.set_float(speed, stick);             // parameters: floats, bools, triggers
//   instance.advance(dt);                          // phases, events, root motion, transitions
//   instance.evaluate(scratch, local_pose_soa);   // sample, blend, layers, inertialization
//
// advance(dt), in this order:
//  1. blend-space weights from the parameters, for every state that plays (the top of each
//     running machine's stack and the states it is fading out of);
//  2. every playing state's phase moves by dt. Phase is in cycles from the first sync marker:
//     a looping state's clips stay in step marker by marker; the rate is
//     speed * sum(w_i s_i) / sum(w_i L_i) over the blend space's samples (w weight, s the
//     sample's speed, L the clip-time length of the current marker segment, times the marker
//     count), so a 50/50 walk/run blend takes a stride length between the two. One-shot states
//     run from phase 0 to 1 and hold;
//  3. events and root motion of what played (clips with weight > 0 and >= min_event_weight;
//     in a blend space, only the sample with the largest weight fires, so one step sounds
//     once); root motion is the weighted blend of each playing clip's root motion, layers
//     combined as the mixer's (override by weight * the mask at the root, additive added);
//  4. cross-fades progress; a fade that completes drops the states beneath it;
//  5. per running machine, top-down, at most one transition: the first of the current state's
//     outgoing transitions (declared order) whose conditions hold and whose exit phase, if it
//     has one, the state passed during this advance (once per cycle; one-shot states: once at
//     least that far). Not while a non-interruptible transition into the state still blends.
//     The target starts at its start phase, or at the source's phase within its cycle (sync);
//     a state still fading out keeps its phase when it comes back; a sub-machine starts at its
//     entry state. Cross-fades stack: interrupting one freezes the weights of what is on
//     screen and fades that mix out (a full stack, GraphOptions::max_fading_states, first
//     drops its lightest state and renormalizes the others); inertialization empties the
//     stack and leaves the difference to evaluate();
//  6. triggers a firing transition tested are consumed; the others expire after
//     GraphOptions::trigger_lifetime_s.
//
// evaluate(): per layer, every playing clip is sampled once (a clip in two fading states is
// sampled once per state) and blended by its weight in one weighted average; an inertializing
// layer adds, per joint, the offset between its last output and the new pose (rotation as an
// axis-angle, translation as a vector, each along a fixed direction), decaying to zero along
// Bollo's quintic, fitted to the offset and its velocity (from the last two outputs) so that it
// takes no longer than the transition's duration; scale is not inertialized. Layers then
// combine as the mixer's: override layers blend by weight * mask, additive layers add their
// difference from the reference pose.
//
// No per-frame call allocates: every buffer is sized by create() and the scratch.

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "anima/compress/compressed_clip.h"
#include "anima/core/result.h"
#include "anima/graph/graph.h"
#include "anima/mixer/playback.h"
#include "anima/runtime/pose.h"
#include "anima/runtime/soa.h"

namespace anima::graph {

// What evaluate() samples into: caller-owned, one per thread, reusable across instances of any
// graph with the same skeleton size and no more leaves.
class EvaluationScratch {
 public:
  static EvaluationScratch for_graph(const Graph& graph);
  std::size_t groups() const { return groups_; }
  std::uint32_t max_leaves() const { return max_leaves_; }

 private:
  friend class GraphInstance;
  std::size_t groups_ = 0;
  std::uint32_t max_leaves_ = 0;
  std::vector<runtime::SoaTransform> poses_;  // max_leaves x groups
  std::vector<runtime::SoaTransform> layer_, delta_;
  std::vector<runtime::BlendInput> inputs_;
};

// A clip event that fired during advance().
struct GraphEvent {
  std::uint16_t layer = 0, state = 0;
  ClipId clip = 0;
  std::uint32_t event_index = 0;     // into the clip's events
  const ClipEvent* event = nullptr;  // points into the clip set's events
  float weight = 0.0f;               // the clip's weight when it fired
  bool backwards = false;
};

// A transition that fired during advance().
struct StateChange {
  std::uint16_t machine = 0, from = 0, to = 0, transition = 0;
};

// One state a machine is playing: the current one is the last, fading in by `fade` (how far
// the transition into it has come, 1 = done); the ones before it fade out, keeping the shares
// of the rest they had when that transition started (start_weight, summing to 1), so an
// interrupted cross-fade blends on from what was on screen. `weight` is the entry's weight now.
struct ActiveState {
  std::uint16_t state = 0;
  std::uint16_t transition = kNone;  // the transition that brought it (kNone: entered at start)
  float fade = 1.0f;
  float elapsed_s = 0.0f, duration_s = 0.0f;
  float start_weight = 1.0f;
  float weight = 1.0f;
};

class GraphInstance {
 public:
  // Every machine at its entry state (nested machines too), phases at 0, parameters at their
  // defaults.
  static GraphInstance create(const Graph& graph);

  const Graph& graph() const { return *graph_; }

  // Parameters, by index (Graph::find_parameter). Errors: out of range, wrong type, not finite.
  Status set_float(std::uint16_t parameter, float value);
  Status set_bool(std::uint16_t parameter, bool value);
  Status set_trigger(std::uint16_t parameter);  // stays set until consumed or expired
  Status reset_trigger(std::uint16_t parameter);
  float value(std::uint16_t parameter) const;  // triggers: 1 while set
  // By name, for tools and tests (a linear search; games keep the index).
  Status set_float(std::string_view name, float value);
  Status set_bool(std::string_view name, bool value);
  Status set_trigger(std::string_view name);

  // Advances by dt >= 0 (finite). Errors leave the instance as it was.
  Status advance(float dt_s);
  // The local pose (SoA, the skeleton's group count) of what advance() left. The scratch must
  // be for this graph (or one at least as big).
  Status evaluate(EvaluationScratch& scratch, std::span<runtime::SoaTransform> out);

  // What the last advance() did.
  std::span<const GraphEvent> events() const { return {events_.data(), event_count_}; }
  std::size_t dropped_events() const { return dropped_events_; }
  std::span<const StateChange> state_changes() const { return {changes_.data(), change_count_}; }
  // The root's horizontal motion and yaw over the last advance (mixer::RootMotion). Computed
  // when first asked: after evaluate() it reads the root where evaluate() sampled it (so the
  // root is not sampled twice), else it samples the root joint alone. No allocation.
  const mixer::RootMotion& root_motion();

  // Inspection (viewer, tests).
  std::uint16_t current_state(std::uint16_t machine) const;
  std::span<const ActiveState> active_states(std::uint16_t machine) const;
  bool machine_running(std::uint16_t machine) const;
  double phase(std::uint16_t state) const { return phase_[state]; }  // cycles (unwrapped)
  // Clip time (seconds inside the clip) the sample plays at, and its weight in the state.
  float sample_time(std::uint32_t sample) const;
  float sample_weight(std::uint32_t sample) const { return sample_weight_[sample]; }
  bool inertializing(std::uint16_t layer) const;
  double time_s() const { return clock_; }

 private:
  struct Inertia {  // one channel of one joint: x(t) = offset magnitude along a fixed direction
    float x0 = 0.0f, v0 = 0.0f, a0 = 0.0f, A = 0.0f, B = 0.0f, C = 0.0f, t1 = 0.0f;
    float value(float t) const;
  };
  struct JointInertia {
    vec3 axis{0.0f}, dir{0.0f};
    Inertia rotation, translation;
  };
  struct LayerState {
    // Inertialization: the last two outputs and when they were made (instance clock).
    std::vector<runtime::SoaTransform> last, before_last;
    double last_time = -1.0, before_last_time = -1.0;
    bool pending = false;  // a transition asked for it; offsets are taken at the next evaluate
    bool active = false;
    float duration_s = 0.0f;
    double start_time = 0.0;  // the time of the output the offsets start from
    std::vector<JointInertia> joints;
  };
  struct Leaf {
    std::uint32_t sample = 0;
    float weight = 0.0f;
  };
  // The root of one sample where its last advance started and ended (evaluate() fills the end
  // from its samples, root_motion() what is still missing).
  struct RootCache {
    double start_time = 0.0, end_time = 0.0;
    Transform start, end;
    bool start_valid = false, end_valid = false;
  };
  struct Moved {  // a clip that played during the last advance, for root motion
    std::uint32_t sample = 0;
    std::uint16_t layer = 0;
    float weight = 0.0f;
    double t0 = 0.0, t1 = 0.0;
  };

  GraphInstance() = default;
  std::uint16_t parameter_index(std::string_view name) const;
  void enter(std::uint16_t state, double phase);
  void reset_machine(std::uint16_t machine);
  void compute_weights(std::uint16_t machine);
  void advance_phases(std::uint16_t machine, float dt);
  double phase_rate(const Graph::State& st, double phase) const;
  double clip_time(std::uint32_t sample, double phase) const;  // unwrapped seconds
  // Leaves of a layer's machine tree with their weights (merged by sample), into leaves_.
  std::size_t gather_leaves(std::uint16_t machine, float weight, Leaf* out, std::size_t count, std::size_t capacity) const;
  void gather_layer(std::size_t layer);  // into leaves_ at the layer's offset
  void fire_events(std::uint16_t layer);
  void progress_fades(std::uint16_t machine, float dt);
  void update_weights(std::uint16_t machine);
  bool exit_passed(std::uint16_t state, float exit_phase) const;
  bool conditions_hold(const Graph::Transition& t) const;
  void try_transitions(std::uint16_t machine);
  double source_phase(std::uint16_t state) const;
  void start_inertialization(LayerState& L, std::span<const runtime::SoaTransform> target);
  void apply_inertialization(LayerState& L, std::span<runtime::SoaTransform> pose) const;

  const Graph* graph_ = nullptr;
  double clock_ = 0.0;
  std::vector<float> params_, trigger_age_;
  std::vector<double> phase_, prev_phase_;
  std::vector<std::uint32_t> played_;  // advance counter when each state last played
  std::uint32_t advance_count_ = 0;
  std::vector<float> sample_weight_;  // per sample: its weight inside its state
  std::vector<std::uint16_t> blend_hint_;  // per state: where its 2D blend space last found its point
  std::vector<RootCache> root_cache_;  // per sample
  std::uint32_t stack_capacity_ = 0;
  std::vector<ActiveState> stacks_;  // per machine, stack_capacity_ entries
  std::vector<std::uint16_t> stack_size_;
  std::vector<char> running_;
  std::vector<std::uint32_t> entered_;  // advance counter when each machine was (re)started
  std::vector<LayerState> layers_;
  std::vector<Leaf> leaves_;  // what each layer plays now: from leaf_offset_[l], leaf_count_[l] of them
  std::vector<std::uint32_t> leaf_offset_, leaf_count_;
  std::vector<GraphEvent> events_;
  std::size_t event_count_ = 0, dropped_events_ = 0;
  std::vector<StateChange> changes_;
  std::size_t change_count_ = 0;
  std::vector<Moved> moved_;
  std::size_t moved_count_ = 0;
  bool root_motion_ready_ = true;
  mixer::RootMotion root_motion_;
};

}  // namespace anima::graph
