// One simulated second of a mission with the default sensor settings: a 32 × 512 LiDAR
// scan from Spot driving through the scene, its insertion at ρ_max = 8 m and the coverage
// update. items = simulated seconds, so items_per_second is the speed-up over real time.
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>
#include <memory>
#include <string>

#include "pose/raycast/scan_inserter.hpp"
#include "pose/sim/mission.hpp"
#include "pose/methods/profile.hpp"

namespace pose::bench {
namespace {

struct SimFixture {
  sim::SimWorld world;
  sim::SpotParams spot;
  sim::GroundTruth truth;
  std::vector<robot::BodyState> poses;  ///< 1 s apart along a collision-free straight drive
};

const SimFixture& fixture(const std::string& scene) {
  static std::map<std::string, std::unique_ptr<SimFixture>> cache;
  auto& f = cache[scene];
  if (!f) {
    f = std::make_unique<SimFixture>();
    f->world = sim::buildWorld(sim::loadBuiltinScene(scene));
    f->spot = methods::builtinProfile(f->world.spec.profile).spot;
    f->truth = sim::buildGroundTruth(f->world, f->spot, {});
    const sim::PlanarPose& s = f->world.spec.starts.front();
    robot::BodyState st{s.x_m, s.y_m, s.yaw_rad, 0, 0};
    // Drive forward until blocked, 1 s per step, then turn back and forth.
    for (int k = 0; k < 120; ++k) {
      f->poses.push_back(st);
      robot::BodyState next = st;
      next.x_m += f->spot.speed_mps * std::cos(st.yaw_rad);
      next.y_m += f->spot.speed_mps * std::sin(st.yaw_rad);
      if (sim::footprintCollides(f->world.scene, f->spot, next.x_m, next.y_m, next.yaw_rad) ||
          !f->world.spec.bounds().contains(Vector3d(next.x_m, next.y_m, 0.0))) {
        next = st;
        next.yaw_rad = sim::wrapAngle(st.yaw_rad + 2.0);
      }
      st = next;
    }
  }
  return *f;
}

void simStep(benchmark::State& state, const std::string& scene) {
  const SimFixture& f = fixture(scene);
  const sim::MissionOptions defaults;
  const sensors::LidarModel lidar(defaults.lidar);
  for (auto _ : state) {
    state.PauseTiming();
    map::OccupancyMap m(map::OccupancyMapOptions{.resolution_m = defaults.resolution_m});
    raycast::ScanInserter inserter({.max_range_m = f.world.spec.profile == "real" ? 3.5 : defaults.ray_range_m});
    sim::CoverageTracker coverage(f.truth);
    state.ResumeTiming();
    for (size_t k = 0; k < f.poses.size(); ++k) {
      const sensors::LidarScan scan = lidar.simulate(f.world.scene, sim::lidarPose(f.poses[k], f.spot), 1, k);
      inserter.insert(scan.origin_W, scan.points_W, &m);
      coverage.update(m, inserter.lastTouchedBlocks());
    }
    benchmark::DoNotOptimize(m.numBlocks());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(f.poses.size()));
}

BENCHMARK_CAPTURE(simStep, warehouse, std::string("warehouse"))->Name("BM_SimStep/warehouse")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(simStep, factory_a, std::string("factory_a"))->Name("BM_SimStep/factory_a")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(simStep, factory_b, std::string("factory_b"))->Name("BM_SimStep/factory_b")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(simStep, machine_shop, std::string("machine_shop"))->Name("BM_SimStep/machine_shop")->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace pose::bench
