// Counts heap allocations made while a Character updates.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <vector>

#include "anima/character/character.h"
#include "anima/offline/pack_clip.h"
#include "anima/procedural/humanoid.h"
#include "anima/test/count_allocations.h"

namespace anima::character {
namespace {

TEST(CharacterNoAlloc, UpdateDoesNotAllocate) {
  const Skeleton sk = procedural::make_humanoid_skeleton();
  const auto walk = procedural::make_locomotion_cycle(procedural::Gait::kWalk).value();
  const auto run = procedural::make_locomotion_cycle(procedural::Gait::kRun).value();
  const PackedClip wp = offline::pack_clip(walk.clip, sk).value(), rp = offline::pack_clip(run.clip, sk).value();
  const std::vector<ClipEvent> steps = {{0.0f, "step", ""}};
  auto clips = graph::ClipSet::create(sk, 0).value();
  (void)clips.add("walk", wp, steps);
  (void)clips.add("run", rp, steps);
  graph::GraphDesc d;
  d.parameters = {{"speed", graph::ParameterType::kFloat, 0.0f},
                  {"walk_rate", graph::ParameterType::kFloat, 1.0f},
                  {"jump", graph::ParameterType::kTrigger, 0.0f}};
  graph::MachineDesc m;
  m.name = "m";
  graph::StateDesc move{"move", graph::MotionKind::kBlend1D};
  move.x_parameter = "speed";
  move.speed_parameter = "walk_rate";
  move.samples = {{"walk", walk.speed_mps, 0, 1}, {"run", run.speed_mps, 0, 1}};
  graph::StateDesc jump{"jump", graph::MotionKind::kClip, "run"};
  jump.loop = false;
  m.states = {move, jump};
  graph::TransitionDesc up{"*", "jump", {{"jump", graph::Compare::kTriggered, 0}}};
  up.blend = graph::TransitionBlend::kInertialize;
  graph::TransitionDesc down{"jump", "move", {}};
  down.exit_phase = 1.0f;
  m.transitions = {up, down};
  d.machines = {m};
  d.layers = {graph::LayerDesc{"base", "m"}};
  const graph::Graph g = graph::compile_graph(d, clips).value();
  CharacterSetup setup;
  setup.graph = &g;
  setup.walk_clip_mps = walk.speed_mps;
  // Legs and uneven ground: foot placement and foot locking run too.
  setup.legs = legs_by_name(sk, {"upper_leg_l", "lower_leg_l", "foot_l", "toe_l"}, {"upper_leg_r", "lower_leg_r", "foot_r", "toe_r"}).value();
  std::vector<float> heights(81 * 81);
  for (std::size_t k = 0; k < heights.size(); ++k)
    heights[k] = 0.05f * std::sin(0.3f * static_cast<float>(k % 81)) * std::cos(0.2f * static_cast<float>(k / 81));
  const auto ground = ik::HeightfieldGround::create(81, 81, vec2(-20.0f), 0.5f, heights).value();
  setup.ground = &ground;
  setup.look_at.chain[0] = ik::AimJoint{sk.find("neck"), 0.4f};
  setup.look_at.chain[1] = ik::AimJoint{sk.find("head"), 0.6f};
  setup.look_at.chain_size = 2;
  GroundMover mover(&ground, vec3(0.0f));
  auto character = Character::create(setup, mover).value();
  auto scratch = graph::EvaluationScratch::for_graph(g);
  std::size_t events = 0, changes = 0;
  test::AllocationCount count;
  for (int f = 0; f < 600; ++f) {
    LocomotionInput in;
    in.stick = vec2(std::sin(f * 0.01f), std::cos(f * 0.013f));
    in.jump = f % 150 < 5;
    character.look_at(vec3(3.0f * std::sin(f * 0.02f), 1.6f, 3.0f), f % 200 < 150 ? 1.0f : 0.0f);
    ASSERT_TRUE(character.update(1.0f / 60.0f, in, scratch));
    events += character.graph().events().size();
    changes += character.graph().state_changes().size();
  }
  EXPECT_EQ(count.stop(), 0);
  EXPECT_GT(glm::length(character.position()), 1.0f);  // it went somewhere
  EXPECT_GT(events, 5u);
  EXPECT_GE(changes, 4u);  // jumps and landings
}

}  // namespace
}  // namespace anima::character
