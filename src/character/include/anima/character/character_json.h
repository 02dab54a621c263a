#pragma once
// Character files as JSON, every error placed by its JSON path and unknown keys refused (as graph
// files are: graph_json.h). Part of anima::character_json (nlohmann_json), so the Character needs
// no JSON library.
//
// A stick course (COURSE.json, what `anima demo character --input` drives the character with):
//   {"samples": [{"t": 0.0, "stick": [0.0, 0.0], "jump": false}, {"t": 1.0, "stick": [0.0, 1.0]}, ...]}
// t in seconds (>= 0, increasing); stick [x, y] in [-1, 1] (x right, y forward), linear between
// samples; jump true while held (from a sample to the next; default false).

#include <filesystem>
#include <string>
#include <string_view>

#include "anima/character/course.h"
#include "anima/core/result.h"

namespace anima::character {

// `name` is what errors call the input (a file name). The course is validated (course.h).
Result<Course> parse_course_json(std::string_view text, const std::string& name = "course");
Result<Course> read_course_file(const std::filesystem::path& path);
std::string to_json(const Course& course);

}  // namespace anima::character
