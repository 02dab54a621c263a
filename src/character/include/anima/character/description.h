#pragma once
// A character description: what a character type is made of, as named in its description file
// (character_json.h reads it; character_assets loads what it names). Plain data: file paths
// (resolved against the description's folder), joint and clip names, settings. Nothing here is
// checked against the files; loading does that and names the field that is wrong.

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "anima/character/character.h"
#include "anima/core/math.h"

namespace anima::character {

// Clips taken from an animation file: `from` (the file's clip name; empty: its only clip) kept
// as `as` (empty: the same name).
struct ClipPick {
  std::string from, as;
};
struct AnimationFile {
  std::filesystem::path file;
  std::vector<ClipPick> clips;  // empty: every clip of the file, by its own name
};

struct LookAtDesc {
  struct Joint {
    std::string joint;
    float share = 1.0f;
  };
  std::vector<Joint> chain;  // ancestors first, the aiming joint (the head) last
  vec3 aim_axis{0.0f, 0.0f, 1.0f}, up_axis{0.0f, 1.0f, 0.0f}, offset{0.0f};  // in the head's frame
  float max_yaw_deg = 75.0f, max_pitch_up_deg = 40.0f, max_pitch_down_deg = 60.0f;
};

struct CapsuleDesc {
  float radius = 0.3f, height = 1.8f, step_height = 0.35f, max_slope_deg = 45.0f;  // metres, degrees
};

struct RagdollDesc {
  float mass_kg = 70.0f;
  std::filesystem::path parts;  // optional body-part file (anima ragdoll --parts)
};

struct FaceDesc {
  std::string mesh;  // the mesh with the face's morph targets
};

// One level of detail: used while the character's projected height is at least screen_height
// (a fraction of the screen's), the mesh simplified to triangle_ratio of its triangles, joints
// below bone_depth frozen (-1: none), updated every update_every frames.
struct LodDesc {
  float screen_height = 0.0f;
  float triangle_ratio = 1.0f;
  int bone_depth = -1;
  int update_every = 1;
};

struct CharacterDescription {
  std::filesystem::path source;  // the description file (errors name it)
  std::string name;
  std::filesystem::path mesh;    // skeleton and skinned meshes
  float unit_m = 0.0f;           // metres per file unit; 0: what the mesh file says
  std::string root_joint;        // empty: the skeleton's first joint
  std::vector<AnimationFile> animations;
  std::filesystem::path graph;   // the animation graph file (graph_json.h)
  // Locomotion: the walk and run clips (their root speeds set walk_clip_mps and gait.run_mps)
  // and the settings (defaults where the file says nothing).
  std::string walk_clip, run_clip;
  LocomotionSettings locomotion;
  float jump_speed_mps = 4.0f;
  float wall_lookahead_s = 0.15f;
  // Feet: hip, knee, ankle, toe of each leg by joint name (empty: no foot IK).
  std::array<std::array<std::string, 4>, 2> legs;
  FootLockSettings foot_lock;
  FootPlacementSettings foot_placement;
  std::string pelvis;  // foot placement's pelvis (empty: the root joint)
  std::optional<LookAtDesc> look_at;
  CapsuleDesc capsule;
  std::optional<RagdollDesc> ragdoll;
  std::optional<FaceDesc> face;
  std::vector<LodDesc> lods;  // nearest first
};

}  // namespace anima::character
