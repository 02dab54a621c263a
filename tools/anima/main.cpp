// anima: the command-line tool. Verbs are registered by verb_*.cpp; this file parses and
// dispatches, and holds the helpers the verbs share.
#include <cstdio>
#include <map>

#include "anima/core/file.h"
#include "anima/importers/importers.h"
#include "anima/format/anima_file.h"
#include "verbs.h"

namespace anima::tool {
namespace {
std::map<CLI::App*, std::function<int()>>& registry() {
  static std::map<CLI::App*, std::function<int()>> r;
  return r;
}
}  // namespace

void add_verb(CLI::App&, CLI::App* verb, std::function<int()> run) { registry()[verb] = std::move(run); }

int report_error(const Error& error) {
  std::fprintf(stderr, "anima: %s\n", error.message().c_str());
  return 1;
}

Result<Asset> load_asset(const std::string& path) {
  importers::ImportReport report;
  auto asset = importers::load(path, &report);
  for (const std::string& r : report.repairs) std::fprintf(stderr, "anima: %s: repaired: %s\n", path.c_str(), r.c_str());
  if (!asset) return asset.error().in_file(path);
  return asset;
}

Result<format::AnimaFile> load_anima_file_or_asset(const std::string& path) {
  if (extension_of(path) == ".anima") {
    auto file = format::load_anima_file(path);
    if (!file) return file.error().in_file(path);
    return file;
  }
  format::AnimaFile file;
  ANIMA_TRY(file.asset, load_asset(path));
  return file;
}

Result<int> select_clip(const Asset& asset, const std::string& selector) {
  if (asset.clips.empty()) return make_error("has no clips", {}, asset.source);
  if (selector.empty()) return 0;
  const int i = asset.find_clip(selector);
  if (i >= 0) return i;
  std::string names;
  for (std::size_t c = 0; c < asset.clips.size(); ++c)
    names += (c ? ", " : "") + std::to_string(c) + " '" + asset.clips[c].name + "'";
  return make_error("no clip '" + selector + "' (clips: " + names + ")", {}, asset.source);
}

}  // namespace anima::tool

int main(int argc, char** argv) {
  CLI::App app{
      "anima: character-animation toolkit.\n"
      "Inspect, convert, sample and render skeletal animation assets\n"
      "(glTF 2.0, DirectX .x, BVH, FBX, Collada, .anima).",
      "anima"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "anima 0.1.0");
  anima::tool::add_info_verb(app);
  anima::tool::add_pose_verb(app);
  anima::tool::add_convert_verb(app);
  anima::tool::add_render_verb(app);
  anima::tool::add_demo_verb(app);
  anima::tool::add_compress_verb(app);
  anima::tool::add_view_verb(app);
  anima::tool::add_ragdoll_verb(app);
  anima::tool::add_lipsync_verb(app);
  anima::tool::add_character_verb(app);
  anima::tool::add_retarget_verb(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version print and succeed; every usage error is exit code 2.
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  for (auto& [verb, run] : anima::tool::registry())
    if (verb->parsed()) return run();
  return 2;
}
