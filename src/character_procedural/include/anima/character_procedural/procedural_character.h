#pragma once
// The procedural humanoid as a character type, ready to drive: its skeleton, its clips packed
// (idle: standing as the start begins; walk and run cycles; the walk's start, its stop on the
// right foot and, mirrored, on the left: "walk_stop", "walk_stop_l"), the clip set, the
// locomotion graph (idle, and a walk/run blend space on "speed" played at "walk_rate"), and a
// CharacterSetup with the legs for foot locking. What the examples, the tests and the demos
// drive; needs no asset file. Its own module because packing clips is offline work.
//
//   auto type = character::ProceduralCharacter::create().value();   // once per character type
//   character::GroundMover mover(nullptr, vec3(0.0f));
//   auto hero = character::Character::create(type->setup(), mover).value();

#include <array>
#include <memory>

#include "anima/character/character.h"
#include "anima/core/result.h"
#include "anima/graph/graph_desc.h"
#include "anima/procedural/humanoid.h"

namespace anima::character {

// The locomotion graph over clips named "idle", "walk" and "run" (their root speeds given):
// parameters "speed" and "walk_rate"; idle -> move when speed > 0.05 (cross-fade 0.2 s), move ->
// idle when speed < 0.05 (0.25 s).
graph::GraphDesc locomotion_graph_desc(float walk_mps, float run_mps);

class ProceduralCharacter {
 public:
  // Errors: options out of range (procedural::validate).
  static Result<std::unique_ptr<ProceduralCharacter>> create(const procedural::HumanoidOptions& options = {});
  ProceduralCharacter(const ProceduralCharacter&) = delete;  // the set, graph and setup point inside
  ProceduralCharacter& operator=(const ProceduralCharacter&) = delete;

  const Skeleton& skeleton() const { return skeleton_; }
  const graph::ClipSet& clips() const { return *clips_; }
  const graph::Graph& graph() const { return *graph_; }
  const CharacterSetup& setup() const { return setup_; }
  CharacterSetup& setup() { return setup_; }  // to tune the locomotion
  const procedural::LocomotionCycle& walk() const { return walk_; }
  const procedural::LocomotionCycle& run() const { return run_; }
  // Ankle and toe joints (foot_l, toe_l, foot_r, toe_r) and their rest heights (feet flat).
  const std::array<int, 4>& foot_points() const { return foot_points_; }
  const std::array<float, 4>& planted_heights() const { return planted_; }

 private:
  ProceduralCharacter() = default;
  Skeleton skeleton_;
  procedural::LocomotionCycle walk_, run_;
  PackedClip idle_p_, walk_p_, run_p_, start_p_, stop_p_, stop_l_p_;
  std::unique_ptr<graph::ClipSet> clips_;
  std::unique_ptr<graph::Graph> graph_;
  CharacterSetup setup_;
  std::array<int, 4> foot_points_{};
  std::array<float, 4> planted_{};
};

}  // namespace anima::character
