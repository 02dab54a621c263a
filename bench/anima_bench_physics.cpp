// Physics benchmarks (own code; the Bullet ones join when physics_bullet lands):
//   particles_cloth/N/substeps:S   one 60 Hz step of an N x N cloth (rods along rows and columns,
//                                  shear springs across, two corners pinned) draped over a sphere
//                                  onto a ground plane, S substeps of 1 iteration. Counter
//                                  particle_iterations: particles x substeps x iterations per
//                                  second; constraint_iterations likewise per constraint.
//   particles_chain/N              one 60 Hz step of an N-particle spring chain (8 substeps)
//   shapes_obb_overlap             one OBB-OBB separating axis test (random pairs, ~half overlap)
//   shapes_ray_obb                 one ray-OBB test
// Run: build/bench/anima_bench --benchmark_filter='particles_|shapes_' --benchmark_repetitions=5
//          --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "anima/physics/particles.h"

namespace {

using namespace anima;
using namespace anima::physics;

void particles_cloth(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  ParticleSettings settings;
  settings.substeps = static_cast<int>(state.range(1));
  ParticleSystem s = *ParticleSystem::create(settings);
  const float spacing = 1.0f / float(n - 1);
  for (int z = 0; z < n; ++z)
    for (int x = 0; x < n; ++x) {
      const bool pinned = z == 0 && (x == 0 || x == n - 1);
      (void)s.add_particle(vec3(-0.5f + spacing * float(x), 1.5f, -0.5f + spacing * float(z)), pinned ? 0.0f : 0.01f, 0.005f);
    }
  auto id = [n](int x, int z) { return z * n + x; };
  for (int z = 0; z < n; ++z)
    for (int x = 0; x < n; ++x) {
      if (x + 1 < n) (void)s.add_distance(id(x, z), id(x + 1, z));
      if (z + 1 < n) (void)s.add_distance(id(x, z), id(x, z + 1));
      if (x + 1 < n && z + 1 < n) {
        (void)s.add_spring(id(x, z), id(x + 1, z + 1), 200.0f, 0.1f);
        (void)s.add_spring(id(x + 1, z), id(x, z + 1), 200.0f, 0.1f);
      }
    }
  s.colliders.spheres.push_back({Sphere{vec3(0.0f, 0.8f, 0.2f), 0.4f}, {}});
  s.colliders.planes.push_back({Plane{}, {}});
  // Measured over the first 2 s of the drape (contacts come and go), restarted when it ends.
  std::vector<vec3> start(s.positions().begin(), s.positions().end());
  int frame = 0;
  for (auto _ : state) {
    if (++frame > 120) {
      state.PauseTiming();
      for (std::size_t i = 0; i < start.size(); ++i) s.set_state(int(i), start[i], vec3(0.0f));
      frame = 0;
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(s.step(1.0f / 60.0f));
  }
  const double per_step = double(settings.substeps) * settings.iterations;
  state.counters["particle_iterations"] =
      benchmark::Counter(double(s.size()) * per_step, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["constraint_iterations"] =
      benchmark::Counter(double(s.constraint_count()) * per_step, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(std::to_string(s.size()) + " particles, " + std::to_string(s.constraint_count()) + " constraints");
}

void particles_chain(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  ParticleSystem s = *ParticleSystem::create({});
  int prev = *s.add_particle(vec3(0.0f), 0.0f);
  for (int i = 1; i < n; ++i) {
    const int p = *s.add_particle(vec3(0.02f * float(i), 0.0f, 0.0f), 0.01f);
    (void)s.add_spring(prev, p, 100.0f, 0.05f);
    prev = p;
  }
  for (auto _ : state) benchmark::DoNotOptimize(s.step(1.0f / 60.0f));
  state.counters["particle_iterations"] =
      benchmark::Counter(double(s.size()) * s.settings().substeps, benchmark::Counter::kIsIterationInvariantRate);
}

struct BoxPairs {
  std::vector<Obb> a, b;
  std::vector<Ray> rays;
  BoxPairs() {
    std::mt19937 g(7);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::normal_distribution<float> nrm;
    auto box = [&] {
      return Obb{vec3(u(g), u(g), u(g)) * 1.5f, glm::mat3_cast(glm::normalize(quat(nrm(g), nrm(g), nrm(g), nrm(g)))),
                 vec3(0.55f + 0.45f * u(g), 0.55f + 0.45f * u(g), 0.55f + 0.45f * u(g))};
    };
    for (int i = 0; i < 1024; ++i) {
      a.push_back(box());
      b.push_back(box());
      rays.push_back(Ray{vec3(u(g), u(g), u(g)) * 4.0f, vec3(u(g), u(g), u(g))});
    }
  }
};

void shapes_obb_overlap(benchmark::State& state) {
  static const BoxPairs pairs;
  std::size_t i = 0, hits = 0;
  for (auto _ : state) {
    hits += overlap(pairs.a[i & 1023], pairs.b[i & 1023]);
    ++i;
  }
  benchmark::DoNotOptimize(hits);
  state.counters["overlapping"] = double(hits) / double(std::max<std::size_t>(i, 1));
}

void shapes_ray_obb(benchmark::State& state) {
  static const BoxPairs pairs;
  std::size_t i = 0, hits = 0;
  for (auto _ : state) {
    hits += raycast(pairs.rays[i & 1023], pairs.a[i & 1023], 100.0f).has_value();
    ++i;
  }
  benchmark::DoNotOptimize(hits);
  state.counters["hit"] = double(hits) / double(std::max<std::size_t>(i, 1));
}

}  // namespace

BENCHMARK(particles_cloth)->ArgsProduct({{32, 64}, {4, 8}})->ArgNames({"", "substeps"})->Unit(benchmark::kMicrosecond);
BENCHMARK(particles_chain)->Arg(16)->Arg(128)->Unit(benchmark::kMicrosecond);
BENCHMARK(shapes_obb_overlap);
BENCHMARK(shapes_ray_obb);
