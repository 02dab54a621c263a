#pragma once
// Each verb of the anima tool lives in its own verb_<name>.cpp and registers itself here.
// A verb's callback returns the process exit code: 0 on success, 1 on bad input or failure
// (after printing "anima: FILE: WHERE: WHAT" on stderr), 2 on bad usage (CLI11 handles that).

#include <CLI/CLI.hpp>

namespace anima::tool {

// Registers a verb: `run` is invoked after parsing when the subcommand was given, and its return
// value becomes the exit code.
void add_verb(CLI::App& app, CLI::App* verb, std::function<int()> run);

void add_info_verb(CLI::App& app);
void add_pose_verb(CLI::App& app);
void add_convert_verb(CLI::App& app);
void add_render_verb(CLI::App& app);
void add_demo_verb(CLI::App& app);

}  // namespace anima::tool
