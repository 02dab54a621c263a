#pragma once
// Character files as JSON, every error placed by its JSON path and unknown keys refused (as graph
// files are: graph_json.h). Part of anima::character_json (nlohmann_json), so the Character needs
// no JSON library.
//
// A stick course (COURSE.json, what `anima demo character --input` drives the character with):
//   {"samples": [{"t": 0.0, "stick": [0.0, 0.0], "jump": false}, {"t": 1.0, "stick": [0.0, 1.0]}, ...]}
// t in seconds (>= 0, increasing); stick [x, y] in [-1, 1] (x right, y forward), linear between
// samples; jump true while held (from a sample to the next; default false).
//
// A character description (description.h; docs/CHARACTER.md has the whole schema):
//   {"name": "pab", "mesh": "skeleton.fbx", "unit_m": 0.01, "root_joint": "Bip01",
//    "animations": [{"file": "walk.fbx", "clips": [{"from": "Take 001", "as": "walk"}]}, {"file": "jog.fbx"}],
//    "graph": "pab.graph.json",
//    "locomotion": {"walk_clip": "walk", "run_clip": "jog", "stick": {"turn_rate_dps": 300}, "gait": {...}, "jump": {...}},
//    "ik": {"legs": {"left": ["hip", "knee", "ankle", "toe"], "right": [...]}, "pelvis": "...",
//           "foot_lock": {...}, "foot_placement": {...}, "look_at": {"chain": [{"joint": "head", "share": 1}], ...}},
//    "capsule": {"radius": 0.3, "height": 1.8}, "ragdoll": {"mass_kg": 70}, "face": {"mesh": "head"},
//    "lods": [{"screen_height": 0.5}, {"screen_height": 0.1, "triangle_ratio": 0.25, "update_every": 2}]}
// Files are relative to the description's folder. Ranges are checked here (errors by path:
// "locomotion.gait.run_exit"); names (joints, clips, meshes) when it is loaded.

#include <filesystem>
#include <string>
#include <string_view>

#include "anima/character/course.h"
#include "anima/character/description.h"
#include "anima/core/result.h"

namespace anima::character {

// `name` is what errors call the input (a file name). The course is validated (course.h).
Result<Course> parse_course_json(std::string_view text, const std::string& name = "course");
Result<Course> read_course_file(const std::filesystem::path& path);
std::string to_json(const Course& course);

// `base_dir`: what relative file names are relative to.
Result<CharacterDescription> parse_character_json(std::string_view text, const std::string& name = "character",
                                                  const std::filesystem::path& base_dir = {});
Result<CharacterDescription> read_character_file(const std::filesystem::path& path);

}  // namespace anima::character
