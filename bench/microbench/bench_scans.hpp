#pragma once
// The simulated scans every microbenchmark measures: the engine's built-in demo world, an
// OS-1-like 64 × 1024 LiDAR, 12 poses along the demo loop. Built once per process.
#include <vector>

#include "pose/sensors/lidar_model.hpp"
#include "pose/sim/demo_world.hpp"

namespace pose::bench {

struct BenchScans {
  sim::DemoWorld world;
  sensors::LidarModel lidar;
  std::vector<sensors::LidarScan> scans;
  size_t total_points = 0;
};

/// The shared scans (lazily built, thread-safe).
const BenchScans& benchScans();

}  // namespace pose::bench
