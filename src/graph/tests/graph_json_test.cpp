#include <gtest/gtest.h>

#include "anima/graph/graph_json.h"
#include "graph_fixture.h"

namespace anima::graph {
namespace {

using namespace testing;

constexpr const char* kLocomotion = R"({
  "parameters": [
    {"name": "speed", "type": "float", "default": 0},
    {"name": "grounded", "type": "bool", "default": true},
    {"name": "jump", "type": "trigger"}
  ],
  "machines": [{
    "name": "base", "entry": "idle",
    "states": [
      {"name": "idle", "clip": "idle"},
      {"name": "move", "blend1d": {"parameter": "speed",
                                   "samples": [{"clip": "walk", "x": 1.4}, {"clip": "run", "x": 3.5}]}},
      {"name": "jump", "clip": "wave", "loop": false, "speed": 1.5}
    ],
    "transitions": [
      {"from": "idle", "to": "move", "duration": 0.2, "when": [{"parameter": "speed", "op": ">", "value": 0.1}]},
      {"from": "move", "to": "idle", "duration": 0.3, "exit_phase": 0.5, "blend": "inertialize",
       "when": [{"parameter": "speed", "op": "<=", "value": 0.1}]},
      {"from": "*", "to": "jump", "duration": 0.1,
       "when": [{"parameter": "jump", "op": "triggered"}, {"parameter": "grounded", "op": "true"}]},
      {"from": "jump", "to": "idle", "duration": 0.2, "exit_phase": 1}
    ]
  }],
  "layers": [{"name": "base", "machine": "base"}],
  "options": {"trigger_lifetime_s": 0.1}
})";

TEST(GraphJson, AGraphFileReadsCompilesAndRuns) {
  auto file = parse_graph_json(kLocomotion, "locomotion.json");
  ASSERT_TRUE(file) << file.error().message();
  EXPECT_EQ(file->options.trigger_lifetime_s, 0.1f);
  const GraphDesc& d = file->desc;
  ASSERT_EQ(d.machines.size(), 1u);
  EXPECT_EQ(d.machines[0].states[1].kind, MotionKind::kBlend1D);
  EXPECT_EQ(d.machines[0].states[1].samples[1].x, 3.5f);
  EXPECT_EQ(d.machines[0].states[2].loop, false);
  EXPECT_EQ(d.machines[0].transitions[1].blend, TransitionBlend::kInertialize);
  EXPECT_EQ(d.machines[0].transitions[2].conditions[0].op, Compare::kTriggered);
  EXPECT_EQ(d.parameters[1].default_value, 1.0f);
  auto g = compile_graph(d, *rig().clips, file->options);
  ASSERT_TRUE(g) << g.error().message();
  auto gi = GraphInstance::create(*g);
  ASSERT_TRUE(gi.set_float("speed", 2.0f));
  for (int f = 0; f < 20; ++f) ASSERT_TRUE(gi.advance(1.0f / 60.0f));
  EXPECT_EQ(g->states()[gi.current_state(0)].name, "move");
}

TEST(GraphJson, WritingGivesTheSameGraphBack) {
  GraphFile f;
  f.desc = locomotion_desc();
  f.desc.machines[0].transitions[0].blend = TransitionBlend::kInertialize;
  f.desc.machines[0].transitions[0].sync = true;
  f.desc.machines[0].transitions[1].exit_phase = 0.25f;
  f.desc.layers[1].mode = LayerBlend::kAdditive;
  f.desc.layers[1].reference_clip = "idle";
  f.options.max_fading_states = 3;
  const std::string text = to_json(f);
  auto back = parse_graph_json(text);
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_EQ(to_json(*back), text);
  EXPECT_EQ(back->options.max_fading_states, 3u);
  EXPECT_EQ(back->desc.layers[1].mask_joint, "spine");
  EXPECT_EQ(back->desc.machines[0].transitions[1].exit_phase, 0.25f);
  EXPECT_TRUE(back->desc.machines[0].transitions[0].sync);
}

TEST(GraphJson, ErrorsNameTheFileAndTheJsonPath) {
  auto expect = [](std::string text, const char* where, const char* what) {
    auto f = parse_graph_json(text, "g.json");
    ASSERT_FALSE(f) << text;
    EXPECT_EQ(f.error().file, "g.json");
    EXPECT_EQ(f.error().where, where) << f.error().message();
    EXPECT_NE(f.error().what.find(what), std::string::npos) << f.error().message();
  };
  auto edit = [](const char* from, const char* to) {
    std::string s = kLocomotion;
    const auto at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return s.replace(at, std::strlen(from), to);
  };
  expect(edit("\"duration\": 0.2, \"when\"", "\"duraton\": 0.2, \"when\""), "machines[0].transitions[0].duraton",
         "unknown key 'duraton'");
  expect(edit("\"op\": \">\"", "\"op\": \"=>\""), "machines[0].transitions[0].when[0].op", "unknown op '=>'");
  expect(edit("\"op\": \"triggered\"}", "\"op\": \"triggered\", \"value\": 1}"), "machines[0].transitions[2].when[0].value",
         "takes no value");
  expect(edit("{\"name\": \"idle\", \"clip\": \"idle\"}", "{\"name\": \"idle\", \"clip\": \"idle\", \"machine\": \"x\"}"),
         "machines[0].states[0]", "exactly one of");
  expect(edit("\"x\": 3.5", "\"x\": \"far\""), "machines[0].states[1].blend1d.samples[1].x", "expected a number");
  expect(edit("\"type\": \"bool\"", "\"type\": \"boolean\""), "parameters[1].type", "unknown type 'boolean'");
  expect(edit("\"layers\": [{\"name\": \"base\", \"machine\": \"base\"}]", "\"layers\": {}"), "layers", "expected an array");
  expect("[1, 2]", "(top level)", "expected an object");
  auto broken = parse_graph_json("{\"machines\": [", "g.json");
  ASSERT_FALSE(broken);
  EXPECT_NE(broken.error().what.find("not valid JSON"), std::string::npos);
  // Compile errors use the same paths.
  auto f = parse_graph_json(edit("\"clip\": \"run\"", "\"clip\": \"sprint\""), "g.json");
  ASSERT_TRUE(f);
  auto g = compile_graph(f->desc, *rig().clips);
  ASSERT_FALSE(g);
  EXPECT_EQ(g.error().where, "machines[0].states[1].blend1d.samples[1].clip");
}

}  // namespace
}  // namespace anima::graph
