// Course files: what is written reads back the same; every mistake is reported where it is.
#include <gtest/gtest.h>

#include "anima/character/character_json.h"

namespace anima::character {
namespace {

TEST(CourseJson, TheDefaultCourseReadsBackAsWritten) {
  const Course c = default_course();
  auto back = parse_course_json(to_json(c), "default.json");
  ASSERT_TRUE(back.has_value()) << back.error().message();
  ASSERT_EQ(back->samples.size(), c.samples.size());
  int jumps = 0;
  for (std::size_t k = 0; k < c.samples.size(); ++k) {
    EXPECT_FLOAT_EQ(back->samples[k].t, c.samples[k].t);
    EXPECT_FLOAT_EQ(back->samples[k].stick.x, c.samples[k].stick.x);
    EXPECT_FLOAT_EQ(back->samples[k].stick.y, c.samples[k].stick.y);
    EXPECT_EQ(back->samples[k].jump, c.samples[k].jump);
    jumps += back->samples[k].jump ? 1 : 0;
  }
  EXPECT_EQ(jumps, 1);
  // The stick is linear between samples, as in the issue's example.
  auto two = parse_course_json(R"({"samples": [{"t": 0, "stick": [0, 0]}, {"t": 2, "stick": [0.5, 1], "jump": true}]})");
  ASSERT_TRUE(two.has_value()) << two.error().message();
  const LocomotionInput mid = two->input_at(0.5f);
  EXPECT_FLOAT_EQ(mid.stick.x, 0.125f);
  EXPECT_FLOAT_EQ(mid.stick.y, 0.25f);
  EXPECT_FALSE(mid.jump);
  EXPECT_TRUE(two->input_at(3.0f).jump);
}

TEST(CourseJson, MistakesAreReportedByJsonPath) {
  struct Case {
    const char* text;
    const char* where;
    const char* what;  // part of the message
  };
  const Case cases[] = {
      {R"({"samples": [{"t": 0, "stik": [0, 0]}]})", "samples[0].stik", "unknown key"},
      {R"({"samples": [{"stick": [0, 0]}]})", "samples[0]", "missing \"t\""},
      {R"({"samples": [{"t": 0}, {"t": 1, "stick": [0, 1, 2]}]})", "samples[1].stick", "two numbers"},
      {R"({"samples": [{"t": 0}, {"t": 1, "stick": [0, 1.5]}]})", "samples[1].stick", "[-1, 1]"},
      {R"({"samples": [{"t": 1}, {"t": 0.5}]})", "samples[1].t", "increasing"},
      {R"({"samples": [{"t": 0, "jump": 1}]})", "samples[0].jump", "true or false"},
      {R"({"samples": []})", "samples", "at least one"},
      {R"({"sample": []})", "sample", "unknown key"},
      {R"({"samples": [{"t": 0})", "", "not valid JSON"},
  };
  for (const Case& c : cases) {
    auto r = parse_course_json(c.text, "c.json");
    ASSERT_FALSE(r.has_value()) << c.text;
    EXPECT_EQ(r.error().file, "c.json");
    EXPECT_EQ(r.error().where, c.where) << c.text;
    EXPECT_NE(r.error().what.find(c.what), std::string::npos) << c.text << " -> " << r.error().message();
  }
  EXPECT_FALSE(read_course_file("/nonexistent/course.json").has_value());
}

constexpr const char* kPab = R"({
  "name": "pab",
  "mesh": "skeleton.fbx",
  "unit_m": 0.01,
  "root_joint": "Bip01",
  "animations": [{"file": "walk.fbx", "as": "walk"},
                 {"file": "jog.fbx", "clips": [{"from": "Take 001", "as": "jog"}]},
                 {"file": "/abs/crossarms.fbx"}],
  "graph": "pab.graph.json",
  "locomotion": {"walk_clip": "walk", "run_clip": "jog", "jump_speed_mps": 3.5,
                 "stick": {"turn_rate_dps": 240}, "gait": {"run_enter": 0.85, "run_exit": 0.7}, "jump": {"anticipation_s": 0.05}},
  "ik": {"legs": {"left": ["Bip01 L Thigh", "Bip01 L Calf", "Bip01 L Foot", "Bip01 L Toe0"],
                  "right": ["Bip01 R Thigh", "Bip01 R Calf", "Bip01 R Foot", "Bip01 R Toe0"]},
         "pelvis": "Bip01 Pelvis",
         "foot_lock": {"max_twist_deg": 30, "step_height": 0.05},
         "foot_placement": {"max_slope_deg": 30},
         "look_at": {"chain": [{"joint": "Bip01 Neck", "share": 0.4}, {"joint": "Bip01 Head", "share": 0.6}], "aim_axis": [1, 0, 0],
                     "up_axis": [0, 1, 0], "max_yaw_deg": 70}},
  "capsule": {"radius": 0.35, "height": 1.85},
  "ragdoll": {"mass_kg": 80},
  "face": {"mesh": "head"},
  "lods": [{"screen_height": 0.5}, {"screen_height": 0.1, "triangle_ratio": 0.25, "bone_depth": 6, "update_every": 2}]
})";

