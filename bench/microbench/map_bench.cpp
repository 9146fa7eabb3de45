// Scan insertion throughput (ours vs OctoMap on the same scans) and map memory.
#include <benchmark/benchmark.h>

#include <octomap/OcTree.h>

#include <cstdlib>

#include "bench_scans.hpp"
#include "pose/map/occupancy_map.hpp"
#include "pose/raycast/ray_walker.hpp"
#include "pose/raycast/scan_inserter.hpp"
#include "simd_env.hpp"

namespace pose::bench {
namespace {

constexpr double kResolution = 0.1;

/// Mean DDA voxels per ray at this range: the work per point that any exact inserter does.
double meanVoxelsPerRay(const BenchScans& data, double max_range_m) {
  size_t voxels = 0;
  for (const sensors::LidarScan& s : data.scans) {
    for (const Vector3f& p : s.points_W) {
      const Vector3d d = p.cast<double>() - s.origin_W;
      const double len = d.norm();
      const Vector3d end = len > max_range_m ? Vector3d(s.origin_W + d * (max_range_m / len))
                                             : Vector3d(p.cast<double>());
      voxels += static_cast<size_t>(raycast::RayWalker(s.origin_W, end, 1.0 / kResolution).numVoxels());
    }
  }
  return static_cast<double>(voxels) / static_cast<double>(data.total_points);
}

/// Inserts all shared scans into a fresh map per iteration; items = points. `path` forces a
/// SIMD path ("" = the one this CPU picks).
void insertPose(benchmark::State& state, double max_range_m, bool parallel, const char* path = "") {
  const BenchScans& data = benchScans();
  const ForcedSimdPath forced(state, path);
  if (!forced.ok()) return;
  raycast::ScanInserter inserter(
      raycast::ScanInsertOptions{.max_range_m = max_range_m, .parallel = parallel});
  size_t blocks = 0;
  for (auto _ : state) {
    map::OccupancyMap m(map::OccupancyMapOptions{.resolution_m = kResolution});
    for (const sensors::LidarScan& s : data.scans) inserter.insert(s.origin_W, s.points_W, &m);
    blocks = m.numBlocks();
    benchmark::DoNotOptimize(blocks);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * data.total_points));
  state.counters["blocks"] = static_cast<double>(blocks);
  state.counters["voxels_per_ray"] = meanVoxelsPerRay(data, max_range_m);
}

void insertOctomap(benchmark::State& state, double max_range_m) {
  const BenchScans& data = benchScans();
  std::vector<octomap::Pointcloud> clouds(data.scans.size());
  for (size_t i = 0; i < data.scans.size(); ++i) {
    for (const Vector3f& p : data.scans[i].points_W) clouds[i].push_back(p.x(), p.y(), p.z());
  }
  size_t nodes = 0;
  for (auto _ : state) {
    octomap::OcTree tree(kResolution);
    for (size_t i = 0; i < data.scans.size(); ++i) {
      const Vector3d& o = data.scans[i].origin_W;
      tree.insertPointCloud(clouds[i],
                            octomap::point3d(static_cast<float>(o.x()), static_cast<float>(o.y()),
                                             static_cast<float>(o.z())),
                            max_range_m, false, false);
    }
    nodes = tree.size();
    benchmark::DoNotOptimize(nodes);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * data.total_points));
  state.counters["nodes"] = static_cast<double>(nodes);
  state.counters["voxels_per_ray"] = meanVoxelsPerRay(data, max_range_m);
}

BENCHMARK_CAPTURE(insertPose, 8m, 8.0, false)->Name("BM_InsertScan/pose/8m")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(insertOctomap, 8m, 8.0)->Name("BM_InsertScan/octomap/8m")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(insertPose, 15m, 15.0, false)->Name("BM_InsertScan/pose/15m")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(insertOctomap, 15m, 15.0)->Name("BM_InsertScan/octomap/15m")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(insertPose, 8m_mt, 8.0, true)->Name("BM_InsertScan/pose_mt/8m")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(insertPose, 8m_scalar, 8.0, false, "scalar")->Name("BM_InsertScan/pose_scalar/8m")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(insertPose, 8m_avx2, 8.0, false, "avx2")->Name("BM_InsertScan/pose_avx2/8m")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(insertPose, 8m_avx512, 8.0, false, "avx512")->Name("BM_InsertScan/pose_avx512/8m")->Unit(benchmark::kMillisecond);

/// Memory of a fully observed map the size of the paper's warehouse (39 × 57 × 5 m).
/// items = voxels written.
void BM_MapMemory_Warehouse(benchmark::State& state) {
  size_t bytes = 0, voxels = 0;
  for (auto _ : state) {
    map::OccupancyMap m(map::OccupancyMapOptions{.resolution_m = kResolution});
    const map::VoxelKey lo = m.keyOf(Vector3d(0, 0, 0));
    const map::VoxelKey hi = m.keyOf(Vector3d(39.0 - 1e-6, 57.0 - 1e-6, 5.0 - 1e-6));
    map::OccupancyMap::Accessor acc(m);
    voxels = 0;
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          acc.update(map::VoxelKey(x, y, z), false);
          ++voxels;
        }
    bytes = m.memoryUsageBytes();
    state.counters["allocated_voxels"] = static_cast<double>(m.numAllocatedVoxels());
    state.counters["bytes_per_allocated_voxel"] =
        static_cast<double>(bytes) / static_cast<double>(m.numAllocatedVoxels());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * voxels));
  state.counters["map_MiB"] = static_cast<double>(bytes) / (1024.0 * 1024.0);
  state.counters["observed_voxels"] = static_cast<double>(voxels);
}
BENCHMARK(BM_MapMemory_Warehouse)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace pose::bench
