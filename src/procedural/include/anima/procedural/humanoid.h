#pragma once
// The procedural character: a humanoid skeleton, a smooth skinned body mesh generated around it,
// and walk / run cycles with root motion. Needs no asset files; the built-in demo uses it.
//
// Conventions: y up, facing +z, metres, the character's left is +x, feet on y = 0.
// Rest pose: A-pose (arms straight, 45 degrees below horizontal, palms facing down-inwards),
// legs straight and parallel, feet flat, every joint's rest rotation is identity.
// Measurements scale with height_m (reference 1.8 m: hips 0.53 H, shoulders 0.82 H, ...).

#include <string>

#include "anima/clip/clip.h"
#include "anima/core/result.h"
#include "anima/skin/asset.h"

namespace anima::procedural {

struct HumanoidOptions {
  float height_m = 1.8f;     // standing height, feet on y = 0, facing +z, y up, metres; [0.3, 5]
  int mesh_detail = 2;       // 1 = coarse (fast tests), 2 = demo quality, 3 = fine; [1, 3]
};

// Checks the options (finite height in [0.3, 5] m, detail in [1, 3]); the Error names the field.
Status validate(const HumanoidOptions& options);

// Skeleton only, 27 joints: root (on the ground under the hips, carries root motion), hips, spine,
// chest, neck, head, head_end, and per side (_l / _r) shoulder (clavicle), upper_arm, lower_arm,
// hand, fingers, thumb, upper_leg, lower_leg, foot (ankle), toe (ball of the foot).
// Options outside the valid range are clamped here (make_humanoid reports them as errors).
Skeleton make_humanoid_skeleton(const HumanoidOptions& options = {});

enum class Gait { kWalk, kRun };

// A looping locomotion clip and what it does. The clip's pose at t = 0 equals its pose at
// t = duration except the root translation, which advances by exactly stride_m along +z (root
// motion at constant speed_mps = stride_m / duration). One cycle is two steps (left + right).
// Keys are LINEAR, translation tracks on root and hips only, rotation tracks on every joint.
struct LocomotionCycle {
  Clip clip;                    // named "walk" or "run"
  float speed_mps = 0.0f;       // root speed along +z
  float stride_m = 0.0f;        // root advance per cycle
  float stance_fraction = 0.0f; // part of the cycle each foot is on the ground (> 0.5: double
                                // support, walk; < 0.5: flight phase, run)
};

// Walk: 1.4 m/s, 1.1 s cycle; run: 3.5 m/s, 0.7 s cycle with a flight phase (values for 1.8 m;
// speed and cycle time scale with sqrt(height / 1.8), stride with height). Left foot touches
// down at t = 0, the right one half a cycle later. Feet are placed by analytic two-bone IK,
// so the stance foot stays put in world space (given the root motion).
Result<LocomotionCycle> make_locomotion_cycle(Gait gait, const HumanoidOptions& options = {});

// Starting and stopping the walk. Both stand in the rest pose with the legs fitted by the gait's
// IK (knees a hair short of straight, the pelvis 1-4 cm lower: a standing clip should hold the
// start's first frame). walk_start: from standing, one step of the left
// foot into the walk cycle's pose at phase 0 (left touchdown), the root accelerating uniformly
// to the walk's speed; the right foot stays planted on its ball throughout (its heel rising as in
// the cycle). walk_stop: from the walk's pose at phase 0.5 (right touchdown), the right heel
// planted and rolling flat, the left foot stepping up beside it, the root decelerating
// uniformly to rest in the rest pose. Root motion along +z; keys as the cycle's.
Result<Clip> make_locomotion_start(const HumanoidOptions& options = {});
Result<Clip> make_locomotion_stop(const HumanoidOptions& options = {});

// Getting up off the ground, for ragdoll recovery: a clip from lying flat (its first frame) to
// the rest pose standing (its last frame, the root moved a little along z: where the feet ended
// up). From the front: lying face down with the head toward +z; pushes up onto all fours,
// brings the feet under and stands, 2.9 s. From the back: lying face up with the head toward -z;
// sits up with the knees drawn in, rocks forward into a squat and stands facing +z (the way the
// feet lay), 2.5 s. Times scale with sqrt(height / 1.8), lengths with height. So the ragdoll's
// get-up root (physics_bullet's Ragdoll::get_up_root) turns +z toward the head for a face-down
// ragdoll and toward the feet for a face-up one. Clips "get_up_front" / "get_up_back"; keys
// every 1/30 s, linear; translation tracks on root and hips only.
enum class GetUpFrom { kFront, kBack };
Result<Clip> make_get_up_clip(GetUpFrom from, const HumanoidOptions& options = {});

// Skeleton + one closed skinned body mesh (4 influences per vertex, normals, four submeshes:
// skin, shirt, trousers, shoes with one material each) + clips "walk" and "run" (in that order).
Result<Asset> make_humanoid(const HumanoidOptions& options = {});

// Just the body mesh for a skeleton made by make_humanoid_skeleton with the same options:
// marching tetrahedra over a smooth SDF of the body (cell 4.5 / 3 / 2 cm at detail 1 / 2 / 3
// for 1.8 m: about 7k / 17k / 38k triangles), closed and consistently CCW-outward, normals from
// the field gradient, inverse binds of the rest pose. Submesh materials index make_humanoid's
// materials: 0 skin, 1 shirt, 2 trousers, 3 shoes.
Result<SkinnedMesh> make_humanoid_mesh(const HumanoidOptions& options = {});

}  // namespace anima::procedural
