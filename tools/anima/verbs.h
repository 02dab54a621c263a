#pragma once
// Each verb of the anima tool lives in its own verb_<name>.cpp and registers itself here.
// A verb's callback returns the process exit code: 0 on success, 1 on bad input or failure
// (after printing "anima: FILE: WHERE: WHAT" on stderr), 2 on bad usage (CLI11 handles that).

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "anima/core/result.h"
#include "anima/importers/importers.h"
#include "anima/format/anima_file.h"
#include "anima/skin/asset.h"

namespace anima::tool {

// Registers a verb: `run` is invoked after parsing when the subcommand was given, and its return
// value becomes the exit code.
void add_verb(CLI::App& app, CLI::App* verb, std::function<int()> run);

// Prints "anima: FILE: WHERE: WHAT" on stderr and returns 1 (the failure exit code).
int report_error(const Error& error);

// Loads any supported file with importers::load, printing each repair as "anima: FILE: repaired: ..."
// on stderr.
Result<Asset> load_asset(const std::string& path);

// Same, plus the compressed and packed clips an .anima file holds (none for other formats).
Result<format::AnimaFile> load_anima_file_or_asset(const std::string& path);

// Picks a clip by name or index; an empty selector means clip 0. Errors list the clip names.
Result<int> select_clip(const Asset& asset, const std::string& selector);

void add_info_verb(CLI::App& app);
void add_pose_verb(CLI::App& app);
void add_convert_verb(CLI::App& app);
void add_render_verb(CLI::App& app);
void add_demo_verb(CLI::App& app);
void add_compress_verb(CLI::App& app);
void add_view_verb(CLI::App& app);
void add_ragdoll_verb(CLI::App& app);
void add_lipsync_verb(CLI::App& app);
void add_character_verb(CLI::App& app);
void add_retarget_verb(CLI::App& app);

}  // namespace anima::tool
