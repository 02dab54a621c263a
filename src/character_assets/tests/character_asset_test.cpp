// Character types from description files: the procedural humanoid written out as files (a mesh
// file, an animation file, a graph file) and loaded back; the pab mocap rig (FBX, centimetres,
// animation files apart from the mesh) driven by the same kind of graph; mistakes by field.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <string>

#include "anima/character/character_json.h"
#include "anima/character/course.h"
#include "anima/character_assets/character_asset.h"
#include "anima/format/anima_file.h"
#include "anima/procedural/humanoid.h"
#include "anima/test/test_support.h"

namespace anima::character {
namespace {

void write(const std::filesystem::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
}

// Two blend-space samples on "speed" and an idle.
std::string graph_json(const char* idle, const char* walk, float walk_x, const char* run, float run_x) {
  return std::string(R"({"parameters": [{"name": "speed", "type": "float"}, {"name": "walk_rate", "type": "float", "default": 1}],
  "machines": [{"name": "locomotion", "states": [
    {"name": "idle", "clip": ")") + idle + R"("},
    {"name": "move", "blend1d": {"parameter": "speed", "samples": [{"clip": ")" + walk + R"(", "x": )" + std::to_string(walk_x) +
         R"(}, {"clip": ")" + run + R"(", "x": )" + std::to_string(run_x) + R"(}]}, "speed_parameter": "walk_rate"}],
    "transitions": [{"from": "idle", "to": "move", "duration": 0.2, "when": [{"parameter": "speed", "op": ">", "value": 0.05}]},
                    {"from": "move", "to": "idle", "duration": 0.25, "when": [{"parameter": "speed", "op": "<", "value": 0.05}]}]}],
  "layers": [{"name": "base", "machine": "locomotion"}]})";
}

// The procedural humanoid as files: the body with its clips (walk, run, ...) in
// humanoid.anima, the walk again (as "stroll") in an animation file of its own, a graph.
struct ProceduralFiles {
  test::TempDir dir;
  std::filesystem::path description;
  float walk_mps = 0.0f, run_mps = 0.0f;
  std::string idle;  // the mesh file's first clip, the graph's idle
};
std::unique_ptr<ProceduralFiles> write_procedural(const std::string& extra = "") {
  auto owned = std::make_unique<ProceduralFiles>();
  ProceduralFiles& f = *owned;
  Asset body = procedural::make_humanoid().value();
  EXPECT_TRUE(format::save_anima(body, f.dir.path / "humanoid.anima"));
  const auto walk = procedural::make_locomotion_cycle(procedural::Gait::kWalk).value();
  const auto run = procedural::make_locomotion_cycle(procedural::Gait::kRun).value();
  f.walk_mps = walk.speed_mps;
  f.run_mps = run.speed_mps;
  Asset anim;
  anim.skeleton = body.skeleton;
  anim.clips = {walk.clip};
  EXPECT_TRUE(format::save_anima(anim, f.dir.path / "stroll.anima"));
  f.idle = body.clips[0].name;
  write(f.dir.path / "humanoid.graph.json", graph_json(f.idle.c_str(), "stroll", walk.speed_mps, "run", run.speed_mps));
  f.description = f.dir.path / "humanoid.character.json";
  write(f.description, R"({"name": "procedural", "mesh": "humanoid.anima", "root_joint": "root",
    "animations": [{"file": "stroll.anima", "as": "stroll"}],
    "graph": "humanoid.graph.json",
    "locomotion": {"walk_clip": "stroll", "run_clip": "run"},
    "ik": {"legs": {"left": ["upper_leg_l", "lower_leg_l", "foot_l", "toe_l"], "right": ["upper_leg_r", "lower_leg_r", "foot_r", "toe_r"]},
           "look_at": {"chain": [{"joint": "neck", "share": 0.4}, {"joint": "head", "share": 0.6}], "max_yaw_deg": 60}})" +
                           extra + "}");
  return owned;
}

TEST(CharacterAsset, TheProceduralHumanoidLoadsFromFilesAndRuns) {
  const auto owned = write_procedural();
  const ProceduralFiles& files = *owned;
  auto type = CharacterAsset::load_file(files.description);
  ASSERT_TRUE(type) << type.error().message();
  const CharacterAsset& c = **type;
  EXPECT_EQ(c.description().name, "procedural");
  EXPECT_EQ(c.skeleton().joint_count(), procedural::make_humanoid_skeleton().joint_count());
  // The mesh file's own clips, and the stroll bound from its own file by name.
  const LoadedClipInfo* stroll = nullptr;
  for (const LoadedClipInfo& i : c.clip_info())
    if (i.name == "stroll") stroll = &i;
  ASSERT_NE(stroll, nullptr);
  EXPECT_EQ(stroll->matched_joints, c.skeleton().joint_count());
  EXPECT_NEAR(stroll->root_speed_mps, files.walk_mps, 0.01f * files.walk_mps);
  EXPECT_GE(stroll->sync_markers, 2u);  // a left and a right touch-down found
  EXPECT_GT(c.clip_info().size(), 2u);
  // The setup: speeds measured from the clips, the legs.
  EXPECT_NEAR(c.setup().walk_clip_mps, files.walk_mps, 0.01f * files.walk_mps);
  EXPECT_NEAR(c.setup().locomotion.gait.run_mps, files.run_mps, 0.01f * files.run_mps);
  EXPECT_EQ(c.setup().legs[0].ankle, c.skeleton().find("foot_l"));
  EXPECT_EQ(c.foot_points()[3], c.skeleton().find("toe_r"));
  ASSERT_EQ(c.setup().look_at.chain_size, 2u);
  EXPECT_EQ(c.setup().look_at.chain[1].joint, c.skeleton().find("head"));
  EXPECT_NEAR(c.setup().look_at.max_yaw, 60.0f * 3.14159265f / 180.0f, 1e-5f);
  // It drives: the built-in course's timings hold on the loaded type as on the built-in one.
  CourseSetup run;
  run.character = &c.setup();
  for (int i = 0; i < 4; ++i) run.feet[i] = c.foot_points()[static_cast<std::size_t>(i)];
  auto m = run_course(run, default_course());
  ASSERT_TRUE(m) << m.error().message();
  EXPECT_GT(m->time_to_90pct_run_s, 0.0f);
  EXPECT_LT(m->time_to_90pct_run_s, 0.35f);
  EXPECT_LT(m->stop_time_s, 0.6f);
  EXPECT_LT(m->capsule_pose_gap_cm, 0.01f);
}

TEST(CharacterAsset, LevelsOfDetailSimplifyTheMeshes) {
  const auto owned = write_procedural(R"(, "lods": [{"screen_height": 0.4}, {"screen_height": 0.1, "triangle_ratio": 0.25, "update_every": 2}])");
  auto type = CharacterAsset::load_file(owned->description);
  ASSERT_TRUE(type) << type.error().message();
  const CharacterAsset& c = **type;
  ASSERT_EQ(c.lod_meshes().size(), 2u);
  ASSERT_EQ(c.lod_screen_heights().size(), 2u);
  const std::size_t full = c.mesh().meshes[0].triangle_count();
  EXPECT_EQ(c.lod_meshes()[0][0].triangle_count(), full);
  const std::size_t far = c.lod_meshes()[1][0].triangle_count();
  EXPECT_LT(far, full * 0.27);
  EXPECT_GT(far, full * 0.2);
  EXPECT_LT(c.lod_meshes()[1][0].vertex_count(), c.mesh().meshes[0].vertex_count() / 2);
}

TEST(CharacterAsset, NamesTheFilesDoNotHaveAreReportedByField) {
  struct Case {
    const char* extra;  // appended to the description
    const char* where;
    const char* what;
  };
  // Each adds a field the working description lacks.
  const Case cases[] = {
      {R"(, "face": {"mesh": "nose"})", "face.mesh", "no mesh 'nose'"},
      {R"(, "face": {"mesh": "humanoid_body"})", "face.mesh", "no morph targets"},
      {R"(, "ragdoll": {"parts": "missing.json"})", "ragdoll.parts", "no file"},
      {R"(, "lods": [{"screen_height": 0.2, "bone_depth": 99}])", "lods[0].bone_depth", "deeper than the skeleton"},
  };
  for (const Case& k : cases) {
    const auto owned = write_procedural(k.extra);
    const ProceduralFiles& files = *owned;
    auto type = CharacterAsset::load_file(files.description);
    ASSERT_FALSE(type) << k.extra;
    EXPECT_EQ(type.error().file, files.description.string());
    EXPECT_EQ(type.error().where, k.where) << type.error().message();
    EXPECT_NE(type.error().what.find(k.what), std::string::npos) << type.error().message();
  }
  // Fields of the working description changed in place.
  const auto owned = write_procedural();
  const ProceduralFiles& files = *owned;
  auto base = read_character_file(files.description).value();
  auto expect = [&](CharacterDescription d, const std::string& where, const std::string& what, const std::string& file = "") {
    auto type = CharacterAsset::load(d);
    ASSERT_FALSE(type) << where;
    EXPECT_EQ(type.error().where, where) << type.error().message();
    EXPECT_NE(type.error().what.find(what), std::string::npos) << type.error().message();
    if (!file.empty()) {
      EXPECT_NE(type.error().file.find(file), std::string::npos) << type.error().message();
    }
  };
  CharacterDescription d = base;
  d.legs[0][2] = "ankle_l";
  expect(d, "ik.legs.left[2]", "no joint 'ankle_l'");
  d = base;
  d.legs[1] = {"upper_leg_r", "foot_r", "lower_leg_r", "toe_r"};  // out of order
  expect(d, "ik.legs", "ancestor");
  d = base;
  d.animations[0].clips[0].from = "walkies";
  expect(d, "animations[0].clips[0].from", "no clip 'walkies'");
  d = base;
  d.walk_clip = "jog";
  expect(d, "locomotion.walk_clip", "no clip 'jog'");
  d = base;
  d.root_joint = "pelvis";
  expect(d, "root_joint", "no joint 'pelvis'");
  d = base;
  d.root_joint = "hips";  // the procedural root is "root", under the hips: the hips' track stays in place
  expect(d, "locomotion.walk_clip", "does not move its root");
  d = base;
  d.animations[0].clips[0].as = "run";  // the mesh file has a run already
  expect(d, "animations[0].as", "a second clip named 'run'");
  d = base;
  d.mesh = files.dir.path / "nobody.glb";
  auto missing = CharacterAsset::load(d);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().file.find("nobody.glb"), std::string::npos) << missing.error().message();
  // The graph's own errors: in the graph file, by its JSON path.
  write(files.dir.path / "bad.graph.json", graph_json(files.idle.c_str(), "stroll", 1.0f, "sprint", 3.0f));
  d = base;
  d.graph = files.dir.path / "bad.graph.json";
  auto bad = CharacterAsset::load(d);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().file.find("bad.graph.json"), std::string::npos) << bad.error().message();
  EXPECT_NE(bad.error().where.find("samples[1].clip"), std::string::npos) << bad.error().message();
}

// The pab rig (a Biped with Mixamo-style names, FBX in centimetres) with its walk, jog and crossarms in
// files of their own, on the same kind of graph.
TEST(CharacterAsset, ThePabMocapRigLoadsInMetresAndRuns) {
  const auto skeleton = test::asset("fbx/pab/skeleton.fbx");
  if (!skeleton) GTEST_SKIP() << test::why_unavailable("fbx/pab/skeleton.fbx");
  test::TempDir dir;
  const std::filesystem::path pab = skeleton->parent_path();
  write(dir.path / "pab.graph.json", graph_json("idle", "walk", 1.2f, "jog", 3.0f));
  write(dir.path / "pab.character.json", R"({"name": "pab", "mesh": ")" + skeleton->string() + R"(", "root_joint": "Hips",
    "animations": [{"file": ")" + (pab / "walk.fbx").string() + R"(", "as": "walk"},
                   {"file": ")" + (pab / "jog.fbx").string() + R"(", "as": "jog"},
                   {"file": ")" + (pab / "crossarms.fbx").string() + R"(", "as": "idle"}],
    "graph": "pab.graph.json",
    "locomotion": {"walk_clip": "walk", "run_clip": "jog", "gait": {"walk_max_mps": 1.4}},
    "ik": {"legs": {"left": ["LeftUpLeg", "LeftLeg", "LeftFoot", "LeftFootThumb1"],
                    "right": ["RightUpLeg", "RightLeg", "RightFoot", "RightFootThumb1"]}}})");
  auto type = CharacterAsset::load_file(dir.path / "pab.character.json");
  ASSERT_TRUE(type) << type.error().message();
  const CharacterAsset& c = **type;
  EXPECT_NEAR(c.source_unit_m(), 0.01f, 1e-6f);
  // In metres now: the hips about 1 m up in the rest pose.
  std::vector<mat4> rest(c.skeleton().joint_count());
  ASSERT_TRUE(skeleton::local_to_model(c.skeleton(), c.skeleton().rest_pose(), rest));
  const float hips = rest[static_cast<std::size_t>(c.skeleton().find("Pelvis"))][3].y;
  EXPECT_GT(hips, 0.8f);
  EXPECT_LT(hips, 1.2f);
  for (const LoadedClipInfo& i : c.clip_info())
    std::printf("[ pab      ] %-6s %.2f s, root %.2f m/s, %zu of %zu joints, %zu sync markers\n", i.name.c_str(), i.duration_s,
                i.root_speed_mps, i.matched_joints, i.clip_joints, i.sync_markers);
  // Walk and jog speeds of people, measured from the clips; both cycles have their touch-downs.
  EXPECT_GT(c.setup().walk_clip_mps, 1.0f);
  EXPECT_LT(c.setup().walk_clip_mps, 1.8f);
  EXPECT_GT(c.setup().locomotion.gait.run_mps, 2.0f);
  EXPECT_LT(c.setup().locomotion.gait.run_mps, 4.5f);
  for (const LoadedClipInfo& i : c.clip_info())
    if (i.name == "walk" || i.name == "jog") {
      EXPECT_GE(i.sync_markers, 2u) << i.name;
    }
  // Forward on the stick goes forward (+z), though the rig's root (a Biped pelvis) is not
  // upright in its rest pose: headings are taken relative to it (measured: 5.46 m along +z,
  // 0.45 m to the side, the capture's own 4.7 degrees; before, it went off at right angles).
  {
    GroundMover mover(nullptr, vec3(0.0f));
    auto scratch = graph::EvaluationScratch::for_graph(c.graph());
    auto hero = Character::create(c.setup(), mover).value();
    LocomotionInput in;
    in.stick = vec2(0.0f, 1.0f);
    for (int k = 0; k < 120; ++k) ASSERT_TRUE(hero.update(1.0f / 60.0f, in, scratch));
    std::printf("[ pab      ] 2 s of full stick: at (%.2f, %.2f)\n", hero.position().x, hero.position().z);
    EXPECT_GT(hero.position().z, 4.0f);
    EXPECT_LT(std::abs(hero.position().x), 0.15f * hero.position().z);
  }
  CourseSetup run;
  run.character = &c.setup();
  for (int i = 0; i < 4; ++i) run.feet[i] = c.foot_points()[static_cast<std::size_t>(i)];
  auto m = run_course(run, default_course());
  ASSERT_TRUE(m) << m.error().message();
  std::printf("[ pab      ] course: t90 %.3f s, stop %.3f s, latency %.1f ms, turn %.0f dps, slide %.2f cm (steady %.2f)\n",
              m->time_to_90pct_run_s, m->stop_time_s, m->response_latency_ms, m->max_turn_rate_dps, m->foot_slide_max_cm,
              m->foot_slide_steady_max_cm);
  // The same graph on mocap meets the same timing targets (measured 0.317 s, 0.283 s, 33.3 ms);
  // the feet slide 2.75 cm (1.58 steady), guarded.
  EXPECT_GT(m->time_to_90pct_run_s, 0.0f);
  EXPECT_LT(m->time_to_90pct_run_s, 0.35f);
  EXPECT_GT(m->stop_time_s, 0.0f);
  EXPECT_LT(m->stop_time_s, 0.6f);
  EXPECT_LE(m->response_latency_ms, 34.0f);
  EXPECT_LT(m->capsule_pose_gap_cm, 0.01f);
  EXPECT_LT(m->foot_slide_max_cm, 3.1f);
}

}  // namespace
}  // namespace anima::character
