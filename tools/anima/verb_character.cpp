// anima character check FILE [--json]: loads a character description (the mesh, the animation
// files bound by joint name, the graph file, IK, capsule, ragdoll, face, LODs) as a game would,
// and prints what it found; the first thing wrong as "anima: FILE: WHERE: WHAT", exit 1.
#include <cmath>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "anima/character_assets/character_asset.h"
#include "verbs.h"

namespace anima::tool {
namespace {

double r3(float v) { return std::round(double(v) * 1e3) / 1e3 + 0.0; }

nlohmann::ordered_json to_json(const character::CharacterAsset& c) {
  const character::CharacterDescription& d = c.description();
  const character::CharacterSetup& s = c.setup();
  std::size_t vertices = 0, triangles = 0, targets = 0;
  for (const SkinnedMesh& m : c.mesh().meshes) vertices += m.vertex_count(), triangles += m.triangle_count(), targets += m.morph_targets.size();
  nlohmann::ordered_json clips = nlohmann::ordered_json::array();
  for (const character::LoadedClipInfo& i : c.clip_info())
    clips.push_back({{"name", i.name},
                     {"file", i.file.string()},
                     {"duration_s", r3(i.duration_s)},
                     {"root_speed_mps", r3(i.root_speed_mps)},
                     {"matched_joints", i.matched_joints},
                     {"clip_joints", i.clip_joints},
                     {"sync_markers", i.sync_markers}});
  const graph::Graph& g = c.graph();
  std::size_t states = 0;
  for (const graph::Graph::Machine& m : g.machines()) states += m.state_count;
  nlohmann::ordered_json legs = nullptr;
  if (s.legs[0].hip >= 0) {
    legs = nlohmann::ordered_json::object();
    for (int side = 0; side < 2; ++side) {
      const character::FootLockLeg& l = s.legs[static_cast<std::size_t>(side)];
      legs[side == 0 ? "left" : "right"] = {c.skeleton().name(static_cast<std::size_t>(l.hip)), c.skeleton().name(static_cast<std::size_t>(l.knee)),
                                            c.skeleton().name(static_cast<std::size_t>(l.ankle)), c.skeleton().name(static_cast<std::size_t>(l.toe))};
    }
  }
  nlohmann::ordered_json look = nlohmann::ordered_json::array();
  for (int j : c.look_at_chain()) look.push_back(c.skeleton().name(static_cast<std::size_t>(j)));
  nlohmann::ordered_json lods = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < d.lods.size(); ++i) {
    const character::LodDesc& l = d.lods[i];
    std::size_t lod_triangles = 0;
    if (i < c.lod_meshes().size())
      for (const SkinnedMesh& m : c.lod_meshes()[i]) lod_triangles += m.triangle_count();
    lods.push_back({{"screen_height", r3(l.screen_height)}, {"triangle_ratio", r3(l.triangle_ratio)}, {"triangles", lod_triangles},
                    {"bone_depth", l.bone_depth}, {"update_every", l.update_every}});
  }
  return {{"name", d.name},
          {"mesh", {{"file", d.mesh.string()},
                    {"unit_m", c.source_unit_m()},
                    {"joints", c.skeleton().joint_count()},
                    {"root_joint", c.skeleton().name(static_cast<std::size_t>(std::max(0, c.clips().root_joint())))},
                    {"meshes", c.mesh().meshes.size()},
                    {"vertices", vertices},
                    {"triangles", triangles},
                    {"morph_targets", targets}}},
          {"clips", clips},
          {"graph", {{"file", d.graph.string()},
                     {"parameters", g.parameters().size()},
                     {"machines", g.machines().size()},
                     {"states", states},
                     {"layers", g.layers().size()}}},
          {"locomotion", {{"walk_clip", d.walk_clip},
                          {"walk_clip_mps", r3(s.walk_clip_mps)},
                          {"run_clip", d.run_clip},
                          {"run_mps", r3(s.locomotion.gait.run_mps)},
                          {"turn_rate_dps", r3(s.locomotion.stick.turn_rate_dps)},
                          {"jump_anticipation_s", r3(s.locomotion.jump.anticipation_s)}}},
          {"ik", {{"legs", legs}, {"look_at", look}}},
          {"capsule", {{"radius", r3(d.capsule.radius)}, {"height", r3(d.capsule.height)}, {"step_height", r3(d.capsule.step_height)},
                       {"max_slope_deg", r3(d.capsule.max_slope_deg)}}},
          {"ragdoll", d.ragdoll ? nlohmann::ordered_json{{"mass_kg", r3(d.ragdoll->mass_kg)}} : nlohmann::ordered_json(nullptr)},
          {"face", c.face_mesh() >= 0 ? nlohmann::ordered_json(d.face->mesh) : nlohmann::ordered_json(nullptr)},
          {"lods", lods},
          {"repairs", c.repairs()}};
}

void print_text(const character::CharacterAsset& c) {
  const nlohmann::ordered_json j = to_json(c);
  const auto& m = j["mesh"];
  std::printf("character: %s\n", j["name"].get<std::string>().c_str());
  std::printf("mesh: %s (%zu joints, root '%s'; %zu meshes, %zu vertices, %zu triangles, %zu morph targets; unit %g m, now metres)\n",
              m["file"].get<std::string>().c_str(), m["joints"].get<std::size_t>(), m["root_joint"].get<std::string>().c_str(),
              m["meshes"].get<std::size_t>(), m["vertices"].get<std::size_t>(), m["triangles"].get<std::size_t>(),
              m["morph_targets"].get<std::size_t>(), m["unit_m"].get<double>());
  std::printf("clips: %zu\n", j["clips"].size());
  for (const auto& k : j["clips"])
    std::printf("  %-16s %6.2f s  root %5.2f m/s  %zu of %zu joints bound  %zu sync markers  (%s)\n", k["name"].get<std::string>().c_str(),
                k["duration_s"].get<double>(), k["root_speed_mps"].get<double>(), k["matched_joints"].get<std::size_t>(),
                k["clip_joints"].get<std::size_t>(), k["sync_markers"].get<std::size_t>(), k["file"].get<std::string>().c_str());
  const auto& g = j["graph"];
  std::printf("graph: %s (%zu parameters, %zu machines, %zu states, %zu layers)\n", g["file"].get<std::string>().c_str(),
              g["parameters"].get<std::size_t>(), g["machines"].get<std::size_t>(), g["states"].get<std::size_t>(),
              g["layers"].get<std::size_t>());
  const auto& l = j["locomotion"];
  std::printf("locomotion: walk '%s' %.2f m/s, run '%s' %.2f m/s, turns up to %.0f deg/s, jump after %.2f s\n",
              l["walk_clip"].get<std::string>().c_str(), l["walk_clip_mps"].get<double>(), l["run_clip"].get<std::string>().c_str(),
              l["run_mps"].get<double>(), l["turn_rate_dps"].get<double>(), l["jump_anticipation_s"].get<double>());
  if (!j["ik"]["legs"].is_null())
    for (const char* side : {"left", "right"}) {
      const auto& leg = j["ik"]["legs"][side];
      std::printf("%s leg: %s > %s > %s > %s\n", side, leg[0].get<std::string>().c_str(), leg[1].get<std::string>().c_str(),
                  leg[2].get<std::string>().c_str(), leg[3].get<std::string>().c_str());
    }
  else
    std::printf("legs: none (no foot placement or locking)\n");
  if (!j["ik"]["look_at"].empty()) {
    std::string chain;
    for (const auto& n : j["ik"]["look_at"]) chain += (chain.empty() ? "" : " > ") + n.get<std::string>();
    std::printf("look-at: %s\n", chain.c_str());
  }
  const auto& cap = j["capsule"];
  std::printf("capsule: radius %.2f m, height %.2f m, steps %.2f m, slopes to %.0f deg\n", cap["radius"].get<double>(),
              cap["height"].get<double>(), cap["step_height"].get<double>(), cap["max_slope_deg"].get<double>());
  if (!j["ragdoll"].is_null()) std::printf("ragdoll: %.1f kg\n", j["ragdoll"]["mass_kg"].get<double>());
  if (!j["face"].is_null()) std::printf("face: mesh '%s'\n", j["face"].get<std::string>().c_str());
  for (const auto& lod : j["lods"]) {
    const int depth = lod["bone_depth"].get<int>();
    std::printf("lod: from %.2f of the screen, %zu triangles (%.0f%% asked), %s, every %d frame%s\n", lod["screen_height"].get<double>(),
                lod["triangles"].get<std::size_t>(), 100.0 * lod["triangle_ratio"].get<double>(),
                depth < 0 ? "all bones" : ("bones to depth " + std::to_string(depth)).c_str(), lod["update_every"].get<int>(),
                lod["update_every"].get<int>() == 1 ? "" : "s");
  }
}

}  // namespace

