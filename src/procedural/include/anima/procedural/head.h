#pragma once
// The procedural head: a face for anima::face that needs no asset file. A smooth head and neck
// (signed distance field, marching tetrahedra, like the body) with a mouth that opens onto a dark
// cavity with teeth and a tongue, eye sockets with lids, separate eyeballs (sclera, iris, pupil)
// on eye joints, and morph targets named as the face controls (face::control_name), so
// face::rig_from_names maps every one of them:
//   jaw_open (the lower face turns about the jaw hinge, lower teeth and tongue with it),
//   lips_pressed, lips_wide, lips_round, lower_lip_in, tongue_up (its tip curls up), smile_l/r,
//   frown_l/r, nose_sneer, brow_inner_up, brow_outer_up_l/r, brow_down_l/r, eye_wide_l/r,
//   squint_l/r, blink_l/r (the lids turn about the eye's centre over the eyeball),
//   look_up/down/left/right_l/r (the eyeballs turn: 25 deg up, 30 down, 35 sideways,
//   face::gaze_controls' range).
// Drive the gaze either by the look_* targets or by turning the eye joints, not both.
//
// Conventions: metres, y up, facing +z, the head's left is +x. Joints: neck (root, at the base
// of the neck, y = 0), head (the skull's pivot), eye_l, eye_r (the eyeballs' centres). Rest
// rotations are identity. One mesh, three submeshes: skin (material 0; vertex colours for lips,
// brows, hair and the mouth's inside; a wrinkle map, below), eyes (material 1), teeth and tongue
// (material 2). The UVs are the face seen from the front.
#include <array>
#include <vector>

#include "anima/core/result.h"
#include "anima/skin/asset.h"
#include "anima/skin/wrinkles.h"

namespace anima::procedural {

struct HeadOptions {
  int mesh_detail = 2;  // grid cell 4 / 3 / 2.2 mm at 1 / 2 / 3 (about 108k / 191k / 352k triangles)
};

Status validate(const HeadOptions& options);

// Where things are on the head at rest (model space): for cameras, tests and measurements.
struct HeadLandmarks {
  vec3 eye_l{0.0f}, eye_r{0.0f};  // eyeball centres (the eye joints)
  float eye_radius_m = 0.0f;      // the eyeball, the cornea's bulge included
  vec3 mouth{0.0f};               // where the lips part, in the middle
  vec3 jaw_hinge{0.0f};           // the jaw turns about the x axis through it
  float top_y_m = 0.0f;           // the crown
};
HeadLandmarks head_landmarks();  // detail in [1, 3]; the Error names the field

Skeleton make_head_skeleton();

// The head with its morph targets (all weights 0 at rest), materials and skin weights (the
// neck blends from the neck joint into the head joint; eyeballs follow their eye joints).
Result<Asset> make_head(const HeadOptions& options = {});

// Wrinkle maps (the book's chapter; skin/wrinkles.h, SceneRenderer::set_wrinkle_weights): the
// skin's material has a wrinkle normal map (Asset::images) with the creases expressions make,
// in four regions, each shown as the morph target that makes it: forehead lines as the brows
// rise (brow_inner_up), frown lines between the brows and across the nose's bridge as they come
// down (brow_down_l), crow's feet and the fold from nose to mouth corner on each side as it
// smiles (smile_l, smile_r).
enum HeadWrinkleRegion : int { kWrinkleForehead = 0, kWrinkleBrows = 1, kWrinkleSmileL = 2, kWrinkleSmileR = 3 };
std::array<skin::WrinkleDriver, skin::kWrinkleRegions> head_wrinkle_drivers();
// The region masks for SceneRenderer::set_wrinkle_masks: one per vertex of make_head's mesh,
// from its rest positions; zero off the skin and outside the regions.
std::vector<vec4> head_wrinkle_masks(const SkinnedMesh& head);

}  // namespace anima::procedural