TEST(CharacterJson, ADescriptionReadsEveryField) {
  auto d = parse_character_json(kPab, "pab.json", "/assets/pab");
  ASSERT_TRUE(d.has_value()) << d.error().message();
  EXPECT_EQ(d->name, "pab");
  EXPECT_EQ(d->mesh, std::filesystem::path("/assets/pab/skeleton.fbx"));
  EXPECT_FLOAT_EQ(d->unit_m, 0.01f);
  EXPECT_EQ(d->root_joint, "Bip01");
  ASSERT_EQ(d->animations.size(), 3u);
  EXPECT_EQ(d->animations[0].file, std::filesystem::path("/assets/pab/walk.fbx"));
  ASSERT_EQ(d->animations[0].clips.size(), 1u);
  EXPECT_EQ(d->animations[0].clips[0].from, "");
  EXPECT_EQ(d->animations[0].clips[0].as, "walk");
  EXPECT_EQ(d->animations[1].clips[0].from, "Take 001");
  EXPECT_EQ(d->animations[2].file, std::filesystem::path("/abs/crossarms.fbx"));  // absolute stays
  EXPECT_TRUE(d->animations[2].clips.empty());
  EXPECT_EQ(d->graph, std::filesystem::path("/assets/pab/pab.graph.json"));
  EXPECT_EQ(d->walk_clip, "walk");
  EXPECT_EQ(d->run_clip, "jog");
  EXPECT_FLOAT_EQ(d->jump_speed_mps, 3.5f);
  EXPECT_FLOAT_EQ(d->locomotion.stick.turn_rate_dps, 240.0f);
  EXPECT_FLOAT_EQ(d->locomotion.gait.run_enter, 0.85f);
  EXPECT_FLOAT_EQ(d->locomotion.gait.run_exit, 0.7f);
  EXPECT_FLOAT_EQ(d->locomotion.gait.walk_max_mps, LocomotionSettings{}.gait.walk_max_mps);  // default kept
  EXPECT_FLOAT_EQ(d->locomotion.jump.anticipation_s, 0.05f);
  EXPECT_EQ(d->legs[0][3], "Bip01 L Toe0");
  EXPECT_EQ(d->legs[1][0], "Bip01 R Thigh");
  EXPECT_EQ(d->pelvis, "Bip01 Pelvis");
  EXPECT_NEAR(d->foot_lock.max_twist_rad, 30.0f * 3.14159265f / 180.0f, 1e-6f);
  EXPECT_FLOAT_EQ(d->foot_lock.step_height, 0.05f);
  EXPECT_NEAR(d->foot_placement.max_slope, 30.0f * 3.14159265f / 180.0f, 1e-6f);
  ASSERT_TRUE(d->look_at.has_value());
  ASSERT_EQ(d->look_at->chain.size(), 2u);
  EXPECT_EQ(d->look_at->chain[1].joint, "Bip01 Head");
  EXPECT_FLOAT_EQ(d->look_at->chain[0].share, 0.4f);
  EXPECT_FLOAT_EQ(d->look_at->aim_axis.x, 1.0f);
  EXPECT_FLOAT_EQ(d->look_at->max_yaw_deg, 70.0f);
  EXPECT_FLOAT_EQ(d->capsule.radius, 0.35f);
  EXPECT_FLOAT_EQ(d->capsule.step_height, CapsuleDesc{}.step_height);
  ASSERT_TRUE(d->ragdoll.has_value());
  EXPECT_FLOAT_EQ(d->ragdoll->mass_kg, 80.0f);
  ASSERT_TRUE(d->face.has_value());
  EXPECT_EQ(d->face->mesh, "head");
  ASSERT_EQ(d->lods.size(), 2u);
  EXPECT_FLOAT_EQ(d->lods[1].triangle_ratio, 0.25f);
  EXPECT_EQ(d->lods[1].bone_depth, 6);
  EXPECT_EQ(d->lods[1].update_every, 2);
  EXPECT_EQ(d->lods[0].update_every, 1);
  // The least there can be: a mesh and a graph.
  auto least = parse_character_json(R"({"mesh": "m.glb", "graph": "g.json"})");
  ASSERT_TRUE(least.has_value()) << least.error().message();
  EXPECT_FALSE(least->look_at.has_value());
  EXPECT_TRUE(least->legs[0][0].empty());
}

