// End-to-end tests of the anima tool: exit codes, error messages and JSON output, run as a user
// would run it. Bad input must give exit 1 and "anima: FILE: ..." on stderr, never a crash.
#include <gtest/gtest.h>

#include <map>

#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <nlohmann/json.hpp>

#include "anima/core/file.h"
#include "anima/test/test_support.h"
#include "anima/image/png.h"
#include "anima/format/anima_file.h"
#include "anima/importers/importers.h"
#include "anima/lipsync/audio_io.h"
#include "anima/lipsync/espeak.h"
#include "anima/lipsync/mouth.h"
#include "anima/lipsync/track_files.h"


namespace {

namespace fs = std::filesystem;

struct ToolRun {
  int exit_code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

ToolRun run_anima(const std::string& args) {
  static int counter = 0;
  const fs::path err_path = fs::temp_directory_path() / ("anima_cli_err_" + std::to_string(::getpid()) + "_" +
                                                         std::to_string(counter++));
  const std::string cmd = quote(ANIMA_TOOL_PATH) + " " + args + " 2>" + quote(err_path.string());
  ToolRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = ::pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::ifstream e(err_path);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  fs::remove(err_path);
  return r;
}

// A failure is exit 1 with a message naming the file, and no sanitizer or crash output.
void expect_clean_failure(const ToolRun& r, const std::string& file) {
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("anima: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(fs::path(file).filename().string()), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("Sanitizer"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("runtime error"), std::string::npos) << r.err;
}

TEST(Cli, EveryVerbHasHelp) {
  for (const char* verb : {"info", "pose", "convert", "render", "demo", "compress", "ragdoll", "lipsync"}) {
    const ToolRun r = run_anima(std::string(verb) + " --help");
    EXPECT_EQ(r.exit_code, 0) << verb;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << verb;
    EXPECT_NE(r.out.find("Examples"), std::string::npos) << verb << " help should show examples";
  }
  EXPECT_EQ(run_anima("--help").exit_code, 0);
}

TEST(Cli, UsageErrorsExitNonZero) {
  EXPECT_NE(run_anima("").exit_code, 0);
  EXPECT_NE(run_anima("frobnicate").exit_code, 0);
  EXPECT_NE(run_anima("info").exit_code, 0);
}

TEST(Cli, MissingFileIsAClearError) {
  expect_clean_failure(run_anima("info /nonexistent/dir/missing.gltf"), "missing.gltf");
}

TEST(Cli, InvalidAssetsFailCleanly) {
  auto dir = anima::test::assets_dir();
  if (!dir) GTEST_SKIP() << "sample assets not found (ANIMA_ASSETS_DIR)";
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(*dir / "gltf" / "invalid"))
    if (e.path().extension() == ".gltf") files.push_back(e.path());
  files.push_back(*dir / "x" / "empty.x");
  ASSERT_GE(files.size(), 9u);
  for (const fs::path& f : files) {
    SCOPED_TRACE(f.string());
    expect_clean_failure(run_anima("info " + quote(f.string())), f.string());
  }
}

TEST(Cli, InfoJsonCountsCesiumMan) {
  ANIMA_REQUIRE_ASSET(path, "gltf/CesiumMan.gltf");
  const ToolRun r = run_anima("info --json " + quote(path.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["skeleton"]["joint_count"], 19);
  ASSERT_EQ(j["clips"].size(), 1u);
  EXPECT_NEAR(j["clips"][0]["duration_s"].get<double>(), 2.0, 1e-3);
  ASSERT_EQ(j["meshes"].size(), 1u);
  EXPECT_GT(j["meshes"][0]["vertices"].get<int>(), 3000);
}

TEST(Cli, PoseJsonMatchesRestPoseAndIsUnitQuaternions) {
  ANIMA_REQUIRE_ASSET(path, "gltf/RiggedSimple.gltf");
  const ToolRun r = run_anima("pose " + quote(path.string()) + " --time 0.5 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["joints"].size(), 2u);
  for (const auto& joint : j["joints"]) {
    const auto& q = joint["rotation"];
    double len2 = 0;
    for (int i = 0; i < 4; ++i) len2 += q[i].get<double>() * q[i].get<double>();
    EXPECT_NEAR(len2, 1.0, 1e-5);
  }
  EXPECT_EQ(j["joints"][1]["parent"], 0);
  // Pose at a different time must differ (the clip animates the second joint).
  const auto j2 = nlohmann::json::parse(run_anima("pose " + quote(path.string()) + " --time 1.0 --json").out);
  EXPECT_NE(j["joints"][1]["rotation"], j2["joints"][1]["rotation"]);
  expect_clean_failure(run_anima("pose " + quote(path.string()) + " --clip nosuchclip --time 0"), "RiggedSimple.gltf");
}

TEST(Cli, ConvertToAnimaRoundTripsAndCorruptionIsRejected) {
  ANIMA_REQUIRE_ASSET(path, "gltf/CesiumMan.gltf");
  const fs::path tmp = fs::temp_directory_path() / ("anima_cli_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const fs::path out = tmp / "cesium.anima";
  const ToolRun conv = run_anima("convert " + quote(path.string()) + " " + quote(out.string()));
  ASSERT_EQ(conv.exit_code, 0) << conv.err;
  const ToolRun a = run_anima("pose " + quote(path.string()) + " --time 0.7 --json");
  const ToolRun b = run_anima("pose " + quote(out.string()) + " --time 0.7 --json");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto ja = nlohmann::json::parse(a.out)["joints"], jb = nlohmann::json::parse(b.out)["joints"];
  ASSERT_EQ(ja.size(), jb.size());
  for (std::size_t i = 0; i < ja.size(); ++i)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(ja[i]["translation"][k].get<double>(), jb[i]["translation"][k].get<double>(), 1e-6);

  // Random byte flips of the .anima file: each must be rejected with exit 1.
  auto bytes = anima::read_file(out);
  ASSERT_TRUE(bytes.has_value());
  std::mt19937 rng(1234);
  for (int trial = 0; trial < 12; ++trial) {
    auto corrupt = *bytes;
    const std::size_t at = std::uniform_int_distribution<std::size_t>(0, corrupt.size() - 1)(rng);
    corrupt[at] ^= static_cast<std::uint8_t>(1u << (trial % 8));
    const fs::path bad = tmp / ("flip" + std::to_string(trial) + ".anima");
    ASSERT_TRUE(anima::write_file_atomic(bad, corrupt).has_value());
    SCOPED_TRACE("flip at byte " + std::to_string(at));
    expect_clean_failure(run_anima("info " + quote(bad.string())), bad.string());
  }
  // A failed convert writes nothing.
  const fs::path never = tmp / "never.glb";
  expect_clean_failure(run_anima("convert /nonexistent/x.gltf " + quote(never.string())), "x.gltf");
  EXPECT_FALSE(fs::exists(never));
  fs::remove_all(tmp);
}


TEST(Cli, ConvertBindsAnimationFilesToTheRigByJointName) {
  // The pab rig and its animations come as separate FBX files: one .anima with all of them.
  ANIMA_REQUIRE_ASSET(skeleton, "fbx/pab/skeleton.fbx");
  ANIMA_REQUIRE_ASSET(walk, "fbx/pab/walk.fbx");
  ANIMA_REQUIRE_ASSET(jog, "fbx/pab/jog.fbx");
  const fs::path tmp = fs::temp_directory_path() / ("anima_cli_bind_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const fs::path out = tmp / "pab.anima";
  const ToolRun conv = run_anima("convert " + quote(skeleton.string()) + " " + quote(walk.string()) + " " + quote(jog.string()) +
                                 " --out " + quote(out.string()));
  ASSERT_EQ(conv.exit_code, 0) << conv.err;
  EXPECT_NE(conv.err.find("clip 'walk' bound to"), std::string::npos) << conv.err;
  const auto info = nlohmann::json::parse(run_anima("info " + quote(out.string()) + " --json").out);
  ASSERT_EQ(info["clips"].size(), 3u);  // the rig's own take, walk, jog
  EXPECT_EQ(info["clips"][1]["name"], "walk");
  EXPECT_EQ(info["clips"][2]["name"], "jog");
  EXPECT_EQ(info["skeleton"]["joints"].size(), 67u);
  EXPECT_EQ(info["meshes"].size(), 1u);
  // The bound walk puts every joint the two skeletons share where the walk file itself does.
  for (double t : {0.3, 1.0}) {
    const auto bound = nlohmann::json::parse(run_anima("pose " + quote(out.string()) + " --clip walk --time " + std::to_string(t) + " --json").out);
    const auto own = nlohmann::json::parse(run_anima("pose " + quote(walk.string()) + " --time " + std::to_string(t) + " --json").out);
    // Names match up to spaces ("Bip01 HeadNub" / "Bip01HeadNub"), as the binding does.
    auto key = [](std::string n) { n.erase(std::remove(n.begin(), n.end(), ' '), n.end()); return n; };
    std::map<std::string, nlohmann::json> by_name;
    for (const auto& j : own["joints"]) by_name[key(j["name"].get<std::string>())] = j["translation"];
    double worst = 0.0;
    std::size_t compared = 0;
    for (const auto& j : bound["joints"]) {
      const auto it = by_name.find(key(j["name"].get<std::string>()));
      if (it == by_name.end()) continue;
      double d2 = 0.0;
      for (int k = 0; k < 3; ++k) d2 += std::pow(j["translation"][k].get<double>() - it->second[k].get<double>(), 2);
      worst = std::max(worst, std::sqrt(d2));
      ++compared;
    }
    EXPECT_EQ(compared, 67u);
    std::printf("[ convert  ] bound walk at %.1f s: joints within %.2g cm of the walk file's\n", t, worst);
    EXPECT_LT(worst, 1e-3) << "cm at " << t << " s";  // measured 0 (the JSON prints 6 digits)
  }
  // No output, and a second input without clips, are errors; nothing is written.
  EXPECT_EQ(run_anima("convert " + quote(skeleton.string())).exit_code, 2);
  const fs::path never = tmp / "never.anima";
  ANIMA_REQUIRE_ASSET(cesium, "gltf/CesiumMan.gltf");
  // CesiumMan's one clip bound to pab's rig: no joint shares a name, a clear error.
  const ToolRun mismatch = run_anima("convert " + quote(skeleton.string()) + " " + quote(cesium.string()) + " " + quote(never.string()));
  EXPECT_EQ(mismatch.exit_code, 1);
  EXPECT_NE(mismatch.err.find("no joint of the target skeleton"), std::string::npos) << mismatch.err;
  EXPECT_FALSE(fs::exists(never));
  fs::remove_all(tmp);
}

// PNG signature + IHDR: width and height of a written picture, read independently of the tool.
std::pair<int, int> png_size(const fs::path& path) {
  auto bytes = anima::read_file(path);
  if (!bytes || bytes->size() < 24) return {0, 0};
  const auto& b = *bytes;
  if (b[0] != 0x89 || b[1] != 'P' || b[2] != 'N' || b[3] != 'G') return {0, 0};
  auto be32 = [&](std::size_t at) { return (b[at] << 24) | (b[at + 1] << 16) | (b[at + 2] << 8) | b[at + 3]; };
  return {be32(16), be32(20)};
}

TEST(Cli, RenderWritesAPictureOfTheRequestedSize) {
  ANIMA_REQUIRE_ASSET(path, "gltf/CesiumMan.gltf");
  const fs::path tmp = fs::temp_directory_path() / ("anima_cli_render_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const fs::path png = tmp / "man.png";
  const ToolRun r = run_anima("render " + quote(path.string()) + " --time 0.5 --size 200x120 --skeleton --out " +
                              quote(png.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(png_size(png), std::make_pair(200, 120));
  // Unknown output type and a bad size are usage/input errors that write nothing.
  const fs::path avi = tmp / "man.avi";
  EXPECT_EQ(run_anima("render " + quote(path.string()) + " --out " + quote(avi.string())).exit_code, 1);
  EXPECT_FALSE(fs::exists(avi));
  EXPECT_NE(run_anima("render " + quote(path.string()) + " --size 0x-3 --out " + quote(png.string())).exit_code, 0);
  fs::remove_all(tmp);
}

TEST(Cli, DemoNeedsNoAssetsAndWritesItsContactSheet) {
  const fs::path tmp = fs::temp_directory_path() / ("anima_cli_demo_" + std::to_string(::getpid()));
  const ToolRun r = run_anima("demo --no-video --seconds 1 --size 320x180 --out " + quote(tmp.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto [w, h] = png_size(tmp / "demo.png");
  EXPECT_GT(w, 320);  // several frames side by side
  EXPECT_GT(h, 0);
  fs::remove_all(tmp);
}

TEST(Cli, DemoRagdollFallsOntoTheStepsComesToRestAndGetsUp) {
  const fs::path tmp = fs::temp_directory_path() / ("anima_cli_demo_ragdoll_" + std::to_string(::getpid()));
  const ToolRun r = run_anima("demo ragdoll --seconds 8 --size 320x180 --no-video --json --out " + quote(tmp.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"].get<int>(), 240);
  // The switch keeps the walk's pose (measured 0), bodies stay out of the ground and the steps
  // within 2 cm (measured 9 mm), the ragdoll comes to rest before it gets up (at 4.8 s).
  EXPECT_LT(j["switch_jump_m"].get<double>(), 1e-3);
  EXPECT_LT(j["deepest_m"].get<double>(), 0.02);
  EXPECT_GT(j["rest_time_s"].get<double>(), 1.5);
  EXPECT_LT(j["rest_time_s"].get<double>(), 4.5);
  EXPECT_TRUE(j["facing"] == "up" || j["facing"] == "down") << j.dump();
  // The get-up clip is the one for how it lies, and its first frame lies the same way: the chest's
  // front on the same side as the ragdoll's (measured 82 degrees: it lies on its side against the
  // steps; the other clip's would be 98).
  EXPECT_EQ(j["get_up_clip"], j["facing"] == "up" ? "get_up_back" : "get_up_front") << j.dump();
  EXPECT_LT(j["get_up_front_mismatch_deg"].get<double>(), 90.0) << j.dump();
  // It ends standing: the hips at their rest height (0.955 m for the 1.8 m character) above the
  // ground it got up on.
  EXPECT_NEAR(j["final_hips_height_m"].get<double>(), 0.955, 0.01);
  EXPECT_TRUE(fs::exists(j["sheet"].get<std::string>()));
  fs::remove_all(tmp);
  // Too short to fall and get up: a clear error.
  const ToolRun short_run = run_anima("demo ragdoll --seconds 2 --no-video --out " + quote(tmp.string()));
  EXPECT_EQ(short_run.exit_code, 1);
  EXPECT_NE(short_run.err.find("needs at least"), std::string::npos) << short_run.err;
  fs::remove_all(tmp);
}

// `anima demo character` on a short course from a file: what --json reports, and a bad course
// reported by its JSON path with a non-zero exit.
TEST(Cli, DemoCharacterRunsACourseFileAndReportsWhatItMeasured) {
  const fs::path tmp = fs::temp_directory_path() / ("anima_cli_demo_character_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  {
    std::ofstream f(tmp / "course.json");
    f << R"({"samples": [{"t": 0, "stick": [0, 0]}, {"t": 0.5, "stick": [0, 0]}, {"t": 0.51, "stick": [0, 1]},
                         {"t": 2.5, "stick": [0, 1]}, {"t": 2.51, "stick": [0, 0]}, {"t": 3.5, "stick": [0, 0]}]})";
  }
  const ToolRun r = run_anima("demo character --input " + quote((tmp / "course.json").string()) +
                              " --size 160x90 --fps 15 --no-video --json --out " + quote(tmp.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"].get<int>(), 211);       // 3.5 s at 60 Hz, both ends
  EXPECT_EQ(j["film_frames"].get<int>(), 53);   // every fourth
  // From rest to full and back, on the way up the ramp (measured 0.333 s, 0.300 s, 33.3 ms).
  EXPECT_GT(j["time_to_90pct_run_s"].get<double>(), 0.0);
  EXPECT_LT(j["time_to_90pct_run_s"].get<double>(), 0.35);
  EXPECT_GT(j["stop_time_s"].get<double>(), 0.0);
  EXPECT_LT(j["stop_time_s"].get<double>(), 0.6);
  EXPECT_LE(j["response_latency_ms"].get<double>(), 34.0);
  EXPECT_GT(j["distance_m"].get<double>(), 5.0);
  EXPECT_GT(j["highest_ground_m"].get<double>(), 0.2);  // up the ramp
  for (const char* key : {"foot_slide_max_cm", "max_turn_rate_dps", "capsule_pose_gap_cm"}) EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_TRUE(fs::exists(j["sheet"].get<std::string>()));
  {
    std::ofstream f(tmp / "bad.json");
    f << R"({"samples": [{"t": 0, "stick": [0, 0]}, {"t": 1, "stick": [0, 2]}]})";
  }
  const ToolRun bad = run_anima("demo character --input " + quote((tmp / "bad.json").string()) + " --no-video --out " + quote(tmp.string()));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("bad.json: samples[1].stick:"), std::string::npos) << bad.err;
  const ToolRun help = run_anima("demo character --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("--input"), std::string::npos);
  fs::remove_all(tmp);
}

// `anima character check`: the pab rig described in files of its own (when the sample assets are
// there), and descriptions with mistakes reported where they are.
TEST(Cli, CharacterCheckLoadsADescriptionOrSaysWhereItIsWrong) {
  const fs::path tmp = fs::temp_directory_path() / ("anima_cli_character_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  auto write = [&](const char* name, const std::string& text) {
    std::ofstream f(tmp / name);
    f << text;
  };
  write("bad_key.json", R"({"mesh": "m.glb", "graph": "g.json", "ik": {"legz": {}}})");
  ToolRun e = run_anima("character check " + quote((tmp / "bad_key.json").string()));
  EXPECT_EQ(e.exit_code, 1);
  EXPECT_NE(e.err.find("bad_key.json: ik.legz: unknown key"), std::string::npos) << e.err;
  write("no_mesh.json", R"({"mesh": "nobody.glb", "graph": "g.json"})");
  e = run_anima("character check " + quote((tmp / "no_mesh.json").string()));
  EXPECT_EQ(e.exit_code, 1);
  EXPECT_NE(e.err.find("nobody.glb"), std::string::npos) << e.err;
  const ToolRun help = run_anima("character check --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("JSON path"), std::string::npos);
  const auto pab = anima::test::asset("fbx/pab/skeleton.fbx");
  if (!pab) {
    fs::remove_all(tmp);
    GTEST_SKIP() << anima::test::why_unavailable("fbx/pab/skeleton.fbx");
  }
  const fs::path dir = pab->parent_path();
  write("pab.graph.json", R"({"parameters": [{"name": "speed", "type": "float"}],
    "machines": [{"name": "m", "states": [{"name": "idle", "clip": "idle"},
      {"name": "move", "blend1d": {"parameter": "speed", "samples": [{"clip": "walk", "x": 1.07}, {"clip": "jog", "x": 3.12}]}}],
      "transitions": [{"from": "idle", "to": "move", "when": [{"parameter": "speed", "op": ">", "value": 0.05}]},
                      {"from": "move", "to": "idle", "when": [{"parameter": "speed", "op": "<", "value": 0.05}]}]}],
    "layers": [{"name": "base", "machine": "m"}]})");
  const std::string legs = R"("ik": {"legs": {"left": ["LeftUpLeg", "LeftLeg", "LeftFoot", "LeftFootThumb1"],
                                              "right": ["RightUpLeg", "RightLeg", "RightFoot", "RightFootThumb1"]}})";
  const std::string head = R"({"name": "pab", "mesh": ")" + pab->string() + R"(", "root_joint": "Hips", "graph": "pab.graph.json",
    "animations": [{"file": ")" + (dir / "walk.fbx").string() + R"(", "as": "walk"}, {"file": ")" + (dir / "jog.fbx").string() +
                           R"(", "as": "jog"}, {"file": ")" + (dir / "crossarms.fbx").string() + R"(", "as": "idle"}],
    "locomotion": {"walk_clip": "walk", "run_clip": "jog", "gait": {"walk_max_mps": 1.4}}, )";
  write("pab.json", head + legs + "}");
  const ToolRun r = run_anima("character check --json " + quote((tmp / "pab.json").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["mesh"]["joints"].get<int>(), 67);
  EXPECT_NEAR(j["mesh"]["unit_m"].get<double>(), 0.01, 1e-6);
  EXPECT_EQ(j["clips"].size(), 4u);  // the mesh file's own take and the three named
  EXPECT_NEAR(j["locomotion"]["walk_clip_mps"].get<double>(), 1.07, 0.02);
  EXPECT_NEAR(j["locomotion"]["run_mps"].get<double>(), 3.12, 0.02);
  EXPECT_EQ(j["ik"]["legs"]["left"][2], "LeftFoot");
  EXPECT_NE(r.err.find("repaired"), std::string::npos);  // the importers' repairs, on stderr
  const ToolRun text = run_anima("character check " + quote((tmp / "pab.json").string()));
  EXPECT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("left leg: LeftUpLeg > LeftLeg > LeftFoot > LeftFootThumb1"), std::string::npos) << text.out;
  // The same description driven through the demo's level: forward goes up the ramp onto the
  // 0.3 m platform (on this 4 s course measured 0.302 m, foot slide 0.69 cm).
  write("course.json", R"({"samples": [{"t": 0, "stick": [0, 0]}, {"t": 0.5, "stick": [0, 0]}, {"t": 0.51, "stick": [0, 1]},
                                       {"t": 3.0, "stick": [0, 1]}, {"t": 3.01, "stick": [0, 0]}, {"t": 4.0, "stick": [0, 0]}]})");
  const ToolRun demo = run_anima("demo character --character " + quote((tmp / "pab.json").string()) + " --input " +
                                 quote((tmp / "course.json").string()) + " --size 160x90 --fps 10 --no-video --json --out " +
                                 quote(tmp.string()));
  ASSERT_EQ(demo.exit_code, 0) << demo.err;
  const auto d = nlohmann::json::parse(demo.out);
  EXPECT_GT(d["highest_ground_m"].get<double>(), 0.25);
  EXPECT_LT(d["time_to_90pct_run_s"].get<double>(), 0.35);
  EXPECT_LT(d["foot_slide_max_cm"].get<double>(), 1.0);
  // A joint the mesh does not have, by its place in the description.
  write("pab_bad_leg.json", head + R"("ik": {"legs": {"left": ["LeftUpLeg", "LeftLeg", "LeftAnkle", "LeftFootThumb1"],
                                                      "right": ["RightUpLeg", "RightLeg", "RightFoot", "RightFootThumb1"]}}})");
  e = run_anima("character check " + quote((tmp / "pab_bad_leg.json").string()));
  EXPECT_EQ(e.exit_code, 1);
  EXPECT_NE(e.err.find("pab_bad_leg.json: ik.legs.left[2]: no joint 'LeftAnkle'"), std::string::npos) << e.err;
  fs::remove_all(tmp);
}

// `anima retarget`: the CMU capture onto the procedural humanoid, written as .anima and read back.
TEST(Cli, RetargetWritesTheTargetWithTheClipAndWhatItMeasured) {
  const auto cmu = anima::test::asset("bvh/01_01.bvh");
  if (!cmu) GTEST_SKIP() << anima::test::why_unavailable("bvh/01_01.bvh");
  const fs::path tmp = fs::temp_directory_path() / ("anima_cli_retarget_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const ToolRun r = run_anima("retarget " + quote(cmu->string()) + " --to procedural --json --out " + quote((tmp / "cmu.anima").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["clips"].size(), 1u);
  EXPECT_LT(j["clips"][0]["max_contact_drift_cm"].get<double>(), 2.0);
  EXPECT_TRUE(j["clips"][0]["finite"].get<bool>());
  EXPECT_EQ(j["source_bones"]["foot_l"], "LeftFoot");
  EXPECT_EQ(j["target_bones"]["foot_l"], "foot_l");
  auto back = anima::format::load_anima(tmp / "cmu.anima");
  ASSERT_TRUE(back) << back.error().message();
  EXPECT_FALSE(back->meshes.empty());  // the target's body, to render
  EXPECT_GE(back->find_clip("Motion"), 0);
  // A map naming a bone that does not exist.
  {
    std::ofstream f(tmp / "map.json");
    f << R"({"source": {"tail": "Hips"}})";
  }
  const ToolRun bad = run_anima("retarget " + quote(cmu->string()) + " --to procedural --map " + quote((tmp / "map.json").string()) +
                                " --out " + quote((tmp / "x.anima").string()));
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.err.find("unknown bone 'tail'"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(tmp / "x.anima"));
  fs::remove_all(tmp);
}

TEST(Cli, DemoIkKeepsTheFeetOnTheGroundAndLooksAtAndReachesForTheTarget) {
  const fs::path tmp = fs::temp_directory_path() / ("anima_cli_demo_ik_" + std::to_string(::getpid()));
  const ToolRun r = run_anima("demo ik --seconds 2 --size 320x180 --no-video --json --out " + quote(tmp.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"].get<int>(), 60);
  // 1.4 m/s for 59 steps of 1/30 s.
  EXPECT_NEAR(j["distance_m"].get<double>(), 1.4 * 59 / 30, 0.01);
  // The demo is deterministic: each figure is asserted at what it measures, less a margin.
  // Planted feet (flat in the animation: 44 of the 120 foot-frames): soles on the terrain
  // within 6 mm (measured 5.2 mm: the smoothing of a foot that lands on a slope).
  EXPECT_GT(j["planted_foot_frames"].get<int>(), 40);
  EXPECT_LT(j["max_foot_error_m"].get<double>(), 0.006);
  // The head aims from the eyes at the target whenever the target is inside the limits (it
  // always is in the first 2 s): within 0.05 degrees (measured 0.028).
  EXPECT_EQ(j["aim_frames"].get<int>() + j["clamped_frames"].get<int>(), 60);
  EXPECT_EQ(j["aim_frames"].get<int>(), 60);
  EXPECT_LT(j["max_aim_error_deg"].get<double>(), 0.05);
  // The hand holds the target at full weight for 25 frames, not all of them (the target also
  // flies out of reach and the weight fades); on every one of them the wrist of the final model
  // matrices is on its target (measured under 1e-5 m).
  EXPECT_GE(j["reach_frames"].get<int>(), 24);
  EXPECT_LE(j["reach_frames"].get<int>(), 26);
  EXPECT_LT(j["max_reach_error_m"].get<double>(), 1e-4);
  // The hills took the pelvis down (by 7.7 cm) for the lower foot.
  EXPECT_LT(j["pelvis_drop_min_m"].get<double>(), -0.07);
  EXPECT_EQ(j["video"].get<std::string>(), "");
  const fs::path sheet = tmp / "demo_ik.png";
  EXPECT_EQ(j["sheet"].get<std::string>(), sheet.string());

  // The contact sheet: 12 frames of 80x45 in 4 columns and 3 rows with 2-pixel borders; every
  // cell shows the terrain (green), the character's shirt (light blue) and is not flat.
  auto picture = anima::image::read_png(sheet);
  ASSERT_TRUE(picture) << picture.error().message();
  const int w = picture->width, h = picture->height;
  const std::uint8_t* pixels = picture->rgba8.data();
  EXPECT_EQ(w, 4 * 80 + 5 * 2);
  EXPECT_EQ(h, 3 * 45 + 4 * 2);
  for (int cell = 0; cell < 12 && w == 330 && h == 143; ++cell) {
    const int x0 = 2 + (cell % 4) * 82, y0 = 2 + (cell / 4) * 47;
    int green = 0, blue = 0;
    double sum = 0.0, sum2 = 0.0;
    for (int y = y0; y < y0 + 45; ++y)
      for (int x = x0; x < x0 + 80; ++x) {
        const std::uint8_t* p = pixels + (static_cast<std::size_t>(y) * w + x) * 4;
        green += p[1] > p[0] + 10 && p[1] > p[2] + 10;
        blue += p[2] > p[0] + 40 && p[2] > p[1] + 10;
        const double l = 0.3 * p[0] + 0.59 * p[1] + 0.11 * p[2];
        sum += l;
        sum2 += l * l;
      }
    const double mean = sum / (80 * 45), sd = std::sqrt(std::max(0.0, sum2 / (80 * 45) - mean * mean));
    SCOPED_TRACE("cell " + std::to_string(cell));
    EXPECT_GT(green, 80 * 45 / 4);  // 44-58% measured
    EXPECT_GT(blue, 10);            // 33-56 pixels (the sky is grey-blue, not counted)
    EXPECT_GT(sd, 5.0);             // 9-15 levels of luminance; a blank cell has 0
  }

  // Help, and bad input: a message and exit 1, nothing written.
  const ToolRun help = run_anima("demo ik --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("Examples"), std::string::npos);
  const fs::path bad = tmp / "bad";
  for (const char* args : {"--size 12x9", "--size 320", "--seconds 0", "--fps 0"}) {
    const ToolRun e = run_anima(std::string("demo ik --no-video ") + args + " --out " + quote(bad.string()));
    EXPECT_EQ(e.exit_code, 1) << args;
    EXPECT_NE(e.err.find("anima: "), std::string::npos) << args << ": " << e.err;
    EXPECT_FALSE(fs::exists(bad / "demo_ik.png")) << args;
  }
  fs::remove_all(tmp);
}

TEST(Cli, RagdollJsonListsBodiesAndJointsOfAHumanoid) {
  const ToolRun r = run_anima("ragdoll --procedural --mass 80 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["bodies"].size(), 16u);
  ASSERT_EQ(j["joints"].size(), 15u);
  double mass = 0.0;
  int capsules = 0;
  for (const auto& b : j["bodies"]) {
    mass += b["mass"].get<double>();
    const bool capsule = b["shape"] == "capsule";
    capsules += capsule;
    EXPECT_EQ(b["size"].size(), capsule ? 2u : 3u);
    EXPECT_GT(b["vertices"].get<int>(), 0);  // fitted to the skin
  }
  EXPECT_NEAR(mass, 80.0, 1e-2);
  EXPECT_EQ(capsules, 9);  // 8 limb segments + the head
  int hinges = 0;
  for (const auto& jt : j["joints"]) {
    if (jt["type"] == "hinge") {
      ++hinges;
      EXPECT_TRUE(jt["child"] == "lower_leg_l" || jt["child"] == "lower_leg_r" || jt["child"] == "lower_arm_l" || jt["child"] == "lower_arm_r") << jt.dump();
      EXPECT_GT(jt["limits"]["max_deg"].get<double>(), 90.0);
    } else {
      EXPECT_EQ(jt["type"], "cone_twist");
      EXPECT_GT(jt["limits"]["swing1_deg"].get<double>(), 0.0);
    }
  }
  EXPECT_EQ(hinges, 4);
  EXPECT_EQ(j["bodies"][0]["bone"], "hips");
  EXPECT_EQ(j["bodies"][0]["part"], "pelvis");
}

TEST(Cli, RagdollOfImportedRigsAndItsErrors) {
  auto dir = anima::test::assets_dir();
  if (!dir) GTEST_SKIP() << "sample assets not found (ANIMA_ASSETS_DIR)";
  // CesiumMan's joints are node_N: found by their place in the hierarchy.
  ToolRun r = run_anima("ragdoll " + quote((*dir / "gltf" / "CesiumMan.gltf").string()) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["bodies"].size(), 16u);
  EXPECT_EQ(j["bodies"][0]["bone"], "node_2");
  // A parts file overrides a part; a bad one is a clear error.
  const fs::path parts = fs::temp_directory_path() / ("anima_parts_" + std::to_string(::getpid()) + ".json");
  std::ofstream(parts) << R"({"head": "Neck"})";
  r = run_anima("ragdoll " + quote((*dir / "fbx" / "pab" / "skeleton.fbx").string()) + " --parts " + quote(parts.string()) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  bool neck_head = false;
  for (const auto& b : j["bodies"]) neck_head |= b["part"] == "head" && b["bone"] == "Neck";
  EXPECT_TRUE(neck_head);
  std::ofstream(parts) << R"({"head": "Skull"})";
  r = run_anima("ragdoll " + quote((*dir / "fbx" / "pab" / "skeleton.fbx").string()) + " --parts " + quote(parts.string()));
  expect_clean_failure(r, "skeleton.fbx");
  EXPECT_NE(r.err.find("no joint named 'Skull'"), std::string::npos) << r.err;
  std::ofstream(parts) << "{not json";
  r = run_anima("ragdoll --procedural --parts " + quote(parts.string()));
  expect_clean_failure(r, parts.string());
  fs::remove(parts);
  // Not a humanoid: says so.
  r = run_anima("ragdoll " + quote((*dir / "x" / "anim_test.x").string()));
  expect_clean_failure(r, "anim_test.x");
  EXPECT_NE(r.err.find("not a humanoid skeleton"), std::string::npos) << r.err;
  EXPECT_NE(run_anima("ragdoll").exit_code, 0);
}

TEST(Cli, CompressReportsARatioWithinTheBound) {
  ANIMA_REQUIRE_ASSET(path, "gltf/CesiumMan.gltf");
  const ToolRun r = run_anima("compress " + quote(path.string()) + " --error-cm 0.01 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_LE(j[0]["max_error_cm"].get<double>(), 0.01);
  EXPECT_GT(j[0]["ratio"].get<double>(), 3.0);
  EXPECT_LT(j[0]["compressed_bytes"].get<double>(), j[0]["raw_bytes"].get<double>());
  // A looser bound compresses at least as well.
  const auto loose = nlohmann::json::parse(run_anima("compress " + quote(path.string()) + " --error-cm 0.1 --json").out);
  EXPECT_GE(loose[0]["ratio"].get<double>(), j[0]["ratio"].get<double>());
  EXPECT_EQ(run_anima("compress " + quote(path.string()) + " --error-cm nan").exit_code, 1);
}


// Section `type` of a written .anima file: (offset, size), read from the table as docs/FORMAT.md
// lays it out; {0, 0} when absent.
std::pair<std::uint64_t, std::uint64_t> anima_section(const std::vector<std::uint8_t>& b, std::uint32_t type) {
  auto get32 = [&](std::size_t at) { std::uint32_t v; std::memcpy(&v, b.data() + at, 4); return v; };
  auto get64 = [&](std::size_t at) { std::uint64_t v; std::memcpy(&v, b.data() + at, 8); return v; };
  if (b.size() < 48) return {0, 0};
  const std::size_t n = get32(16);
  for (std::size_t i = 0; i < n && 48 + 32 * (i + 1) <= b.size(); ++i)
    if (get32(48 + 32 * i) == type) return {get64(48 + 32 * i + 8), get64(48 + 32 * i + 16)};
  return {0, 0};
}

TEST(Cli, CompressOutWritesAnAnimaFileThatSamplesLikeTheSource) {
  ANIMA_REQUIRE_ASSET(path, "gltf/CesiumMan.gltf");
  const fs::path tmp = fs::temp_directory_path() / ("anima_cli_compress_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  const fs::path out = tmp / "cesium.anima";
  const ToolRun r = run_anima("compress " + quote(path.string()) + " --error-cm 0.01 --packed --out " +
                              quote(out.string()) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = nlohmann::json::parse(r.out);
  ASSERT_EQ(report.size(), 1u);
  ASSERT_TRUE(fs::exists(out));
  EXPECT_EQ(report[0]["out_bytes"].get<std::uint64_t>(), fs::file_size(out));
  EXPECT_EQ(fs::file_size(out) % 16, 0u);

  // info lists what was stored: no raw clips by default, one compressed and one packed clip.
  const ToolRun info = run_anima("info --json " + quote(out.string()));
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const auto j = nlohmann::json::parse(info.out);
  EXPECT_EQ(j["skeleton"]["joint_count"], 19);
  EXPECT_EQ(j["meshes"].size(), 1u);
  EXPECT_EQ(j["clips"].size(), 0u);
  ASSERT_EQ(j["compressed_clips"].size(), 1u);
  ASSERT_EQ(j["packed_clips"].size(), 1u);
  const auto& c = j["compressed_clips"][0];
  EXPECT_EQ(c["name"], report[0]["clip"]);
  EXPECT_EQ(c["samples"], report[0]["samples"]);
  EXPECT_EQ(c["bytes"], report[0]["compressed_bytes"]);
  EXPECT_NEAR(c["duration_s"].get<double>(), 2.0, 0.05);
  EXPECT_EQ(j["packed_clips"][0]["bytes"], report[0]["packed_bytes"]);
  EXPECT_EQ(j["packed_clips"][0]["samples"], report[0]["samples"]);
  const ToolRun text = run_anima("info " + quote(out.string()));
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("compressed clips: 1"), std::string::npos) << text.out;

  // The stored clips pose the character as the raw source does, within the 0.01 cm bound
  // (CesiumMan is in metres: 1e-4 m, plus float noise).
  for (const char* t : {"0", "0.7", "1.9"}) {
    SCOPED_TRACE(std::string("time ") + t);
    const auto raw = nlohmann::json::parse(run_anima("pose " + quote(path.string()) + " --time " + t + " --json").out);
    for (const char* form : {"--compressed", "--packed"}) {
      const ToolRun p = run_anima("pose " + quote(out.string()) + " " + form + " --time " + t + " --json");
      ASSERT_EQ(p.exit_code, 0) << p.err;
      const auto pj = nlohmann::json::parse(p.out);
      ASSERT_EQ(pj["joints"].size(), raw["joints"].size());
      double worst = 0.0;
      for (std::size_t i = 0; i < raw["joints"].size(); ++i)
        for (int k = 0; k < 3; ++k)
          worst = std::max(worst, std::abs(pj["joints"][i]["translation"][k].get<double>() -
                                           raw["joints"][i]["translation"][k].get<double>()));
      EXPECT_LT(worst, 1.5e-4) << form;
    }
  }
  // The raw source has no compressed clips; the written file has no raw ones, so a plain pose
  // samples its compressed clip (PoseWithoutRawClips...).
  expect_clean_failure(run_anima("pose " + quote(path.string()) + " --compressed --time 0"), "CesiumMan.gltf");
  const ToolRun stand_in = run_anima("pose " + quote(out.string()) + " --time 0");
  EXPECT_EQ(stand_in.exit_code, 0) << stand_in.err;
  EXPECT_NE(stand_in.err.find("no raw clips; sampling compressed clip"), std::string::npos) << stand_in.err;

  // --keep-raw keeps the raw clip beside the compressed one.
  const fs::path with_raw = tmp / "with_raw.anima";
  ASSERT_EQ(run_anima("compress " + quote(path.string()) + " --keep-raw --out " + quote(with_raw.string())).exit_code, 0);
  const auto jr = nlohmann::json::parse(run_anima("info --json " + quote(with_raw.string())).out);
  EXPECT_EQ(jr["clips"].size(), 1u);
  EXPECT_EQ(jr["compressed_clips"].size(), 1u);
  EXPECT_EQ(jr["packed_clips"].size(), 0u);

  // A flipped byte inside the compressed block is reported, naming the file and the block.
  auto bytes = anima::read_file(out);
  ASSERT_TRUE(bytes.has_value());
  const auto [off, size] = anima_section(*bytes, 13);
  ASSERT_GT(size, 0u);
  (*bytes)[off + size / 2] ^= 0x20;
  const fs::path bad = tmp / "bad.anima";
  ASSERT_TRUE(anima::write_file_atomic(bad, *bytes).has_value());
  const ToolRun broken = run_anima("info " + quote(bad.string()));
  expect_clean_failure(broken, bad.string());
  EXPECT_NE(broken.err.find("compressed_clip"), std::string::npos) << broken.err;

  // Usage errors exit 2, bad values and inputs exit 1; none of them writes a file.
  const fs::path never = tmp / "never.anima";
  EXPECT_EQ(run_anima("compress " + quote(path.string()) + " --packed").exit_code, 2);
  EXPECT_EQ(run_anima("compress " + quote(path.string()) + " --keep-raw").exit_code, 2);
  EXPECT_EQ(run_anima("compress " + quote(path.string()) + " --out " + quote((tmp / "x.glb").string())).exit_code, 1);
  EXPECT_FALSE(fs::exists(tmp / "x.glb"));
  EXPECT_EQ(run_anima("compress " + quote(path.string()) + " --error-cm nan --out " + quote(never.string())).exit_code, 1);
  expect_clean_failure(run_anima("compress /nonexistent/y.gltf --out " + quote(never.string())), "y.gltf");
  EXPECT_FALSE(fs::exists(never));
  fs::remove_all(tmp);
}

// Largest difference between the joint translations of two `pose --json` outputs.
double max_translation_difference(const nlohmann::json& a, const nlohmann::json& b) {
  EXPECT_EQ(a["joints"].size(), b["joints"].size());
  double worst = 0.0;
  for (std::size_t i = 0; i < std::min(a["joints"].size(), b["joints"].size()); ++i)
    for (int k = 0; k < 3; ++k)
      worst = std::max(worst, std::abs(a["joints"][i]["translation"][k].get<double>() - b["joints"][i]["translation"][k].get<double>()));
  return worst;
}

// An .anima file holding only compressed (or only packed) clips: pose samples what it has, says
// so in one line on stderr, and --clip chooses among those clips.
TEST(Cli, PoseWithoutRawClipsSamplesTheCompressedOrPackedOnes) {
  ANIMA_REQUIRE_ASSET(path, "gltf/CesiumMan.gltf");
  const fs::path tmp = fs::temp_directory_path() / ("anima_cli_pose_blocks_" + std::to_string(::getpid()));
  fs::create_directories(tmp);
  // Two raw clips: CesiumMan's walk, and the same walk twice as fast, named "fast".
  auto asset = anima::importers::load(path);
  ASSERT_TRUE(asset.has_value()) << asset.error().message();
  ASSERT_EQ(asset->clips.size(), 1u);
  const std::string walk = asset->clips[0].name;
  anima::Clip fast = asset->clips[0];
  fast.name = "fast";
  fast.duration_s *= 0.5f;
  for (anima::JointTrack& t : fast.joints) {
    for (float& x : t.translation.times) x *= 0.5f;
    for (float& x : t.rotation.times) x *= 0.5f;
    for (float& x : t.scale.times) x *= 0.5f;
  }
  asset->clips.push_back(fast);
  const fs::path raw = tmp / "raw.anima", comp = tmp / "compressed.anima", packed = tmp / "packed.anima";
  ASSERT_TRUE(anima::format::save_anima(*asset, raw).has_value());
  // compress --out leaves the raw clips out (without --keep-raw); a packed-only file is written
  // through the API (the tool always stores the compressed clips).
  const ToolRun c = run_anima("compress " + quote(raw.string()) + " --all --packed --error-cm 0.01 --out " + quote(comp.string()));
  ASSERT_EQ(c.exit_code, 0) << c.err;
  auto file = anima::format::load_anima_file(comp);
  ASSERT_TRUE(file.has_value()) << file.error().message();
  EXPECT_TRUE(file->asset.clips.empty());
  ASSERT_EQ(file->compressed.size(), 2u);
  ASSERT_EQ(file->packed.size(), 2u);
  ASSERT_TRUE(anima::format::save_anima(file->asset, {}, file->packed, packed).has_value());

  auto pose = [&](const fs::path& f, const std::string& args, std::string* err = nullptr) {
    const ToolRun r = run_anima("pose " + quote(f.string()) + " " + args + " --json");
    EXPECT_EQ(r.exit_code, 0) << args << ": " << r.err;
    if (err) *err = r.err;
    return r.exit_code == 0 ? nlohmann::json::parse(r.out) : nlohmann::json::object();
  };
  for (const char* t : {"0.4", "0.7"}) {
    for (const auto& [selector, name] : std::vector<std::pair<std::string, std::string>>{{"", walk}, {"fast", "fast"}, {"1", "fast"}, {"0", walk}}) {
      const std::string clip = selector.empty() ? "" : " --clip " + selector;
      SCOPED_TRACE(std::string("time ") + t + clip);
      const auto want = pose(raw, "--clip " + name + " --time " + t);
      for (const auto& [f, form] : {std::pair{comp, std::string("compressed")}, std::pair{packed, std::string("packed")}}) {
        std::string err;
        const auto got = pose(f, "--time " + std::string(t) + clip, &err);
        EXPECT_EQ(err, "anima: " + f.string() + ": no raw clips; sampling " + form + " clip '" + name + "'\n");
        EXPECT_EQ(got.value("clip", ""), name);
        // Exactly what --compressed / --packed sample, and the raw clip within the 0.01 cm bound
        // (metres: 1e-4, plus float noise).
        const auto explicit_form = pose(comp, "--" + form + " --time " + std::string(t) + clip);
        EXPECT_EQ(got["joints"], explicit_form["joints"]) << form;
        EXPECT_LT(max_translation_difference(got, want), 1.5e-4) << form;
      }
    }
    // The two clips differ at this time by far more than the bound: --clip did choose.
    EXPECT_GT(max_translation_difference(pose(comp, "--time " + std::string(t)), pose(comp, "--clip fast --time " + std::string(t))), 0.01);
  }
  // An unknown clip lists the file's compressed clips; a file without any clip still says so.
  const ToolRun unknown = run_anima("pose " + quote(comp.string()) + " --clip nope --time 0");
  expect_clean_failure(unknown, comp.string());
  EXPECT_NE(unknown.err.find("no compressed clip 'nope' (compressed clips: 0 '" + walk + "', 1 'fast')"), std::string::npos) << unknown.err;
  asset->clips.clear();
  const fs::path none = tmp / "none.anima";
  ASSERT_TRUE(anima::format::save_anima(*asset, none).has_value());
  const ToolRun empty = run_anima("pose " + quote(none.string()) + " --time 0");
  expect_clean_failure(empty, none.string());
  EXPECT_NE(empty.err.find("has no clips"), std::string::npos) << empty.err;
  fs::remove_all(tmp);
}

// The face demo end to end: espeak-ng speaks, lip-sync aligns the text, the controller drives the
// procedural head; what the morph did to the mesh is measured.
TEST(Cli, DemoFaceShutsTheLipsOnEveryClosureAndOpensThemWide) {
  const fs::path tmp = fs::temp_directory_path() / ("anima_cli_demo_face_" + std::to_string(::getpid()));
  const ToolRun r = run_anima("demo face --text 'Bob bought a big map.' --size 192x108 --no-video --json --out " + quote(tmp.string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  // As long as the speech plus a second, at 30 frames a second.
  EXPECT_EQ(j["frames"].get<int>(), int(std::lround((j["speech_s"].get<double>() + 1.0) * 30.0)));
  EXPECT_EQ(j["method"], "aligned");
  // B, b, b, m, p: five closures, each shown with the lips together in at least one frame
  // (measured -0.07 mm: pressed); the "o" of Bob and the "a" of map open them by centimetres.
  EXPECT_GE(j["closed_cues"].get<int>(), 4);
  EXPECT_LT(j["closed_lip_gap_max_m"].get<double>(), 0.001);
  EXPECT_GE(j["open_cues"].get<int>(), 1);
  EXPECT_GT(j["open_lip_gap_min_m"].get<double>(), 0.012);
  // Eyes open between blinks (measured 12 mm in the middle), the smile of the emotion track.
  EXPECT_GT(j["open_lid_gap_max_m"].get<double>(), 0.008);
  EXPECT_LT(j["open_lid_gap_max_m"].get<double>(), 0.016);
  EXPECT_GT(j["max_smile"].get<double>(), 0.5);
  // The wrinkle map follows: smile lines on both sides with the smiles, forehead lines with the
  // surprise's raised brows, no frown lines (no emotion lowers the brows).
  EXPECT_GT(j["max_wrinkles"]["smile_l"].get<double>(), 0.5);
  EXPECT_GT(j["max_wrinkles"]["smile_r"].get<double>(), 0.5);
  EXPECT_GT(j["max_wrinkles"]["forehead"].get<double>(), 0.5);
  EXPECT_LT(j["max_wrinkles"]["brows"].get<double>(), 0.05);
  EXPECT_EQ(j["emotion_changes"].get<int>(), 3);
  EXPECT_TRUE(fs::exists(j["sheet"].get<std::string>()));
  EXPECT_TRUE(fs::exists(j["sound"].get<std::string>()));
  fs::remove_all(tmp);
  // Nothing to say, an unknown voice: clear errors.
  ToolRun e = run_anima("demo face --text ' ... ' --no-video --out " + quote(tmp.string()));
  EXPECT_EQ(e.exit_code, 1);
  EXPECT_NE(e.err.find("--text has no words"), std::string::npos) << e.err;
  e = run_anima("demo face --voice xx-nope --no-video --out " + quote(tmp.string()));
  EXPECT_EQ(e.exit_code, 1);
  EXPECT_NE(e.err.find("no voice 'xx-nope'"), std::string::npos) << e.err;
  fs::remove_all(tmp);
}

TEST(Cli, LipsyncWritesRhubarbJsonFromSpeech) {
  const fs::path dir = fs::temp_directory_path() / ("anima_cli_lipsync_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string text = "Bob ate my apple pie, and then he went home to sleep.";
  auto spoken = anima::lipsync::speak(text);
  ASSERT_TRUE(spoken.has_value()) << spoken.error().message();
  const fs::path wav = dir / "line.wav";
  ASSERT_TRUE(anima::lipsync::write_wav(wav, spoken->audio, anima::lipsync::SampleFormat::kPcm24, 2).has_value());
  const fs::path out = dir / "line.json";
  ToolRun r = run_anima("lipsync " + quote(wav.string()) + " --dialog " + quote(text) + " --format json --out " + quote(out.string()) +
                        " --visemes " + quote((dir / "visemes.json").string()));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("(aligned)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("100%"), std::string::npos) << r.err;  // progress
  std::ifstream in(out);
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["metadata"]["soundFile"], "line.wav");
  EXPECT_NEAR(j["metadata"]["duration"].get<double>(), spoken->audio.duration_s(), 0.01);
  const auto& cues = j["mouthCues"];
  ASSERT_GT(cues.size(), 10u);
  EXPECT_DOUBLE_EQ(cues.front()["start"].get<double>(), 0.0);
  EXPECT_NEAR(cues.back()["end"].get<double>(), spoken->audio.duration_s(), 0.01);
  // "Bob", "my", "apple pie", "home": closed lips (7 cues measured, alone and in the suite; a
  // closure lost fails); the first within the first B's 60 ms of "Bob".
  int closed = 0;
  for (const auto& c : cues) closed += c["value"] == "A";
  std::printf("[ lipsync  ] %d closed-lips cues\n", closed);
  EXPECT_GE(closed, 7);
  EXPECT_EQ(cues.front()["value"], "A");
  std::ifstream vin(dir / "visemes.json");
  const auto v = nlohmann::json::parse(vin);
  EXPECT_EQ(v["visemes"][1], "PP");
  EXPECT_NEAR(double(v["frames"].size()), spoken->audio.duration_s() * 100.0, 2.0);
  // Without the dialog (recognized) and without a model (amplitude, said on stderr): TSV on stdout.
  r = run_anima("lipsync " + quote(wav.string()) + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, 5), "0.00\t");
  r = run_anima("lipsync " + quote(wav.string()) + " --model /nonexistent --format xml");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("using the amplitude mode"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("<rhubarbResult>"), std::string::npos);
  // A dialog without words cannot be aligned: auto recognizes instead and says so; asked for,
  // alignment fails.
  r = run_anima("lipsync " + quote(wav.string()) + " --dialog ' ... ' --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("the transcript has no words: recognizing without it"), std::string::npos) << r.err;
  r = run_anima("lipsync " + quote(wav.string()) + " --dialog ' ... ' --method aligned --quiet");
  EXPECT_EQ(r.exit_code, 1);
  // Asked for explicitly, a missing model is an error; so is a file that is not audio, and an
  // output folder that does not exist (nothing written).
  r = run_anima("lipsync " + quote(wav.string()) + " --method recognized --model /nonexistent");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("/nonexistent/en-us"), std::string::npos) << r.err;
  const fs::path bad = dir / "bad.wav";
  std::ofstream(bad) << "RIFF but not really";
  r = run_anima("lipsync " + quote(bad.string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("bad.wav: not audio"), std::string::npos) << r.err;
  r = run_anima("lipsync " + quote(wav.string()) + " --out " + quote((dir / "missing" / "x.tsv").string()));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_FALSE(fs::exists(dir / "missing"));
  // A long pause (3 s of silence between two takes) comes out as one rest cue; --split-pause
  // takes a number of seconds, not a negative one.
  anima::lipsync::Audio twice = spoken->audio;
  twice.samples.insert(twice.samples.end(), std::size_t(3 * twice.sample_rate), 0.0f);
  twice.samples.insert(twice.samples.end(), spoken->audio.samples.begin(), spoken->audio.samples.end());
  const fs::path long_wav = dir / "twice.wav";
  ASSERT_TRUE(anima::lipsync::write_wav(long_wav, twice, anima::lipsync::SampleFormat::kPcm16, 1).has_value());
  for (const char* split : {"", " --split-pause 0"}) {
    r = run_anima("lipsync " + quote(long_wav.string()) + " --quiet" + split);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto track = anima::lipsync::parse_tsv(r.out, "stdout");
    ASSERT_TRUE(track.has_value()) << r.out;
    double longest_rest = 0.0;
    for (const auto& c : track->cues)
      if (c.shape == anima::lipsync::MouthShape::kX) longest_rest = std::max(longest_rest, c.end_s - c.start_s);
    EXPECT_GT(longest_rest, 2.5) << split;
  }
  r = run_anima("lipsync " + quote(long_wav.string()) + " --split-pause -1");
  EXPECT_NE(r.exit_code, 0);
  fs::remove_all(dir);
}

}  // namespace
