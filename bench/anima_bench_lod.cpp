// Levels of detail (issue 19): what a level saves, measured.
//  - BM_lod_skinning: skinning mesh 0 (positions + normals, the best path) of the procedural
//    humanoid (mesh 0) or CesiumMan (1) at its full mesh and at the meshoptimizer LODs of 1/2 and
//    1/4 of its triangles (level 0, 1, 2): vertices per second and per call.
//  - BM_lod_update_rate_1000: 1,000 procedural characters walking, each updated every `every`
//    frames (staggered, so each frame updates 1/every of them) and the others' poses interpolated
//    between their last two updates: the frame's cost against every = 1 in the same run (ik 1:
//    with foot locking, what a near character runs; far ones skip it).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "anima/character/character.h"
#include "anima/character/lod.h"
#include "anima/character_procedural/procedural_character.h"
#include "anima/importers/importers.h"
#include "anima/mesh_lod/mesh_lod.h"
#include "anima/procedural/humanoid.h"
#include "anima/runtime/skinning.h"
#include "anima/skeleton/skeleton.h"
#include "anima/skin/skinning.h"

namespace {

using namespace anima;

std::optional<Asset> lod_asset(std::int64_t which) {
  if (which == 0) {
    auto h = procedural::make_humanoid();
    return h ? std::optional<Asset>(std::move(h).value()) : std::nullopt;
  }
  const char* dir = std::getenv("ANIMA_ASSETS_DIR");
  const std::string root = dir ? dir : ANIMA_DEFAULT_ASSETS_DIR;
  auto a = importers::load(root + "/gltf/CesiumMan.gltf");
  return a ? std::optional<Asset>(std::move(a).value()) : std::nullopt;
}

void BM_lod_skinning(benchmark::State& state) {
  static std::optional<Asset> assets[2] = {lod_asset(0), lod_asset(1)};
  const std::optional<Asset>& a = assets[state.range(0)];
  if (!a || a->meshes.empty()) return state.SkipWithError("asset unavailable");
  const float ratio = state.range(1) == 0 ? 1.0f : state.range(1) == 1 ? 0.5f : 0.25f;
  mesh_lod::LodOptions o;
  o.triangle_ratio = ratio;
  o.max_error = 0.05f;
  auto lod = mesh_lod::simplify(a->meshes[0], a->skeleton.joint_count(), o);
  if (!lod) return state.SkipWithError(lod.error().message().c_str());
  const SkinnedMesh& m = lod->mesh;
  std::vector<Transform> local(a->skeleton.rest_pose().begin(), a->skeleton.rest_pose().end());
  std::vector<mat4> model(local.size()), palette(local.size());
  (void)skeleton::local_to_model(a->skeleton, local, model);
  (void)runtime::build_palette(model, m.inverse_bind, palette);
  std::vector<vec3> pos(m.vertex_count()), nrm(m.normals.empty() ? 0 : m.vertex_count());
  const auto job = skin::make_skinning_job(m, palette, pos, nrm);
  for (auto _ : state) {
    benchmark::DoNotOptimize(runtime::skin_linear(job));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(m.vertex_count()));
  state.counters["vertices"] = static_cast<double>(m.vertex_count());
  state.counters["triangles"] = static_cast<double>(m.triangle_count());
  state.counters["us_per_mesh"] = benchmark::Counter(static_cast<double>(state.iterations()) * 1e-6,
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(state.range(0) == 0 ? "procedural humanoid" : "CesiumMan");
}
BENCHMARK(BM_lod_skinning)->ArgNames({"mesh", "level"})->ArgsProduct({{0, 1}, {0, 1, 2}})->UseRealTime();

void BM_lod_update_rate_1000(benchmark::State& state) {
  constexpr std::size_t kCharacters = 1000;
  constexpr float kDt = 1.0f / 60.0f;
  static const auto type = character::ProceduralCharacter::create().value();
  const int every = static_cast<int>(state.range(0));
  character::CharacterSetup setup = type->setup();
  setup.foot_lock.enabled = state.range(1) != 0;  // ik 0: far characters skip foot locking
  const std::size_t n = type->skeleton().joint_count();
  struct One {
    character::GroundMover mover{nullptr, vec3(0.0f)};
    std::optional<character::Character> c;
    character::UpdateRateLod rate;
    std::vector<mat4> previous, latest, shown;
  };
  std::vector<std::unique_ptr<One>> all(kCharacters);
  auto scratch = graph::EvaluationScratch::for_graph(type->graph());
  for (std::size_t i = 0; i < kCharacters; ++i) {
    all[i] = std::make_unique<One>();
    all[i]->c.emplace(character::Character::create(setup, all[i]->mover, 0.01f * static_cast<float>(i)).value());
    all[i]->previous.assign(all[i]->c->model().begin(), all[i]->c->model().end());
    all[i]->latest = all[i]->previous;
    all[i]->shown.resize(n);
  }
  character::LocomotionInput in;
  in.stick = vec2(0.0f, 0.6f);
  // Warm up into a steady walk.
  for (int f = 0; f < 60; ++f)
    for (auto& o : all) (void)o->c->update(kDt, in, scratch);
  for (auto _ : state) {
    for (std::size_t i = 0; i < kCharacters; ++i) {
      One& o = *all[i];
      if (const float step = o.rate.tick(kDt, every, static_cast<int>(i % static_cast<std::size_t>(every))); step > 0.0f) {
        (void)o.c->update(step, in, scratch);
        if (every > 1) {
          o.previous.swap(o.latest);
          o.latest.assign(o.c->model().begin(), o.c->model().end());
        }
      } else {
        (void)character::interpolate_pose(o.previous, o.latest, o.rate.alpha(), o.shown);
      }
    }
    benchmark::ClobberMemory();
  }
  state.counters["characters_per_ms"] = benchmark::Counter(static_cast<double>(state.iterations() * kCharacters) * 1e-3,
                                                           benchmark::Counter::kIsRate);
  state.counters["ms_per_frame"] = benchmark::Counter(static_cast<double>(state.iterations()) * 1e-3,
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(std::string(every == 1 ? "every frame" : "staggered, interpolated") + (setup.foot_lock.enabled ? ", foot locking" : ""));
}
BENCHMARK(BM_lod_update_rate_1000)->ArgNames({"every", "ik"})->Args({1, 1})->Args({1, 0})->Args({2, 0})->Args({4, 0})->UseRealTime();

}  // namespace
