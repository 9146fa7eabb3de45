#include "bench_scans.hpp"

namespace pose::bench {

const BenchScans& benchScans() {
  static const BenchScans scans = [] {
    BenchScans s{sim::makeDemoWorld(12), sensors::LidarModel{}, {}, 0};
    for (size_t i = 0; i < s.world.trajectory.size(); ++i) {
      s.scans.push_back(s.lidar.simulate(s.world.scene, s.world.trajectory[i], 0, i));
      s.total_points += s.scans.back().points_W.size();
    }
    return s;
  }();
  return scans;
}

}  // namespace pose::bench
