#pragma once
// Asset: everything one file holds, in anima's data model: one skeleton, the meshes skinned to
// it, its clips, materials and images. Importers produce it, the .anima format stores it, the
// renderer and the CLI consume it.

#include <string>
#include <vector>

#include "anima/clip/clip.h"
#include "anima/skeleton/skeleton.h"
#include "anima/skin/mesh.h"

namespace anima {

struct Asset {
  std::string source;  // where it came from (file path), for messages
  Skeleton skeleton;
  std::vector<SkinnedMesh> meshes;
  std::vector<Clip> clips;
  std::vector<Material> materials;
  std::vector<Image> images;
  // Metres per file unit (positions and translations stay in file units): glTF 1, FBX its
  // UnitScaleFactor / 100, Collada its <unit meter>, CMU BVH 0.05644. Error metrics use it.
  float unit_m = 1.0f;

  // Validates the skeleton's relationship to everything else: every mesh against the joint count,
  // every clip against the skeleton, material and image references in range.
  Status validate() const;

  // Index of the clip with this name, or of "N" given as a number; -1 when absent.
  int find_clip(const std::string& name_or_index) const;
};

}  // namespace anima
