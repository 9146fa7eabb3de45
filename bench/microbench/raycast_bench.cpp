// Embree LiDAR simulation and raw DDA throughput.
#include <benchmark/benchmark.h>

#include <cmath>

#include "bench_scans.hpp"
#include "pose/core/random.hpp"
#include "pose/raycast/ray_walker.hpp"

namespace pose::bench {
namespace {

/// items = rays cast.
void BM_LidarScan_Embree(benchmark::State& state) {
  const BenchScans& data = benchScans();
  uint64_t i = 0;
  for (auto _ : state) {
    const sensors::LidarScan scan =
        data.lidar.simulate(data.world.scene, data.world.trajectory[i % data.world.trajectory.size()]);
    benchmark::DoNotOptimize(scan.points_W.data());
    ++i;
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * data.lidar.numRays()));
}
BENCHMARK(BM_LidarScan_Embree)->Name("BM_LidarScan/embree/64x1024")->Unit(benchmark::kMillisecond)->UseRealTime();

/// items = voxel steps, over 4096 random 8 m rays at 0.1 m voxels.
void BM_Dda(benchmark::State& state) {
  constexpr double kRes = 0.1;
  std::vector<std::pair<Vector3d, Vector3d>> rays;
  for (uint64_t r = 0; r < 4096; ++r) {
    Vector3d d(gaussianFromCounter(1, r, 0), gaussianFromCounter(1, r, 1), gaussianFromCounter(1, r, 2));
    const Vector3d o(uniformFromCounter(2, r, 0), uniformFromCounter(2, r, 1), uniformFromCounter(2, r, 2));
    rays.emplace_back(o, o + 8.0 * d.normalized());
  }
  size_t steps = 0;
  for (auto _ : state) {
    for (const auto& [a, b] : rays) {
      raycast::RayWalker walker(a, b, 1.0 / kRes);
      map::VoxelKey k;
      uint64_t acc = 0;
      while (walker.step(&k)) {
        acc += static_cast<uint64_t>(k.x());
        ++steps;
      }
      benchmark::DoNotOptimize(acc);
    }
  }
  state.SetItemsProcessed(static_cast<int64_t>(steps));
}
BENCHMARK(BM_Dda)->Name("BM_Dda/8m_at_0.1m")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace pose::bench
