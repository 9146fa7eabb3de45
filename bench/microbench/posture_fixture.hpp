#pragma once
// The posture benchmarks' scene: one candidate 4 m south of forklift_1 in factory_a, on the
// map that three level 64 × 1024 scans from there built (0.1 m voxels, ρ_max 8 m). Built
// once per process.
#include <cmath>

#include "pose/planning/posture.hpp"
#include "pose/raycast/scan_inserter.hpp"
#include "pose/sensors/lidar_model.hpp"
#include "pose/sim/sim_world.hpp"
#include "pose/sim/spot.hpp"

namespace pose::bench {

struct PostureFixture {
  map::OccupancyMap map{map::OccupancyMapOptions{.resolution_m = 0.1}};
  planning::PostureQuery query;
  PostureFixture() {
    const sim::SimWorld world = sim::buildWorld(sim::loadBuiltinScene("factory_a"));
    const sim::SpotParams spot;
    const sensors::LidarModel lidar;  // 64 × 1024
    raycast::ScanInserter inserter({.max_range_m = 8.0});
    for (double x : {6.0, 7.0, 8.0}) {
      const robot::BodyState st{x, 2.0, kPi / 2, 0.0, 0.0};
      const sensors::LidarScan scan = lidar.simulate(world.scene, sim::lidarPose(st, spot));
      inserter.insert(scan.origin_W, scan.points_W, &map);
    }
    for (size_t i = 0; i < world.spec.objects.size(); ++i) {
      if (world.spec.objects[i].name == "forklift_1") {
        const AlignedBox3f b = world.object_meshes_W[i].bounds();
        query.object_box_W = AlignedBox3d(b.min().cast<double>(), b.max().cast<double>());
      }
    }
    const robot::BodyState at{7.0, 2.0, kPi / 2, 0.0, 0.0};
    query.sensor_W = sim::lidarPose(at, spot).translation();
    query.yaw_rad = kPi / 2;
  }
};

inline const PostureFixture& postureFixture() {
  static const PostureFixture f;
  return f;
}

}  // namespace pose::bench
