// Ragdoll benchmarks (physics_bullet, Bullet 3.24):
//   ragdoll_pyramid/bodies:B/multipoint:M  one 60 Hz step (1 Bullet step, 10 solver iterations) of 136
//                       procedural-character ragdolls of B bodies (16: the full ragdoll, 2176
//                       bodies; 11: the simple one, Bullet's classic ragdoll, 1496 bodies) dropped
//                       in a triangle of 16 rows onto the ground: the mean over the 180 steps
//                       of their first 3 s (each repetition a fresh pyramid); M 0: Bullet's
//                       default contacts (as its benchmark), 1: World's default multipoint contacts. Bullet's classic stress case has 136 ragdolls
//                       of 11 bodies; published about 4.5 ms per step on a 4-core desktop.
//   ragdoll_powered/N   one 60 Hz step of N ragdolls on the ground with every motor driven toward
//                       a walk (the targets' sampling included), 1 substep
// Run: build/bench/anima_bench --benchmark_filter='ragdoll_' --benchmark_repetitions=3
//          --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>

#include "anima/clip/clip.h"
#include "anima/physics_bullet/ragdoll.h"
#include "anima/procedural/humanoid.h"

namespace {

using namespace anima;
using namespace anima::physics;

struct Rig {
  Asset asset;
  RagdollDesc desc, simple;
  procedural::LocomotionCycle walk;
  Rig() {
    asset = std::move(*procedural::make_humanoid({1.8f, 1}));
    desc = std::move(*build_ragdoll_desc(asset.skeleton, asset.meshes));
    RagdollOptions o;
    o.simple = true;
    simple = std::move(*build_ragdoll_desc(asset.skeleton, asset.meshes, o));
    walk = std::move(*procedural::make_locomotion_cycle(procedural::Gait::kWalk));
  }
};
const Rig& rig() {
  static const Rig r;
  return r;
}

// The rest pose moved by `offset`.
std::vector<mat4> placed(const Skeleton& sk, const vec3& offset) {
  std::vector<mat4> m(sk.joint_count());
  (void)skeleton::local_to_model(sk, sk.rest_pose(), m, glm::translate(mat4(1.0f), offset));
  return m;
}

struct Scene {
  World world;
  std::vector<Ragdoll> ragdolls;
};

std::unique_ptr<Scene> pyramid(bool simple, bool multipoint) {
  const Rig& r = rig();
  WorldSettings settings;
  settings.multipoint_convex = multipoint;
  auto scene = std::make_unique<Scene>(Scene{World::create(settings).value(), {}});
  (void)scene->world.add_plane(Plane{});
  for (int row = 0; row < 16; ++row)
    for (int i = 0; i < 16 - row; ++i) {
      const vec3 at(float(i) * 0.8f + 0.4f * float(row) - 6.0f, 2.0f * float(row), float(row % 2) * 0.3f);
      scene->ragdolls.push_back(Ragdoll::create(scene->world, r.asset.skeleton, simple ? r.simple : r.desc, placed(r.asset.skeleton, at)).value());
    }
  return scene;
}

void ragdoll_pyramid(benchmark::State& state) {
  // Exactly the 180 steps of one 3 s fall per run (Iterations below): every repetition times the
  // same steps, from the drop to the pile settling.
  auto scene = pyramid(state.range(0) == 11, state.range(1) != 0);
  for (auto _ : state) benchmark::DoNotOptimize(scene->world.step());
  state.SetLabel(std::to_string(scene->ragdolls.size()) + " ragdolls, " + std::to_string(scene->world.body_count() - 1) + " bodies, " +
                 std::to_string(scene->world.joint_count()) + " joints");
}

void ragdoll_powered(benchmark::State& state) {
  const Rig& r = rig();
  const Skeleton& sk = r.asset.skeleton;
  auto world = World::create({}).value();
  (void)world.add_plane(Plane{});
  std::vector<Ragdoll> dolls;
  const int n = static_cast<int>(state.range(0));
  for (int i = 0; i < n; ++i) dolls.push_back(Ragdoll::create(world, sk, r.desc, placed(sk, vec3(2.0f * float(i), 0.05f, 0.0f))).value());
  std::vector<Transform> local(sk.joint_count());
  std::vector<mat4> target(sk.joint_count());
  float t = 0.0f;
  for (auto _ : state) {
    t += 1.0f / 60.0f;
    for (int i = 0; i < n; ++i) {
      (void)clip::sample(r.walk.clip, sk, std::fmod(t + 0.1f * float(i), r.walk.clip.duration_s), local);
      (void)skeleton::local_to_model(sk, local, target, glm::translate(mat4(1.0f), vec3(2.0f * float(i), 0.0f, 0.0f)));
      benchmark::DoNotOptimize(dolls[std::size_t(i)].drive(target));
    }
    benchmark::DoNotOptimize(world.step());
  }
  state.SetLabel(std::to_string(n) + " powered ragdolls");
}

}  // namespace

BENCHMARK(ragdoll_pyramid)->ArgNames({"bodies", "multipoint"})->ArgsProduct({{16, 11}, {0, 1}})->Iterations(180)->Unit(benchmark::kMillisecond);
BENCHMARK(ragdoll_powered)->Arg(20)->Unit(benchmark::kMillisecond);
