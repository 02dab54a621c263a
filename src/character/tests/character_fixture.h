#pragma once
// The character the tests drive: character::ProceduralCharacter (the procedural humanoid with
// an idle, its walk and run, the locomotion graph, the legs), with short names for what the
// tests read.
#include <array>
#include <memory>

#include "anima/character/character.h"
#include "anima/character_procedural/procedural_character.h"

namespace anima::character::testing {

struct Fixture {
  std::unique_ptr<ProceduralCharacter> type;
  Skeleton skeleton;
  procedural::LocomotionCycle walk, run;
  const graph::Graph* graph = nullptr;
  CharacterSetup setup;
  std::array<int, 4> foot_points{};  // ankles and toes: foot_l, toe_l, foot_r, toe_r
  std::array<float, 4> planted{};    // their heights in the rest pose (feet flat)
};

inline const Fixture& fixture() {
  static const std::unique_ptr<Fixture> s = [] {
    auto s = std::make_unique<Fixture>();
    s->type = ProceduralCharacter::create().value();
    s->skeleton = s->type->skeleton();
    s->walk = s->type->walk();
    s->run = s->type->run();
    s->graph = &s->type->graph();
    s->setup = s->type->setup();
    s->foot_points = s->type->foot_points();
    s->planted = s->type->planted_heights();
    return s;
  }();
  return *s;
}

}  // namespace anima::character::testing
