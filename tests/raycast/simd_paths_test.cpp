// Scan insertion on every SIMD path (forced with POSE_SIMD) gives bit-identical maps, equal
// to a slow obvious inserter; clamped blocks are crossed without changing the result; the
// block summaries stay exact through insertion. Paths this CPU lacks are skipped (a CPU
// without AVX2 runs the scalar tests).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <unordered_map>
#include <vector>

#include "pose/core/error.hpp"
#include "pose/map/map_snapshot.hpp"
#include "pose/raycast/ray_walker.hpp"
#include "pose/raycast/scan_inserter.hpp"
#include "pose/raycast/simd.hpp"
#include "pose/sensors/lidar_model.hpp"
#include "pose/sim/demo_world.hpp"

namespace pose::raycast {
namespace {

const SimdPath kPaths[] = {SimdPath::kScalar, SimdPath::kAvx2, SimdPath::kAvx512};

/// Sets POSE_SIMD for the lifetime of the object.
class ForcedPath {
 public:
  explicit ForcedPath(const std::string& value) { setenv("POSE_SIMD", value.c_str(), 1); }
  ~ForcedPath() { unsetenv("POSE_SIMD"); }
};

/// The 12 scans of the microbenchmarks (demo world, 64 × 1024 LiDAR).
const std::vector<sensors::LidarScan>& benchScans() {
  static const std::vector<sensors::LidarScan> scans = [] {
    const sim::DemoWorld world = sim::makeDemoWorld(12);
    const sensors::LidarModel lidar;
    std::vector<sensors::LidarScan> out;
    for (size_t i = 0; i < world.trajectory.size(); ++i) out.push_back(lidar.simulate(world.scene, world.trajectory[i], 0, i));
    return out;
  }();
  return scans;
}

std::string insertAll(const std::vector<sensors::LidarScan>& scans, int repeats, const ScanInsertOptions& o,
                      map::OccupancyMap* map_out = nullptr) {
  map::OccupancyMap m;
  ScanInserter inserter(o);
  for (int r = 0; r < repeats; ++r)
    for (const sensors::LidarScan& s : scans) inserter.insert(s.origin_W, s.points_W, &m);
  EXPECT_EQ(m.checkSummaries(), "");
  const std::string bytes = map::encodeSnapshot(m);
  if (map_out != nullptr) map_out->copyFrom(m);
  return bytes;
}

TEST(SimdPaths, BenchmarkScansGiveBitIdenticalSnapshotsOnEveryPath) {
  const std::vector<sensors::LidarScan>& scans = benchScans();
  std::string reference;
  {
    const ForcedPath scalar("scalar");
    reference = insertAll(scans, 1, {.max_range_m = 8.0, .parallel = false});
  }
  for (SimdPath p : kPaths) {
    if (!cpuSupports(p)) {
      std::printf("[ simd ] %s: not supported by this CPU, skipped\n", simdPathName(p).c_str());
      continue;
    }
    const ForcedPath forced(simdPathName(p));
    ASSERT_EQ(simdPath(), p);
    for (bool parallel : {false, true}) {
      EXPECT_EQ(insertAll(scans, 1, {.max_range_m = 8.0, .parallel = parallel}), reference)
          << simdPathName(p) << " parallel " << parallel;
    }
    // The sparse block-hash path too (its walk is scalar on every path).
    EXPECT_EQ(insertAll(scans, 1, {.max_range_m = 8.0, .parallel = true, .dense_window_max_voxels = 0}), reference);
  }
}

/// Slow obvious inserter: per scan the free voxels (every walk voxel but the last) and the
/// endpoint voxels marked in a dense box, then one map update per marked voxel, hit winning.
/// No clamp shortcut, no blocks, no SIMD.
void naiveInsert(const Vector3d& origin, const std::vector<Vector3f>& points, double max_range, map::OccupancyMap* m) {
  const map::VoxelKey lo(-150, -150, -20), n(300, 300, 80);  // the demo room and more
  std::vector<uint8_t> marks(static_cast<size_t>(n.x()) * n.y() * n.z(), 0);
  auto at = [&](const map::VoxelKey& k) -> uint8_t& {
    const map::VoxelKey r = k - lo;
    EXPECT_TRUE((r.array() >= 0).all() && (r.array() < n.array()).all()) << k.transpose();
    return marks[(static_cast<size_t>(r.z()) * n.y() + r.y()) * n.x() + r.x()];
  };
  for (const Vector3f& pf : points) {
    const Vector3d p = pf.cast<double>();
    const Vector3d delta = p - origin;
    const bool cut = delta.norm() > max_range;
    const Vector3d end = cut ? Vector3d(origin + delta * (max_range / delta.norm())) : p;
    RayWalker w(origin, end, 1.0 / m->resolution());
    map::VoxelKey k = map::VoxelKey::Zero();
    for (int left = w.numVoxels() - 1; left > 0; --left) {
      w.step(&k);
      at(k) |= 1;
    }
    if (!cut) at(m->keyOf(end)) |= 2;
  }
  for (int z = 0; z < n.z(); ++z)
    for (int y = 0; y < n.y(); ++y)
      for (int x = 0; x < n.x(); ++x) {
        const uint8_t v = marks[(static_cast<size_t>(z) * n.y() + y) * n.x() + x];
        if (v != 0) m->update(lo + map::VoxelKey(x, y, z), (v & 2) != 0);
      }
}

TEST(SimdPaths, ClampedBlocksAreCrossedWithoutChangingTheMap) {
  // Eight passes over the same three poses drive the free space near them to the clamp.
  const sim::DemoWorld world = sim::makeDemoWorld(3);
  const sensors::LidarModel lidar({.channels = 32, .columns = 512});
  map::OccupancyMap naive;
  std::vector<sensors::LidarScan> scans;
  for (size_t i = 0; i < world.trajectory.size(); ++i) scans.push_back(lidar.simulate(world.scene, world.trajectory[i], 0, i));
  for (int r = 0; r < 8; ++r)
    for (const sensors::LidarScan& s : scans) naiveInsert(s.origin_W, s.points_W, 8.0, &naive);
  const std::string expected = map::encodeSnapshot(naive);
  size_t clamped_blocks = 0;
  for (const map::BlockIndex& b : naive.sortedBlockIndices()) clamped_blocks += naive.summaryOf(b).allClampedFree();
  EXPECT_GT(clamped_blocks, 20u) << "the test must exercise the clamp shortcut";
  for (SimdPath p : kPaths) {
    if (!cpuSupports(p)) continue;
    const ForcedPath forced(simdPathName(p));
    for (size_t window : {size_t{1} << 26, size_t{0}}) {
      EXPECT_EQ(insertAll(scans, 8, {.max_range_m = 8.0, .parallel = true, .dense_window_max_voxels = window}), expected)
          << simdPathName(p) << " window " << window;
    }
  }
  // The shortcut is taken: the last pass updates fewer voxels than the first.
  map::OccupancyMap m;
  ScanInserter inserter({.max_range_m = 8.0});
  size_t first = 0, last = 0;
  for (int r = 0; r < 8; ++r)
    for (const sensors::LidarScan& s : scans) (r == 0 ? first : last) += inserter.insert(s.origin_W, s.points_W, &m).voxels_free;
  std::printf("[ clamp ] %zu of %zu blocks at the clamp; free updates per pass: first %zu, last %zu\n", clamped_blocks,
              naive.numBlocks(), first, last / 7);
  EXPECT_LT(last / 7, first);
}

TEST(SimdPaths, ABadPoseSimdValueIsNamed) {
  const ForcedPath bad("avx9000");
  try {
    (void)simdPath();
    FAIL() << "accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("POSE_SIMD"), std::string::npos) << e.what();
  }
  map::OccupancyMap m;
  ScanInserter inserter;
  const std::vector<Vector3f> one = {{1.0f, 0.0f, 0.0f}};
  EXPECT_THROW(inserter.insert(Vector3d::Zero(), one, &m), InvalidArgument);
  EXPECT_EQ(m.numBlocks(), 0u) << "the map is untouched when insert throws";
}

}  // namespace
}  // namespace pose::raycast
