#pragma once
// A character type loaded from its description file (character_json.h): the mesh file's
// skeleton and skinned meshes, converted to metres and turned to face +z (from its feet); the animation files' clips bound to that
// skeleton by joint name and packed; the clip set (foot-down sync markers found where the legs
// are named); the graph file compiled against it; a CharacterSetup with the walk and run speeds
// measured from their clips, the legs, the settings. Immutable once loaded and shared by every
// instance (Character::create(asset->setup(), mover)). What `anima character check` runs.
// Offline-side: it links the importers (a game would ship the loaded parts as .anima).
//
//   auto type = character::CharacterAsset::load_file("hero.character.json").value();
//   character_bullet::CapsuleMover mover(capsule);
//   auto hero = character::Character::create(type->setup(), mover).value();

#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "anima/character/character.h"
#include "anima/character/description.h"
#include "anima/core/result.h"
#include "anima/graph/clip_set.h"
#include "anima/graph/graph.h"
#include "anima/skin/asset.h"

namespace anima::character {

// What loading found about one clip.
struct LoadedClipInfo {
  std::string name;
  std::filesystem::path file;
  float duration_s = 0.0f;
  float root_speed_mps = 0.0f;  // horizontal, first to last frame over the duration
  std::size_t matched_joints = 0, clip_joints = 0;  // bound by name (the mesh's own: all)
  std::size_t sync_markers = 0;  // foot-down markers found (0: none, or no legs named)
};

class CharacterAsset {
 public:
  // Errors: a file that does not load, a name (joint, clip, mesh) the files do not have, the
  // graph's own errors (in the graph file, by JSON path), settings the measured speeds break;
  // each names the description's field ("ik.legs.left[2]") or the file.
  static Result<std::unique_ptr<CharacterAsset>> load(const CharacterDescription& description);
  static Result<std::unique_ptr<CharacterAsset>> load_file(const std::filesystem::path& description);
  CharacterAsset(const CharacterAsset&) = delete;  // the clip set, graph and setup point inside
  CharacterAsset& operator=(const CharacterAsset&) = delete;

  const CharacterDescription& description() const { return description_; }
  // Skeleton and meshes in metres (clips bound and packed into clips(); the asset keeps none).
  const Asset& mesh() const { return mesh_; }
  const Skeleton& skeleton() const { return mesh_.skeleton; }
  float source_unit_m() const { return source_unit_m_; }  // the mesh file's unit before conversion
  // How far the rig was turned about y to face +z (from its feet; 0: it already did), degrees.
  float turned_deg() const { return turned_deg_; }
  const graph::ClipSet& clips() const { return *clips_; }
  const std::vector<LoadedClipInfo>& clip_info() const { return clip_info_; }
  const graph::Graph& graph() const { return *graph_; }
  const CharacterSetup& setup() const { return setup_; }
  // Foot points (ankle, toe of the left then the right leg; -1 without legs) and look-at chain
  // joints (empty without look-at), as joint indices.
  const std::array<int, 4>& foot_points() const { return foot_points_; }
  const std::vector<int>& look_at_chain() const { return look_at_; }
  int face_mesh() const { return face_mesh_; }  // -1: none
  // Levels of detail from the description's "lods": per level, every mesh simplified to the
  // level's triangle_ratio (mesh_lod; level 0 too when its ratio is below 1), and the selector
  // over their screen heights. Empty without "lods".
  const std::vector<std::vector<SkinnedMesh>>& lod_meshes() const { return lod_meshes_; }
  const std::vector<float>& lod_screen_heights() const { return lod_heights_; }
  // What the importers repaired on the way ("FILE: repaired: WHAT", one each).
  const std::vector<std::string>& repairs() const { return repairs_; }

 private:
  CharacterAsset() = default;
  CharacterDescription description_;
  Asset mesh_;
  float source_unit_m_ = 1.0f;
  float turned_deg_ = 0.0f;
  std::vector<std::unique_ptr<PackedClip>> packed_;
  std::vector<std::vector<ClipEvent>> events_;
  std::unique_ptr<graph::ClipSet> clips_;
  std::vector<LoadedClipInfo> clip_info_;
  std::unique_ptr<graph::Graph> graph_;
  CharacterSetup setup_;
  std::array<int, 4> foot_points_{-1, -1, -1, -1};
  std::vector<int> look_at_;
  int face_mesh_ = -1;
  std::vector<std::vector<SkinnedMesh>> lod_meshes_;
  std::vector<float> lod_heights_;
  std::vector<std::string> repairs_;
};

}  // namespace anima::character
