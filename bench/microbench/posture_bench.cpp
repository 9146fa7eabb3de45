// Posture gain grid G(v, θ, φ) over the 5 × 3 grid for one candidate 4 m south of
// forklift_1 in factory_a, on the map that three level 64 × 1024 scans from there built
// (0.1 m voxels, ρ_max 8 m): the shared-ray kernel against casting each posture separately.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>

#include "posture_fixture.hpp"
#include "simd_env.hpp"

namespace pose::bench {
namespace {

/// The grid on the SIMD path `path` ("" = the one this CPU picks, as in production).
void postureShared(benchmark::State& state, const char* path) {
  const PostureFixture& f = postureFixture();
  const ForcedSimdPath forced(state, path);
  if (!forced.ok()) return;
  const planning::PostureGridOptions o;
  size_t rays = 0, best = 0;
  for (auto _ : state) {
    const auto g = planning::evaluatePostureGrid(f.map, {&f.query, 1}, o);
    rays = g[0].rays_cast;
    best = g[0].gains[static_cast<size_t>(g[0].best)];
    benchmark::DoNotOptimize(g);
  }
  state.counters["rays"] = static_cast<double>(rays);
  state.counters["G_best"] = static_cast<double>(best);
}
BENCHMARK_CAPTURE(postureShared, default, "")->Name("BM_PostureGrid_Shared")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(postureShared, scalar, "scalar")->Name("BM_PostureGrid_Shared/scalar")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(postureShared, avx2, "avx2")->Name("BM_PostureGrid_Shared/avx2")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(postureShared, avx512, "avx512")->Name("BM_PostureGrid_Shared/avx512")->Unit(benchmark::kMillisecond);

/// The shared-ray kernel before the two-level walk (each direction voxel by voxel through
/// the map's hash table, unions by stamps): the before of the same run.
void BM_PostureGrid_VoxelWalk(benchmark::State& state) {
  const PostureFixture& f = postureFixture();
  const planning::PostureGridOptions o;
  for (auto _ : state) {
    const auto g = planning::evaluatePostureGridVoxelWalk(f.map, f.query, o);
    benchmark::DoNotOptimize(g);
  }
}
BENCHMARK(BM_PostureGrid_VoxelWalk)->Unit(benchmark::kMillisecond);

void BM_PostureGrid_PerPosture(benchmark::State& state) {
  const PostureFixture& f = postureFixture();
  const planning::PostureGridOptions o;
  size_t rays = 0;
  for (auto _ : state) {
    const auto g = planning::evaluatePostureGridReference(f.map, f.query, o);
    rays = g.rays_cast;
    benchmark::DoNotOptimize(g);
  }
  state.counters["rays"] = static_cast<double>(rays);
}
BENCHMARK(BM_PostureGrid_PerPosture)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace pose::bench
