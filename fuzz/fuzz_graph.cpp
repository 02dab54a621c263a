// libFuzzer target: graph files. Bytes -> parse_graph_json -> compile_graph against a clip set
// of the procedural humanoid's clips -> an instance run for a few frames with parameters taken
// from the input. Beyond "no crash, no sanitizer report": a parse error names the file and
// says something; a parsed graph writes back to JSON that parses to the same text; a compiled
// graph runs and evaluates to finite poses.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "anima/graph/graph_json.h"
#include "anima/graph/instance.h"
#include "anima/offline/pack_clip.h"
#include "anima/procedural/humanoid.h"

namespace {

using namespace anima;

struct Clips {
  Skeleton skeleton;
  std::vector<PackedClip> packed;
  std::vector<ClipEvent> events;
  std::unique_ptr<graph::ClipSet> set;
};

const Clips& clips() {
  static const std::unique_ptr<Clips> c = [] {
    auto c = std::make_unique<Clips>();
    c->skeleton = procedural::make_humanoid_skeleton();
    const Clip walk = procedural::make_locomotion_cycle(procedural::Gait::kWalk).value().clip;
    const Clip run = procedural::make_locomotion_cycle(procedural::Gait::kRun).value().clip;
    c->packed.push_back(offline::pack_clip(walk, c->skeleton).value());
    c->packed.push_back(offline::pack_clip(run, c->skeleton).value());
    c->events = {{0.0f, "step", ""}, {0.3f, "step", ""}};
    c->set = std::make_unique<graph::ClipSet>(graph::ClipSet::create(c->skeleton, 0).value());
    (void)c->set->add("walk", c->packed[0], c->events);
    (void)c->set->add("run", c->packed[1], c->events);
    (void)c->set->add("idle", c->packed[0]);
    return c;
  }();
  return *c;
}

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "fuzz_graph: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  auto file = graph::parse_graph_json(text, "fuzz.json");
  if (!file) {
    if (file.error().file != "fuzz.json" || file.error().what.empty()) fail("an error without its file or what");
    return 0;
  }
  const std::string out = graph::to_json(*file);
  auto again = graph::parse_graph_json(out, "again.json");
  if (!again || graph::to_json(*again) != out) fail("to_json does not read back to itself");
  auto g = graph::compile_graph(file->desc, *clips().set, file->options);
  if (!g) {
    if (g.error().what.empty()) fail("a compile error that says nothing");
    return 0;
  }
  auto instance = graph::GraphInstance::create(*g);
  auto scratch = graph::EvaluationScratch::for_graph(*g);
  std::vector<runtime::SoaTransform> pose(runtime::soa_size(clips().skeleton.joint_count()));
  for (int f = 0; f < 30; ++f) {
    for (std::size_t p = 0; p < g->parameters().size(); ++p) {
      const std::uint8_t b = data[(f * 7 + p * 13) % size];
      switch (g->parameters()[p].type) {
        case graph::ParameterType::kFloat: (void)instance.set_float(static_cast<std::uint16_t>(p), (b - 64) / 16.0f); break;
        case graph::ParameterType::kBool: (void)instance.set_bool(static_cast<std::uint16_t>(p), b & 1); break;
        case graph::ParameterType::kTrigger:
          if (b & 1) (void)instance.set_trigger(static_cast<std::uint16_t>(p));
          break;
      }
    }
    if (!instance.advance(1.0f / 30.0f)) fail("advance failed on a compiled graph");
    if (!instance.evaluate(scratch, pose)) fail("evaluate failed on a compiled graph");
    for (const auto& grp : pose)
      for (int l = 0; l < 4; ++l)
        if (!std::isfinite(grp.qw[l]) || !std::isfinite(grp.tx[l])) fail("a pose that is not finite");
    if (!std::isfinite(instance.root_motion().yaw_rad)) fail("root motion that is not finite");
  }
  return 0;
}
