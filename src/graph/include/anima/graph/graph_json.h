#pragma once
// Graph files: an animation graph's description (graph_desc.h) and options as JSON, read with
// every error placed by its JSON path ("machines[0].transitions[2].conditions[0].op") and every
// unknown key refused (a misspelt "duraton" is an error, not a default). Writing gives the same
// JSON back (read(write(d)) == d). Part of anima::graph_json (nlohmann_json), so the runtime
// graph needs no JSON library.
//
// {
//   "parameters": [{"name": "speed", "type": "float", "default": 0}, {"name": "jump", "type": "trigger"}],
//   "machines": [{
//     "name": "base", "entry": "idle",
//     "states": [
//       {"name": "idle", "clip": "idle"},
//       {"name": "move", "blend1d": {"parameter": "speed",
//                                    "samples": [{"clip": "walk", "x": 1.4}, {"clip": "run", "x": 3.5}]}},
//       {"name": "strafe", "blend2d": {"x": "vx", "y": "vz", "samples": [{"clip": "walk", "x": 0, "y": 1.4}, ...]}},
//       {"name": "air", "machine": "air"},
//       {"name": "land", "clip": "land", "loop": false, "speed": 1.2, "speed_parameter": "rate"}
//     ],
//     "transitions": [{"from": "idle", "to": "move", "duration": 0.2, "blend": "inertialize",
//                      "when": [{"parameter": "speed", "op": ">", "value": 0.1}],
//                      "exit_phase": 0.5, "sync": true, "start_phase": 0, "interruptible": true}]
//   }],
//   "layers": [{"name": "base", "machine": "base"},
//              {"name": "upper", "machine": "wave", "mode": "override", "weight": 1,
//               "weight_parameter": "wave", "mask": "spine", "reference_clip": "idle"}],
//   "options": {"trigger_lifetime_s": 0.25, "min_event_weight": 0, "max_events_per_advance": 64,
//               "max_fading_states": 4}
// }
//
// Condition ops: ">", ">=", "<", "<=", "==", "!=" (floats; == and != also bools against 0 / 1),
// "true", "false" (bools), "triggered" (triggers; no value).

#include <filesystem>
#include <string>
#include <string_view>

#include "anima/core/result.h"
#include "anima/graph/graph.h"
#include "anima/graph/graph_desc.h"

namespace anima::graph {

struct GraphFile {
  GraphDesc desc;
  GraphOptions options;
};

// `name` is what errors call the input (a file name).
Result<GraphFile> parse_graph_json(std::string_view text, const std::string& name = "graph");
Result<GraphFile> read_graph_file(const std::filesystem::path& path);
std::string to_json(const GraphFile& graph);
Status write_graph_file(const std::filesystem::path& path, const GraphFile& graph);  // atomically

}  // namespace anima::graph
