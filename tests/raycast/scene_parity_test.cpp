// The fast kernels on a scene's map after a mission (factory_a, the demo's scripted
// inspection tour), on every SIMD path this CPU runs: the block summaries are exact, and
// castRays, the unknown-voxel bundles and the posture grid equal their voxel-by-voxel
// references.
#include <gtest/gtest.h>

#include <cstdlib>
#include <ostream>
#include <random>
#include <string>

#include "pose/core/random.hpp"
#include "pose/planning/posture.hpp"
#include "pose/raycast/reference_queries.hpp"
#include "pose/raycast/simd.hpp"
#include "pose/sim/ground_truth.hpp"
#include "pose/sim/mission.hpp"

#ifndef POSE_SOURCE_DIR
#error "POSE_SOURCE_DIR must name the source tree (the tour file)"
#endif

namespace pose {
namespace raycast {
/// Test names and messages print the path's name.
inline void PrintTo(SimdPath p, std::ostream* os) { *os << simdPathName(p); }
}  // namespace raycast
namespace {

struct SceneMap {
  sim::MissionResult result;
  std::vector<Vector3d> positions;  ///< where Spot's LiDAR was at each scan
};

const SceneMap& factoryMap() {
  static const SceneMap s = [] {
    const sim::SimWorld world = sim::buildWorld(sim::loadBuiltinScene("factory_a"));
    const sim::SpotParams spot;
    const sim::GroundTruth truth = sim::buildGroundTruth(world, spot, {});
    sim::ScriptedTour tour(sim::loadTourFile(std::string(POSE_SOURCE_DIR) + "/scenes/tours/factory_a_inspection.yaml"));
    sim::MissionOptions o;
    o.time_limit_s = 100.0;  // the first forklift and the way to the next target: ~100 scans
    o.semantic_mapping = false;
    o.panorama_width = o.panorama_height = 0;
    SceneMap m;
    m.result = sim::runMission(world, truth, spot, tour, o, {.on_scan = [&](const map::OccupancyMap&, const robot::BodyState& st) {
                                 m.positions.push_back(sim::lidarPose(st, spot).translation());
                               }});
    return m;
  }();
  return s;
}

class ScenePaths : public ::testing::TestWithParam<raycast::SimdPath> {
 protected:
  void SetUp() override {
    if (!raycast::cpuSupports(GetParam())) GTEST_SKIP() << "this CPU cannot run " << raycast::simdPathName(GetParam());
    setenv("POSE_SIMD", raycast::simdPathName(GetParam()).c_str(), 1);
  }
  void TearDown() override { unsetenv("POSE_SIMD"); }
};

void expectSummariesExact(const SceneMap& s) {
  ASSERT_GT(s.result.outputs.map->numBlocks(), 1000u);
  EXPECT_EQ(s.result.outputs.map->checkSummaries(), "");
}

void expectCastRaysEqual(const SceneMap& s) {
  const size_t n = 100000;
  std::vector<Vector3d> o(n), d(n);
  for (size_t i = 0; i < n; ++i) {
    o[i] = s.positions[i % s.positions.size()] + 0.3 * Vector3d(uniformFromCounter(5, i, 0) - 0.5, uniformFromCounter(5, i, 1) - 0.5, 0.0);
    d[i] = Vector3d(gaussianFromCounter(6, i, 0), gaussianFromCounter(6, i, 1), gaussianFromCounter(6, i, 2));
  }
  for (raycast::UnknownPolicy p : {raycast::UnknownPolicy::kPassThrough, raycast::UnknownPolicy::kStop}) {
    const auto fast = raycast::castRays(*s.result.outputs.map, o, d, 8.0, p, true);
    const auto ref = raycast::reference::castRays(*s.result.outputs.map, o, d, 8.0, p, true);
    for (size_t i = 0; i < n; ++i) {
      ASSERT_EQ(fast[i].outcome, ref[i].outcome) << "ray " << i;
      ASSERT_EQ(fast[i].key, ref[i].key) << "ray " << i;
      ASSERT_EQ(fast[i].distance_m, ref[i].distance_m) << "ray " << i;
    }
  }
}

void expectUnknownBundlesEqual(const SceneMap& s) {
  std::vector<Vector3d> dirs;
  for (int c = 0; c < 8; ++c)
    for (int a = 0; a < 48; ++a) {
      const double el = (-22.5 + 45.0 * c / 7) * kDegToRad, az = 2 * kPi * a / 48;
      dirs.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    }
  const raycast::UnknownCountOptions o{.max_range_m = 8.0,
                                       .region_W = AlignedBox3d(Vector3d(0, 0, 0), Vector3d(30, 30, 8)),
                                       .parallel = true};
  for (size_t i = 0; i < s.positions.size(); i += 9) {
    const auto ref = raycast::reference::collectUnknownReached(*s.result.outputs.map, s.positions[i], dirs, o);
    ASSERT_EQ(raycast::collectUnknownReached(*s.result.outputs.map, s.positions[i], dirs, o), ref) << "scan " << i;
    ASSERT_EQ(raycast::countUnknownReached(*s.result.outputs.map, s.positions[i], dirs, o), ref.size());
  }
}

void expectPostureGridsEqual(const SceneMap& s) {
  const AlignedBox3d forklift(Vector3d(5.8, 5.4, 0.0), Vector3d(8.2, 6.6, 2.3));  // forklift_1 at (7, 6)
  planning::PostureGridOptions o;
  o.azimuth_step_rad *= 2;  // halves the reference's work; the kernels are the same
  std::vector<planning::PostureQuery> queries;
  for (const Vector3d& at : {Vector3d(3.5, 4.5, 0.7), Vector3d(7.0, 2.5, 0.7), Vector3d(10.5, 6.5, 0.7)}) {
    queries.push_back({at, std::atan2(6.0 - at.y(), 7.0 - at.x()), forklift});
  }
  const auto fast = planning::evaluatePostureGrid(*s.result.outputs.map, queries, o);
  for (size_t i = 0; i < queries.size(); ++i) {
    const planning::PostureGains ref = planning::evaluatePostureGridReference(*s.result.outputs.map, queries[i], o);
    EXPECT_EQ(fast[i].gains, ref.gains) << "candidate " << i;
    EXPECT_EQ(fast[i].best, ref.best);
    const planning::PostureGains walk = planning::evaluatePostureGridVoxelWalk(*s.result.outputs.map, queries[i], o);
    EXPECT_EQ(fast[i].gains, walk.gains) << "candidate " << i;
  }
}

// One test per path: each ctest process builds the mission's map once.
TEST_P(ScenePaths, KernelsEqualTheirReferencesOnTheMissionMap) {
  const SceneMap& s = factoryMap();
  expectSummariesExact(s);
  expectCastRaysEqual(s);
  expectUnknownBundlesEqual(s);
  expectPostureGridsEqual(s);
}

INSTANTIATE_TEST_SUITE_P(EveryPath, ScenePaths,
                         ::testing::Values(raycast::SimdPath::kScalar, raycast::SimdPath::kAvx2,
                                           raycast::SimdPath::kAvx512),
                         [](const auto& path) { return raycast::simdPathName(path.param); });

}  // namespace
}  // namespace pose