TEST(CharacterJson, DescriptionMistakesAreReportedByJsonPath) {
  struct Case {
    const char* text;
    const char* where;
    const char* what;
  };
  const Case cases[] = {
      {R"({"graph": "g.json"})", "(top level)", "missing \"mesh\""},
      {R"({"mesh": "m.glb"})", "(top level)", "missing \"graph\""},
      {R"({"mesh": "m.glb", "graph": "g.json", "meshes": []})", "meshes", "unknown key"},
      {R"({"mesh": "", "graph": "g.json"})", "mesh", "empty file name"},
      {R"({"mesh": "m.glb", "graph": "g.json", "unit_m": -1})", "unit_m", "> 0"},
      {R"({"mesh": "m.glb", "graph": "g.json", "animations": [{"file": "a.bvh", "as": "a", "clips": []}]})", "animations[0].as",
       "either"},
      {R"({"mesh": "m.glb", "graph": "g.json", "animations": [{"clips": []}]})", "animations[0]", "missing \"file\""},
      {R"({"mesh": "m.glb", "graph": "g.json", "animations": [{"file": "a.bvh", "clips": [{}]}]})", "animations[0].clips[0]",
       "from"},
      {R"({"mesh": "m.glb", "graph": "g.json", "locomotion": {"gait": {"run_exit": 0.95}}})", "locomotion.gait.run_exit",
       "must be in"},
      {R"({"mesh": "m.glb", "graph": "g.json", "locomotion": {"stick": {"turn_rate": 200}}})", "locomotion.stick.turn_rate",
       "unknown key"},
      {R"({"mesh": "m.glb", "graph": "g.json", "ik": {"legs": {"left": ["a", "b", "c"], "right": ["a", "b", "c", "d"]}}})",
       "ik.legs.left", "four joint names"},
      {R"({"mesh": "m.glb", "graph": "g.json", "ik": {"legs": {"left": ["a", "b", "c", "d"]}}})", "ik.legs", "missing \"right\""},
      {R"({"mesh": "m.glb", "graph": "g.json", "ik": {"foot_lock": {"max_twist_deg": 200}}})", "ik.foot_lock.max_twist_deg",
       "must be in [0, 180]"},
      {R"({"mesh": "m.glb", "graph": "g.json", "ik": {"look_at": {"chain": []}}})", "ik.look_at.chain", "1 to 8"},
      {R"({"mesh": "m.glb", "graph": "g.json", "ik": {"look_at": {"chain": [{"joint": "h"}], "aim_axis": [0, 1, 0]}}})",
       "ik.look_at", "not parallel"},
      {R"({"mesh": "m.glb", "graph": "g.json", "capsule": {"radius": 0.5, "height": 0.8}})", "capsule", "twice the radius"},
      {R"({"mesh": "m.glb", "graph": "g.json", "lods": [{"screen_height": 0.1}, {"screen_height": 0.2}]})", "lods[1].screen_height",
       "near to far"},
      {R"({"mesh": "m.glb", "graph": "g.json", "lods": [{"screen_height": 0.1, "update_every": 0}]})", "lods[0].update_every",
       "integer in [1, 100]"},
      {R"({"mesh": "m.glb", "graph": "g.json", "face": {}})", "face", "missing \"mesh\""},
  };
  for (const Case& c : cases) {
    auto r = parse_character_json(c.text, "c.json");
    ASSERT_FALSE(r.has_value()) << c.text;
    EXPECT_EQ(r.error().file, "c.json");
    EXPECT_EQ(r.error().where, c.where) << c.text << " -> " << r.error().message();
    EXPECT_NE(r.error().what.find(c.what), std::string::npos) << c.text << " -> " << r.error().message();
  }
}

}  // namespace
}  // namespace anima::character
