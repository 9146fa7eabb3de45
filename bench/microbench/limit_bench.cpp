// What the machine allows: the memory traffic of scan insertion's free-space pass and of
// the posture grid's walk, replayed without any DDA — the same bytes, in the walks' order —
// so the kernels' voxel steps per second can be read as a fraction of a memory-bound loop
// over the same data (docs/benchmarks.md, "Against the limit"). One thread.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "bench_scans.hpp"
#include "pose/raycast/ray_queries.hpp"
#include "pose/raycast/ray_walker.hpp"
#include "posture_fixture.hpp"

namespace pose::bench {
namespace {

/// The byte offsets scan insertion's free-space pass writes for the first `scans` benchmark
/// scans at 8 m: per scan, in a dense window of whole blocks, block-major as the inserter
/// lays it out, ray by ray.
struct InsertTrace {
  std::vector<std::vector<uint32_t>> offsets;  // per scan
  size_t window_bytes = 0;
  size_t steps = 0;
  explicit InsertTrace(size_t scans) {
    const BenchScans& data = benchScans();
    for (size_t s = 0; s < scans; ++s) {
      const sensors::LidarScan& scan = data.scans[s];
      std::vector<std::pair<Vector3d, map::VoxelKey>> ends;
      map::VoxelKey lo = (scan.origin_W * 10.0).array().floor().cast<int>(), hi = lo;
      for (const Vector3f& p : scan.points_W) {
        const Vector3d d = p.cast<double>() - scan.origin_W;
        const Vector3d end = d.norm() > 8.0 ? Vector3d(scan.origin_W + d * (8.0 / d.norm())) : Vector3d(p.cast<double>());
        const map::VoxelKey k = (end * 10.0).array().floor().cast<int>();
        lo = lo.cwiseMin(k);
        hi = hi.cwiseMax(k);
        ends.emplace_back(end, k);
      }
      const map::BlockIndex b0 = map::blockOf(lo), nb = map::blockOf(hi) - b0 + map::BlockIndex::Ones();
      window_bytes = std::max(window_bytes, static_cast<size_t>(nb.prod()) * map::kVoxelsPerBlock);
      std::vector<uint32_t>& out = offsets.emplace_back();
      for (const auto& [end, key] : ends) {
        raycast::RayWalker w(scan.origin_W, end, 10.0);
        map::VoxelKey k = map::VoxelKey::Zero();
        for (int n = w.numVoxels() - 1; n > 0; --n) {
          w.step(&k);
          const map::BlockIndex b = map::blockOf(k) - b0;
          out.push_back(static_cast<uint32_t>(((b.z() * nb.y() + b.y()) * nb.x() + b.x()) << 9 | map::voxelOffset(k)));
        }
      }
      steps += out.size();
    }
  }
};

/// Replays the free-space marks (a byte store per voxel step) and the window clear; items =
/// voxel steps.
void BM_Limit_InsertMarks(benchmark::State& state) {
  static const InsertTrace trace(3);
  std::vector<uint8_t> window(trace.window_bytes, 0);
  for (auto _ : state) {
    for (const std::vector<uint32_t>& scan : trace.offsets) {
      for (uint32_t i : scan) window[i] = 1;
      benchmark::DoNotOptimize(window.data());
      std::memset(window.data(), 0, window.size());
    }
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * trace.steps));
  state.counters["window_MB"] = static_cast<double>(trace.window_bytes) / 1e6;
}
BENCHMARK(BM_Limit_InsertMarks)->Unit(benchmark::kMillisecond);

/// The voxels the posture grid's rays visit in the benchmark scene, as indices into a dense
/// copy of the region's stored values: every lattice-like direction into the inflated box,
/// walked from the sensor to where it leaves the box or stops at an occupied voxel.
struct PostureTrace {
  std::vector<int16_t> values;
  std::vector<uint32_t> indices;
  PostureTrace() {
    const PostureFixture& f = postureFixture();
    const AlignedBox3d box(f.query.object_box_W.min() - Vector3d::Constant(0.5),
                           f.query.object_box_W.max() + Vector3d::Constant(0.5));
    const map::VoxelKey lo = f.map.keyOf(box.min()).cwiseMin(f.map.keyOf(f.query.sensor_W)) - map::VoxelKey::Constant(2);
    const map::VoxelKey hi = f.map.keyOf(box.max()).cwiseMax(f.map.keyOf(f.query.sensor_W)) + map::VoxelKey::Constant(2);
    const map::VoxelKey n = hi - lo + map::VoxelKey::Ones();
    values.resize(static_cast<size_t>(n.prod()));
    for (int z = 0; z < n.z(); ++z)
      for (int y = 0; y < n.y(); ++y)
        for (int x = 0; x < n.x(); ++x)
          values[static_cast<size_t>((z * n.y() + y) * n.x() + x)] = f.map.rawLogOdds(lo + map::VoxelKey(x, y, z));
    const planning::PostureGridOptions o;
    // The lattice's elevations reach half_fov + the largest tilt (58°): 81 steps.
    for (int k = 0; k < 1024; ++k)
      for (int j = -81; j <= 81; ++j) {
        const double az = k * o.azimuth_step_rad, el = j * o.elevation_step_rad;
        const Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        double t0 = 0.0, t1 = o.range_m;
        if (!raycast::clipRayToBox(f.query.sensor_W, d, box, &t0, &t1)) continue;
        raycast::RayWalker w(f.query.sensor_W, f.query.sensor_W + d * t1, 10.0);
        map::VoxelKey key = map::VoxelKey::Zero();
        while (w.step(&key)) {
          const map::VoxelKey r = key - lo;
          const uint32_t i = static_cast<uint32_t>((r.z() * n.y() + r.y()) * n.x() + r.x());
          indices.push_back(i);
          if (f.map.stateOf(values[i]) == map::VoxelState::kOccupied) break;
        }
      }
  }
};

/// Replays the posture walks' reads (one load per voxel step, and the test whether it is
/// unknown, counted); items = voxel steps.
void BM_Limit_PostureReads(benchmark::State& state) {
  static const PostureTrace trace;
  size_t unknown = 0;
  for (auto _ : state) {
    unknown = 0;
    for (uint32_t i : trace.indices) unknown += trace.values[i] == map::kUnknownLogOdds;
    benchmark::DoNotOptimize(unknown);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * trace.indices.size()));
  state.counters["steps"] = static_cast<double>(trace.indices.size());
  state.counters["region_KB"] = static_cast<double>(trace.values.size() * sizeof(int16_t)) / 1e3;
}
BENCHMARK(BM_Limit_PostureReads)->Unit(benchmark::kMillisecond);

/// Sequential read bandwidth of one core over 256 MiB (context: the DRAM limit).
void BM_Limit_StreamRead(benchmark::State& state) {
  static std::vector<uint64_t> buffer(size_t{1} << 25, 1);
  uint64_t sum = 0;
  for (auto _ : state) {
    for (uint64_t v : buffer) sum += v;
    benchmark::DoNotOptimize(sum);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * buffer.size() * sizeof(uint64_t)));
}
BENCHMARK(BM_Limit_StreamRead)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace pose::bench
