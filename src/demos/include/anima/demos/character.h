#pragma once
// The Character demo (`anima demo character`): the procedural character driven by a stick course
// (character::default_course(), or one from COURSE.json) through a small level on Bullet: flat
// ground, a 5.7-degree ramp up onto a platform, two 10 cm steps down and a low wall across the
// far end. Root motion drives the physics capsule (physics_bullet::CharacterCapsule); the wall
// stops it and the character stands instead of running on the spot; foot placement puts the
// feet on the ramp and the steps, foot locking holds planted ones. The capsule and the stick are
// drawn over the picture. Writes DIR/demo_character.mp4 and DIR/demo_character.png (a contact
// sheet) and reports what the course measured (character::CourseMetrics) on the final poses.

#include <array>
#include <filesystem>
#include <optional>

#include "anima/character/course.h"
#include "anima/core/result.h"
#include "anima/skin/asset.h"

namespace anima::demos {

struct CharacterDemoSettings {
  std::filesystem::path out_dir = "out";
  int width = 960;
  int height = 540;
  int fps = 30;  // of the film; the character runs at 60 Hz (fps must divide 60)
  int sheet_frames = 12;
  bool video = true;
  bool progress = true;
  std::optional<character::Course> course;  // empty: character::default_course()
  // Another character type (a description's, character_assets): its setup (borrowed; it needs
  // legs) and its ankle and toe joints; `asset` is then its mesh, in metres. Null: the
  // procedural character.
  const character::CharacterSetup* character = nullptr;
  std::array<int, 4> feet{-1, -1, -1, -1};
};

struct CharacterDemoStats {
  character::CourseMetrics metrics;  // at 60 Hz, in the level (the feet against its surfaces)
  float course_s = 0.0f;
  int film_frames = 0;
  float distance_m = 0.0f;      // along the capsule's path
  float highest_ground_m = 0.0f;  // the capsule's feet at their highest on the ground (the platform)
  float jump_height_m = 0.0f;     // ... and in the air, above where they left the ground
  float wall_gap_m = 0.0f;      // the capsule's front to the wall's face at its closest (>= 0: never in it)
};

struct CharacterDemoOutputs {
  std::filesystem::path video;  // empty when settings.video is false
  std::filesystem::path sheet;
  CharacterDemoStats stats;
};

// `asset` is procedural::make_humanoid()'s character (its mesh is drawn; its joints are the
// procedural character's), or the mesh of settings.character's type.
Result<CharacterDemoOutputs> render_character_demo(const Asset& asset, const CharacterDemoSettings& settings);

}  // namespace anima::demos
