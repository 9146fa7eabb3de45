#include "pose/raycast/scan_inserter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "common/test_worlds.hpp"
#include "pose/core/error.hpp"
#include "pose/sensors/lidar_model.hpp"
#include "pose/sim/demo_world.hpp"

namespace pose::raycast {
namespace {

using map::VoxelState;

sensors::LidarScan scanAt(const MeshScene& scene, const Vector3d& origin) {
  sensors::LidarOptions o;
  o.channels = 32;
  o.columns = 512;
  o.elevation_min_rad = -60.0 * kDegToRad;  // see floor and ceiling too
  o.elevation_max_rad = 60.0 * kDegToRad;
  const sensors::LidarModel lidar(o);
  return lidar.simulate(scene, isometryFromYawPitchRoll(origin, 0.3, 0.0, 0.0));
}

void expectMapsEqual(const map::OccupancyMap& a, const map::OccupancyMap& b) {
  ASSERT_EQ(a.numBlocks(), b.numBlocks());
  ASSERT_EQ(a.sortedBlockIndices(), b.sortedBlockIndices());
  for (const map::BlockIndex& i : a.sortedBlockIndices()) {
    ASSERT_EQ(a.findBlock(i)->log_odds(), b.findBlock(i)->log_odds()) << i.transpose();
  }
}

TEST(ScanInserterTest, BoxRoomGivesOccupiedWallsAndFreeInterior) {
  // Room 6 x 4 x 3 m; walls at x = ±3, y = ±2, floor z = 0, ceiling z = 3.
  const MeshScene scene = test::makeBoxRoom(6.0, 4.0, 3.0);
  const Vector3d origin(0.31, -0.17, 1.23);
  const sensors::LidarScan scan = scanAt(scene, origin);
  map::OccupancyMap map;  // 0.1 m
  ScanInserter inserter({.max_range_m = 20.0, .parallel = true});
  const ScanInsertStats stats = inserter.insert(scan.origin_W, scan.points_W, &map);
  EXPECT_EQ(stats.points_endpoint, scan.points_W.size());
  EXPECT_EQ(stats.points_truncated + stats.points_non_finite + stats.points_out_of_range, 0u);

  // Every endpoint voxel is occupied (occupied wins over other rays' misses).
  for (const Vector3f& p : scan.points_W) {
    ASSERT_EQ(map.state(map.keyOf(p.cast<double>())), VoxelState::kOccupied) << p.transpose();
  }
  // Occupied voxels lie on the walls only: within one voxel of a wall plane.
  size_t interior_occupied = 0, occupied = 0;
  map.forEachKnownVoxel([&](const map::VoxelKey& k, int16_t raw) {
    if (map.stateOf(raw) != VoxelState::kOccupied) return;
    ++occupied;
    const Vector3d c = map.centerOf(k);
    const double to_wall = std::min({3.0 - std::abs(c.x()), 2.0 - std::abs(c.y()), c.z(),
                                     3.0 - c.z()});
    if (std::abs(to_wall) > 0.1 + 1e-9) ++interior_occupied;
  });
  EXPECT_GT(occupied, 1000u);
  EXPECT_EQ(interior_occupied, 0u);
  // The space between the sensor and the walls is free along the rays.
  for (size_t i = 0; i < scan.points_W.size(); i += 97) {
    const Vector3d p = scan.points_W[i].cast<double>();
    const Vector3d mid = origin + 0.5 * (p - origin);
    EXPECT_EQ(map.state(map.keyOf(mid)), VoxelState::kFree) << mid.transpose();
  }
  // Outside the room nothing was observed.
  EXPECT_EQ(map.countInBox(AlignedBox3d(Vector3d(3.3, -2, 0), Vector3d(5, 2, 3))).known(), 0u);
}

/// Inserts the demo world's scans with each configuration; all must give identical maps.
void expectSameMaps(const std::vector<ScanInsertOptions>& configs) {
  const sim::DemoWorld world = sim::makeDemoWorld(8);
  const sensors::LidarModel lidar;
  std::vector<map::OccupancyMap> maps(configs.size());
  std::vector<ScanInserter> inserters;
  for (const ScanInsertOptions& c : configs) inserters.emplace_back(c);
  for (size_t i = 0; i < world.trajectory.size(); ++i) {
    const sensors::LidarScan scan = lidar.simulate(world.scene, world.trajectory[i]);
    const ScanInsertStats ref = inserters[0].insert(scan.origin_W, scan.points_W, &maps[0]);
    for (size_t c = 1; c < configs.size(); ++c) {
      const ScanInsertStats s = inserters[c].insert(scan.origin_W, scan.points_W, &maps[c]);
      EXPECT_EQ(ref.voxels_free, s.voxels_free) << "config " << c;
      EXPECT_EQ(ref.voxels_occupied, s.voxels_occupied) << "config " << c;
      EXPECT_EQ(ref.points_truncated, s.points_truncated) << "config " << c;
      EXPECT_EQ(ref.blocks_touched, s.blocks_touched) << "config " << c;
    }
  }
  for (size_t c = 1; c < configs.size(); ++c) expectMapsEqual(maps[0], maps[c]);
}

TEST(ScanInserterTest, ParallelEqualsSerialExactly) {
  expectSameMaps({{.max_range_m = 8.0, .parallel = false}, {.max_range_m = 8.0, .parallel = true}});
}

TEST(ScanInserterTest, DenseWindowAndSparseMarksGiveTheSameMap) {
  // dense_window_max_voxels = 0 forces the sparse block-hash path.
  expectSameMaps({{.max_range_m = 8.0, .parallel = false},
                  {.max_range_m = 8.0, .parallel = false, .dense_window_max_voxels = 0},
                  {.max_range_m = 8.0, .parallel = true, .dense_window_max_voxels = 0}});
}

TEST(ScanInserterTest, WindowIsReusedAcrossScansOfDifferentExtent) {
  // Alternating short and long ranges reshapes the window between scans; each insertion
  // must still equal the sparse reference (stale marks would show up as extra voxels).
  const sim::DemoWorld world = sim::makeDemoWorld(6);
  const sensors::LidarModel lidar;
  map::OccupancyMap dense_map, sparse_map;
  ScanInserter dense_short({.max_range_m = 2.0}), dense_long({.max_range_m = 20.0});
  ScanInserter sparse_short({.max_range_m = 2.0, .dense_window_max_voxels = 0});
  ScanInserter sparse_long({.max_range_m = 20.0, .dense_window_max_voxels = 0});
  for (size_t i = 0; i < world.trajectory.size(); ++i) {
    const sensors::LidarScan scan = lidar.simulate(world.scene, world.trajectory[i]);
    (i % 2 ? dense_long : dense_short).insert(scan.origin_W, scan.points_W, &dense_map);
    (i % 2 ? sparse_long : sparse_short).insert(scan.origin_W, scan.points_W, &sparse_map);
  }
  expectMapsEqual(dense_map, sparse_map);
}

TEST(ScanInserterTest, RaysBeyondMaxRangeOnlyClearFreeSpace) {
  map::OccupancyMap map;
  ScanInserter inserter({.max_range_m = 8.0, .parallel = false});
  const Vector3d origin(0.05, 0.05, 0.05);
  const std::vector<Vector3f> points = {{20.05f, 0.05f, 0.05f}, {0.05f, 3.05f, 0.05f}};
  const ScanInsertStats stats = inserter.insert(origin, points, &map);
  EXPECT_EQ(stats.points_truncated, 1u);
  EXPECT_EQ(stats.points_endpoint, 1u);
  EXPECT_EQ(map.state(map.keyOf({4.0, 0.05, 0.05})), VoxelState::kFree);
  EXPECT_EQ(map.state(map.keyOf({7.85, 0.05, 0.05})), VoxelState::kFree);
  EXPECT_EQ(map.state(map.keyOf({9.0, 0.05, 0.05})), VoxelState::kUnknown);
  EXPECT_EQ(map.state(map.keyOf({0.05, 3.05, 0.05})), VoxelState::kOccupied);
  EXPECT_EQ(map.countInBox(AlignedBox3d(Vector3d(0.1, -0.1, -0.1), Vector3d(20, 0.1, 0.1)))
                .occupied,
            0u);
}

TEST(ScanInserterTest, NonFiniteAndOutOfRangePointsAreSkippedAndCounted) {
  map::OccupancyMap map;
  ScanInserter inserter({.max_range_m = std::numeric_limits<double>::infinity()});
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<Vector3f> points = {
      {1.0f, 0.0f, 0.0f}, {nan, 0.0f, 0.0f}, {0.0f, inf, 0.0f}, {1e9f, 0.0f, 0.0f}};
  const ScanInsertStats stats = inserter.insert(Vector3d::Zero(), points, &map);
  EXPECT_EQ(stats.points_total, 4u);
  EXPECT_EQ(stats.points_endpoint, 1u);
  EXPECT_EQ(stats.points_non_finite, 2u);
  EXPECT_EQ(stats.points_out_of_range, 1u);
  EXPECT_EQ(map.state(map.keyOf({1.0, 0.0, 0.0})), VoxelState::kOccupied);
}

TEST(ScanInserterTest, BadInputThrowsAndLeavesTheMapUntouched) {
  map::OccupancyMap map;
  ScanInserter inserter;
  const std::vector<Vector3f> one = {{1.0f, 0.0f, 0.0f}};
  EXPECT_THROW(inserter.insert(Vector3d::Zero(), {}, &map), InvalidArgument);
  EXPECT_THROW(inserter.insert(Vector3d(std::nan(""), 0, 0), one, &map), InvalidArgument);
  EXPECT_THROW(inserter.insert(Vector3d(1e8, 0, 0), one, &map), OutOfRange);
  EXPECT_THROW(inserter.insert(Vector3d::Zero(), one, nullptr), InvalidArgument);
  EXPECT_EQ(map.numBlocks(), 0u);
  EXPECT_THROW(ScanInserter({.max_range_m = 0.0}), InvalidArgument);
  EXPECT_THROW(ScanInserter({.max_range_m = -1.0}), InvalidArgument);
  try {
    inserter.insert(Vector3d::Zero(), {}, &map);
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pose::raycast
