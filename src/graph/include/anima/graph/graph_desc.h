#pragma once
// The description of an animation graph: plain data, what a graph file (graph_json.h) is read
// into and what compile_graph() (graph.h) turns into the immutable Graph that instances run.
// Names refer to each other (states, machines, parameters, clips); compile_graph resolves them
// and reports what does not resolve with its place, e.g. "machines[0].states[2].clip".
//
// Model
//  - Parameters: named floats, bools and triggers the game sets each frame (stick speed,
//    grounded, jump). A trigger stays set until a transition that tests it fires, or for
//    GraphOptions::trigger_lifetime_s (an input buffer: a jump pressed a little early still
//    counts).
//  - Layers run one state machine each, bottom to top, and combine as the mixer's layers do:
//    override layers blend over what is below by weight * mask, additive layers add their
//    difference from a reference pose.
//  - A state machine is in one state at a time (plus the states it is still fading out of). A
//    state plays a clip, a 1D or 2D blend space (sample clips placed at parameter values; their
//    cycles are kept in phase), or another state machine (nested; entered at its entry state).
//  - Transitions leave a state (or any state: from = "*") when all their conditions hold and,
//    with an exit phase, once the state's playback passes that fraction of its cycle. They blend
//    by cross-fade (both poses sampled while the weight moves) or by inertialization (the new
//    state plays at once; the difference from the old pose decays to zero along a quintic,
//    Bollo, GDC 2018, so nothing more is sampled).

#include <string>
#include <vector>

namespace anima::graph {

enum class ParameterType : unsigned char { kFloat, kBool, kTrigger };
const char* to_string(ParameterType t);

struct ParameterDesc {
  std::string name;
  ParameterType type = ParameterType::kFloat;
  float default_value = 0.0f;  // bools: 0 or 1; triggers start unset
};

// What a condition tests. Floats compare with a value; bools are tested with kIsTrue / kIsFalse
// (or kEqual / kNotEqual against 0 or 1); triggers with kTriggered.
enum class Compare : unsigned char {
  kGreater,
  kGreaterEqual,
  kLess,
  kLessEqual,
  kEqual,
  kNotEqual,
  kIsTrue,
  kIsFalse,
  kTriggered
};
const char* to_string(Compare c);

struct ConditionDesc {
  std::string parameter;
  Compare op = Compare::kGreater;
  float value = 0.0f;
};

enum class TransitionBlend : unsigned char { kCrossFade, kInertialize };
const char* to_string(TransitionBlend b);

struct TransitionDesc {
  std::string from;  // a state of the machine, or "*": any state (but `to`, unless to_self)
  std::string to;
  std::vector<ConditionDesc> conditions;  // all must hold; none = only the exit phase decides
  // >= 0: the transition waits until the state's playback passes this fraction of its cycle
  // ([0, 1]; a looping state passes it once per cycle, a one-shot state once it is that far).
  float exit_phase = -1.0f;
  float duration_s = 0.2f;  // 0 = an instant switch
  TransitionBlend blend = TransitionBlend::kCrossFade;
  // The target starts at the source's phase (a run picking up the walk's stride) instead of
  // start_phase (fraction of its cycle).
  bool sync = false;
  float start_phase = 0.0f;
  bool interruptible = true;  // transitions out of the target may cut in while it blends
  bool to_self = false;       // "*" transitions: also from `to` itself (restarts it)
};

// A sample of a blend space: a clip placed at (x, y) in parameter space.
struct BlendSampleDesc {
  std::string clip;
  float x = 0.0f, y = 0.0f;
  float speed = 1.0f;  // this clip's own playback speed (it sets the shared cycle rate)
};

enum class MotionKind : unsigned char { kClip, kBlend1D, kBlend2D, kMachine };
const char* to_string(MotionKind k);

struct StateDesc {
  std::string name;
  MotionKind kind = MotionKind::kClip;
  std::string clip;                      // kClip
  std::vector<BlendSampleDesc> samples;  // kBlend1D (x), kBlend2D (x, y)
  std::string x_parameter, y_parameter;  // the blend space's axes (float parameters)
  std::string machine;                   // kMachine: the nested machine
  float speed = 1.0f;
  std::string speed_parameter;  // a float parameter multiplying speed ("" = none)
  bool loop = true;             // false: plays once and holds the last frame
};

struct MachineDesc {
  std::string name;
  std::string entry;  // "" = the first state
  std::vector<StateDesc> states;
  std::vector<TransitionDesc> transitions;  // tried in this order; the first that holds fires
};

enum class LayerBlend : unsigned char { kOverride, kAdditive };
const char* to_string(LayerBlend b);

struct LayerDesc {
  std::string name;
  std::string machine;
  LayerBlend mode = LayerBlend::kOverride;
  float weight = 1.0f;
  std::string weight_parameter;  // a float parameter multiplying weight ("" = none)
  std::string mask_joint;        // "" = every joint; else that joint and its descendants
  std::string reference_clip;    // additive: the reference pose is this clip's first frame
                                 // ("" = the rest pose)
};

struct GraphDesc {
  std::vector<ParameterDesc> parameters;
  std::vector<MachineDesc> machines;
  std::vector<LayerDesc> layers;  // the first is the base layer (override, weight 1, no mask)
};

}  // namespace anima::graph
