// Exploration gain g(n) (POSE eq. 9): one evaluation at 8 m, 0.1 m voxels, 384 rays, on the
// map of a warehouse `sedem` mission stopped at 300 s (about half way), at a frontier
// sample — the two-level walk into a bitset window against the voxel-by-voxel walk into a
// block hash (the code before this change), in the same run.
#include <benchmark/benchmark.h>

#include <cstdio>

#include "pose/methods/methods.hpp"
#include "pose/planning/exploration.hpp"
#include "pose/raycast/reference_queries.hpp"
#include "pose/sim/ground_truth.hpp"
#include "pose/sim/mission.hpp"

namespace pose::bench {
namespace {

struct GainFixture {
  std::unique_ptr<map::OccupancyMap> map;
  std::unique_ptr<planning::ExplorationPlanner> planner;
  planning::GainOptions options;
  int cell = -1;
  GainFixture() {
    const sim::SimWorld world = sim::buildWorld(sim::loadBuiltinScene("warehouse"));
    const sim::SpotParams spot;
    const sim::GroundTruth truth = sim::buildGroundTruth(world, spot, {});
    sim::MissionOptions o;
    o.time_limit_s = 300.0;
    o.semantic_mapping = false;
    o.panorama_width = o.panorama_height = 0;
    auto tour = methods::makePlannerTour("sedem", world, spot, 1, {}, false);
    sim::MissionResult r = sim::runMission(world, truth, spot, *tour, o);
    map = std::move(r.outputs.map);
    const planning::PlannerConfig cfg = methods::plannerConfig("sedem", world, 1);
    const planning::RobotModel robot = methods::robotModel(spot);
    planner = std::make_unique<planning::ExplorationPlanner>(cfg, robot);
    std::vector<uint64_t> all;
    for (const map::BlockIndex& b : map->sortedBlockIndices()) all.push_back(map::packBlock(b));
    planner->integrate(*map, all, planning::Vector2d::Zero(), planning::Vector2d::Zero(), 0.0);
    options = cfg.gain;
    options.region_W = cfg.bounds_W;
    options.sensor_height_m = robot.lidar_height_m;
    // The frontier cell nearest to the biggest cluster's centroid, where g(n) is evaluated.
    const auto clusters = planning::findFrontiers(planner->grid(), cfg.min_frontier_cells);
    size_t biggest = 0;
    for (size_t k = 0; k < clusters.size(); ++k)
      if (clusters[k].cells.size() > clusters[biggest].cells.size()) biggest = k;
    double best = 1e18;
    for (int c : clusters.at(biggest).cells) {
      const double d = (planner->grid().centerOf(planner->grid().cellOfIndex(c)) - clusters[biggest].centroid_W).norm();
      if (d < best) best = d, cell = c;
    }
  }
  Vector3d sensor() const {
    const planning::Vector2d p = planner->grid().centerOf(planner->grid().cellOfIndex(cell));
    return {p.x(), p.y(), options.sensor_height_m};
  }
};

const GainFixture& fixture() {
  static const GainFixture f;
  return f;
}

/// One g(n) through the planner's evaluator (cold cache): the two-level walk.
void BM_ExplorationGain(benchmark::State& state) {
  const GainFixture& f = fixture();
  planning::GainEvaluator gains(f.options);
  double g = 0.0;
  for (auto _ : state) {
    gains.clear();
    g = gains.gainAt(*f.map, f.planner->grid(), f.cell);
    benchmark::DoNotOptimize(g);
  }
  state.counters["gain"] = g;
  state.counters["rays"] = static_cast<double>(gains.directions().size());
}
BENCHMARK(BM_ExplorationGain)->Unit(benchmark::kMillisecond);

/// The same rays walked voxel by voxel into a block hash, keys sorted (the code before).
void BM_ExplorationGain_VoxelWalk(benchmark::State& state) {
  const GainFixture& f = fixture();
  const planning::GainEvaluator gains(f.options);
  raycast::UnknownCountOptions uo{.max_range_m = f.options.range_m, .region_W = f.options.region_W, .parallel = false};
  size_t n = 0;
  for (auto _ : state) {
    n = raycast::reference::collectUnknownReached(*f.map, f.sensor(), gains.directions(), uo).size();
    benchmark::DoNotOptimize(n);
  }
  state.counters["gain"] = static_cast<double>(n);
}
BENCHMARK(BM_ExplorationGain_VoxelWalk)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace pose::bench
