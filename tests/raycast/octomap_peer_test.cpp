// Peer check: our map and OctoMap, fed the same simulated scans at the same resolution and
// range, must agree on the state of at least 99 % of the voxels that either one knows.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <unordered_map>

#include <octomap/OcTree.h>

#include "pose/map/occupancy_map.hpp"
#include "pose/raycast/scan_inserter.hpp"
#include "pose/sensors/lidar_model.hpp"
#include "pose/sim/demo_world.hpp"

namespace pose {
namespace {

struct KeyHash {
  size_t operator()(const map::VoxelKey& k) const {
    return (static_cast<size_t>(static_cast<uint32_t>(k.x())) * 73856093u) ^
           (static_cast<size_t>(static_cast<uint32_t>(k.y())) * 19349663u) ^
           (static_cast<size_t>(static_cast<uint32_t>(k.z())) * 83492791u);
  }
};
using StateByKey = std::unordered_map<map::VoxelKey, map::VoxelState, KeyHash>;

/// Every finest-resolution voxel OctoMap knows, with pruned leaves expanded.
/// Our key of a point is floor(p / res); OctoMap's is that plus 2^15, so the cell centre
/// coordinates convert exactly.
StateByKey octomapStates(const octomap::OcTree& tree, double res) {
  StateByKey out;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    const double size = it.getSize();
    const int n = static_cast<int>(std::lround(size / res));
    const octomap::point3d c = it.getCoordinate();
    const double half = 0.5 * size;
    const map::VoxelState s =
        tree.isNodeOccupied(*it) ? map::VoxelState::kOccupied : map::VoxelState::kFree;
    for (int dz = 0; dz < n; ++dz)
      for (int dy = 0; dy < n; ++dy)
        for (int dx = 0; dx < n; ++dx) {
          const map::VoxelKey k(
              static_cast<int>(std::floor((c.x() - half + (dx + 0.5) * res) / res)),
              static_cast<int>(std::floor((c.y() - half + (dy + 0.5) * res) / res)),
              static_cast<int>(std::floor((c.z() - half + (dz + 0.5) * res) / res)));
          out.emplace(k, s);
        }
  }
  return out;
}

double agreementForRange(double max_range_m) {
  constexpr double kRes = 0.1;
  const sim::DemoWorld world = sim::makeDemoWorld(12);
  const sensors::LidarModel lidar;  // 64 × 1024
  map::OccupancyMap ours(map::OccupancyMapOptions{.resolution_m = kRes});
  raycast::ScanInserter inserter(raycast::ScanInsertOptions{.max_range_m = max_range_m});
  octomap::OcTree tree(kRes);

  for (size_t i = 0; i < world.trajectory.size(); ++i) {
    const sensors::LidarScan scan = lidar.simulate(world.scene, world.trajectory[i], 0, i);
    inserter.insert(scan.origin_W, scan.points_W, &ours);
    octomap::Pointcloud cloud;
    cloud.reserve(scan.points_W.size());
    for (const Vector3f& p : scan.points_W) cloud.push_back(p.x(), p.y(), p.z());
    const octomap::point3d origin(static_cast<float>(scan.origin_W.x()),
                                  static_cast<float>(scan.origin_W.y()),
                                  static_cast<float>(scan.origin_W.z()));
    tree.insertPointCloud(cloud, origin, max_range_m, /*lazy_eval=*/false, /*discretize=*/false);
  }

  const StateByKey peer = octomapStates(tree, kRes);
  size_t union_count = 0, agree = 0, only_ours = 0, only_peer = 0, conflicting = 0;
  map::OccupancyMap::ConstAccessor acc(ours);
  ours.forEachKnownVoxel([&](const map::VoxelKey& key, int16_t raw) {
    ++union_count;
    const map::VoxelState s = ours.stateOf(raw);
    const auto it = peer.find(key);
    if (it == peer.end()) {
      ++only_ours;
    } else if (it->second == s) {
      ++agree;
    } else {
      ++conflicting;
    }
  });
  for (const auto& [key, s] : peer) {
    if (acc.state(key) == map::VoxelState::kUnknown) {
      ++union_count;
      ++only_peer;
    }
  }
  const double agreement = static_cast<double>(agree) / static_cast<double>(union_count);
  std::printf(
      "[ octomap peer ] range %.0f m: %zu voxels known to either, %.4f%% same state "
      "(%zu only ours, %zu only OctoMap, %zu different state)\n",
      max_range_m, union_count, 100.0 * agreement, only_ours, only_peer, conflicting);
  return agreement;
}

TEST(OctomapPeer, AgreesOnAtLeast99PercentAt8m) { EXPECT_GE(agreementForRange(8.0), 0.99); }

TEST(OctomapPeer, AgreesOnAtLeast99PercentAt15m) { EXPECT_GE(agreementForRange(15.0), 0.99); }

}  // namespace
}  // namespace pose
