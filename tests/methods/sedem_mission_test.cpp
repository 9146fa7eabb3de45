// The `sedem` planner driving simulated missions end to end: coverage, sector visits,
// determinism, and the ends of missions that cannot go on.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "pose/core/error.hpp"
#include "pose/methods/methods.hpp"
#include "pose/sim/mission_output.hpp"

#include "common/sim_worlds.hpp"
namespace pose::methods {
namespace {

using pose::test::oneTargetWorld;

using sim::MissionResult;


struct SedemRun {
  MissionResult result;
  std::unique_ptr<PlannerTour> tour;
  std::vector<Vector3d> target_centroids;  ///< of each target's S_o*
};

SedemRun runMethod(const std::string& method, const sim::SimWorld& world, uint64_t seed = 1,
                   double time_limit_s = 1200.0);
SedemRun runSedem(const sim::SimWorld& world, uint64_t seed = 1, double time_limit_s = 1200.0) {
  return runMethod("sedem", world, seed, time_limit_s);
}

SedemRun runMethod(const std::string& method, const sim::SimWorld& world, uint64_t seed, double time_limit_s) {
  const sim::SpotParams spot = methods::builtinProfile(world.spec.profile).spot;
  sim::GroundTruthOptions gt;
  gt.ray_range_m = world.spec.profile == "real" ? 3.5 : 8.0;
  const sim::GroundTruth truth = sim::buildGroundTruth(world, spot, gt);
  sim::MissionOptions o;
  o.seed = seed;
  o.time_limit_s = time_limit_s;
  SedemRun run;
  run.tour = makePlannerTour(method, world, spot, seed);
  run.result = sim::runMission(world, truth, spot, *run.tour, o);
  for (const sim::TargetTruth& t : truth.targets) {
    Vector3d c = Vector3d::Zero();
    for (const sim::SurfaceVoxel& v : t.voxels) c += (v.key.cast<double>().array() + 0.5).matrix() * truth.resolution_m;
    run.target_centroids.push_back(c / static_cast<double>(std::max<size_t>(1, t.voxels.size())));
  }
  return run;
}

}  // namespace

TEST(SedemMission, OneTargetHallIsExploredAndEverySectorVisited) {
  const sim::SimWorld world = oneTargetWorld();
  const SedemRun run = runSedem(world);
  const MissionResult& r = run.result;
  EXPECT_EQ(r.metrics.method, "sedem");
  EXPECT_GE(r.metrics.c_s, 0.90);
  EXPECT_LT(r.metrics.t_end_s, 1200.0);
  EXPECT_EQ(r.metrics.n_post, 0);  // planar: level captures only
  // Every sector that still had a candidate at the last plan was visited.
  const planning::Executor& ex = run.tour->executor();
  EXPECT_GE(ex.visitedSemanticViewpoints(), 4u);
  for (const auto& c : ex.planner().lastCandidates()) {
    EXPECT_TRUE(ex.planner().sectors().retired(c.object_id, c.sector))
        << "object " << c.object_id << " sector " << c.sector;
  }
  ASSERT_FALSE(r.compute.planner_cycle_ms.empty());
  EXPECT_FALSE(r.outputs.events.empty());
}

TEST(SedemMission, SameSeedSameMission) {
  const sim::SimWorld world = oneTargetWorld();
  const sim::SpotParams spot;
  const sim::GroundTruth truth = sim::buildGroundTruth(world, spot, {});
  auto metrics = [&](uint64_t seed) {
    auto tour = makePlannerTour("sedem", world, spot, seed);
    sim::MissionOptions o;
    o.seed = seed;
    o.time_limit_s = 120;
    o.lidar.range_noise_std_m = 0.02;
    nlohmann::json j = nlohmann::json::parse(sim::metricsJson(sim::runMission(world, truth, spot, *tour, o), truth));
    j.erase("compute");
    return j.dump();
  };
  EXPECT_EQ(metrics(3), metrics(3));
}

TEST(SedemMission, StartInsideAnObstacleEndsStuckWithAReason) {
  const sim::SimWorld world = oneTargetWorld("{x: 6, y: 6}");  // inside the machine's base
  const SedemRun run = runSedem(world, 1, 300.0);
  EXPECT_EQ(run.result.metrics.end_reason, "stuck");
  EXPECT_FALSE(run.result.metrics.finished);
  ASSERT_FALSE(run.result.outputs.events.empty());
  EXPECT_NE(run.result.outputs.events.back().second.find("stuck"), std::string::npos) << run.result.outputs.events.back().second;
  EXPECT_GT(run.result.metrics.collisions, 0u);
}

TEST(SedemMission, NoReachableFrontierEndsTheMission) {
  // The robot stands in a closed 3 × 3 m pen with 1.2 m walls inside a larger hall: it sees
  // over them (so the hall stays mostly unknown) but cannot leave.
  const sim::SimWorld world = sim::buildWorld(sim::parseScene(
      "name: pen\nsize: [20, 20]\nheight: 4\nstarts: [{x: 10, y: 10}]\n"
      "objects:\n"
      "  - {name: n, id: 1, class: wall, box: [3.4, 0.2, 1.2], pose: {x: 10, y: 11.6}}\n"
      "  - {name: s, id: 2, class: wall, box: [3.4, 0.2, 1.2], pose: {x: 10, y: 8.4}}\n"
      "  - {name: e, id: 3, class: wall, box: [0.2, 3.0, 1.2], pose: {x: 11.6, y: 10}}\n"
      "  - {name: w, id: 4, class: wall, box: [0.2, 3.0, 1.2], pose: {x: 8.4, y: 10}}\n",
      "pen.yaml", "."));
  const SedemRun run = runSedem(world, 1, 300.0);
  EXPECT_EQ(run.result.metrics.end_reason, "exploration_complete");
  EXPECT_LT(run.result.metrics.t_end_s, 300.0);
  EXPECT_FALSE(run.result.metrics.finished);
  EXPECT_LT(run.result.metrics.c_s, 0.9);
}

TEST(PostureMethods, TiltedObservationsCoverMoreOfATallTarget) {
  // The hall's target has a 3.5 m column: its top lies above the level band at 3-5 m.
  const sim::SimWorld world = oneTargetWorld();
  const SedemRun level = runSedem(world);
  for (const std::string method : {"pose-wo-vp", "sedem-5dof", "pose-wo-aa"}) {
    const SedemRun tilted = runMethod(method, world);
    EXPECT_EQ(tilted.result.metrics.method, method);
    EXPECT_GT(tilted.result.metrics.n_post, 0) << method;
    EXPECT_EQ(tilted.result.outputs.postures.size(), tilted.tour->executor().postures()) << method;  // every one executed
    EXPECT_GT(tilted.result.metrics.c_o, level.result.metrics.c_o + 0.03) << method;
  }
}

TEST(Methods, UnknownMethodIsRefusedNamingTheAvailableOnes) {
  const sim::SimWorld world = oneTargetWorld();
  try {
    (void)makePlannerTour("teleport", world, sim::SpotParams{}, 1);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("sedem"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("teleport"), std::string::npos) << e.what();
  }
}

// The integration check: sedem in factory_a finishes by the termination rule with
// C_s >= 0.90 before 1200 s (about a minute of wall time).
TEST(SedemMission, FactoryAFinishesWithSceneCoverage) {
  const sim::SimWorld world = sim::buildWorld(sim::loadBuiltinScene("factory_a"));
  const SedemRun run = runSedem(world, 1);
  const MissionResult& r = run.result;
  EXPECT_TRUE(r.metrics.finished) << r.metrics.end_reason;
  EXPECT_GE(r.metrics.c_s, 0.90);
  EXPECT_LT(r.metrics.t_eff_s, 1200.0);
  EXPECT_GT(r.metrics.c_o, 0.5);
  // Every target's reachable sectors were visited: its object model (the largest one of its
  // class near its centroid) has a retired sector for each sector it had a candidate in, and
  // no sector with a candidate was left open at the last plan.
  const planning::Executor& ex = run.tour->executor();
  for (const auto& c : ex.planner().lastCandidates()) {
    EXPECT_TRUE(ex.planner().sectors().retired(c.object_id, c.sector)) << "object " << c.object_id << " sector "
                                                                       << c.sector;
  }
  ASSERT_NE(r.outputs.objects, nullptr);
  ASSERT_EQ(run.target_centroids.size(), 5u);
  for (const Vector3d& t : run.target_centroids) {
    const semantic::ObjectModel* best = nullptr;
    for (const auto& o : r.outputs.objects->objects()) {
      if ((o->centroid() - t).head<2>().norm() > 1.5) continue;
      if (!best || o->voxelCount() > best->voxelCount()) best = o.get();
    }
    ASSERT_NE(best, nullptr) << "no object model at target " << t.transpose();
    int retired = 0;
    for (int s = 0; s < 8; ++s) retired += ex.planner().sectors().retired(best->id(), s);
    EXPECT_GE(retired, 6) << "target at " << t.transpose();
  }
}

}  // namespace pose::methods
