#pragma once
// Changing an asset's length unit (offline: a game ships assets in the unit it runs in, metres
// for anima's physics and locomotion).

#include "anima/core/result.h"
#include "anima/skin/asset.h"

namespace anima::offline {

// Multiplies every length by `factor` (finite, > 0): the skeleton's rest translations, mesh
// positions and morph-target position deltas, the translation of every inverse bind matrix (so
// skinning stays exact), clip translation keys (cubic tangents too); divides unit_m by it.
// Rotations, normals, weights and scales are untouched. to_metres: factor = asset.unit_m.
Status scale_units(Asset& asset, float factor);
inline Status to_metres(Asset& asset) { return scale_units(asset, asset.unit_m); }

// Turns the whole asset by `rotation` about the origin: the root joints' rest transforms and clip
// keys, mesh positions, normals, tangents and morph deltas, and the inverse binds (so skinning
// gives the turned surface). E.g. a rig that faces +x turned to face +z, the way the Character
// expects it.
Status rotate_asset(Asset& asset, const quat& rotation);

}  // namespace anima::offline