void add_character_verb(CLI::App& app) {
  struct Options {
    std::string file;
    bool json = false;
  };
  auto opt = std::make_shared<Options>();
  CLI::App* verb = app.add_subcommand("character", "Character descriptions: check one");
  verb->require_subcommand(1);
  CLI::App* check = verb->add_subcommand("check", "Load a character description as a game would and print what it found");
  check->footer(
      "Reads the description (JSON: the mesh file, the animation files, the graph file, IK, capsule, ragdoll,\n"
      "face, LODs; schema in docs/CHARACTER.md), loads the mesh and converts it to metres, binds each\n"
      "animation file's clips to the mesh's skeleton by joint name, packs them, finds foot-down sync markers\n"
      "where the legs are named, compiles the graph against the clips, measures the walk and run clips' root\n"
      "speeds, and resolves every joint it names. Prints what it found, or the first thing wrong as\n"
      "'anima: FILE: WHERE: WHAT' (WHERE a JSON path: ik.legs.left[2], machines[0].states[1].clip) and exits 1.\n"
      "Examples:\n"
      "  anima character check hero.character.json\n"
      "  anima character check hero.character.json --json");
  check->add_option("FILE", opt->file, "The character description (.json)")->required();
  check->add_flag("--json", opt->json, "Print what was found as JSON on stdout");
  add_verb(app, verb, [opt]() -> int {
    auto type = character::CharacterAsset::load_file(opt->file);
    if (!type) return report_error(type.error());
    for (const std::string& r : (*type)->repairs()) std::fprintf(stderr, "anima: %s\n", r.c_str());
    if (opt->json)
      std::cout << to_json(**type).dump() << "\n";
    else
      print_text(**type);
    return 0;
  });
}

}  // namespace anima::tool
