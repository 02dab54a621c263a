#pragma once
// Internal to the retarget module: rest-pose measurements shared by the bone mapping and the
// retargeting.
#include <vector>

#include "anima/retarget/retarget.h"

namespace anima::retarget::detail {

// Model-space joint positions of the rest pose.
std::vector<vec3> rest_positions(const Skeleton& skeleton);
// Where the rest pose faces (horizontal, unit): from the ankles to the toes; +z without feet.
vec3 facing(const Skeleton& skeleton, const BoneMap& map);

}  // namespace anima::retarget::detail
