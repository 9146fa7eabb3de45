// Exploration planner pieces on hand-built maps: traversability, A*, frontiers, gain,
// sector viewpoints, visibility, and the executor's end states.
#include <gtest/gtest.h>

#include <cmath>

#include "pose/planning/executor.hpp"
#include "pose/planning/exploration.hpp"
#include "pose/planning/path_search.hpp"
#include "pose/planning/semantic_viewpoints.hpp"
#include "pose/planning/traversability.hpp"

namespace pose::planning {
namespace {

constexpr double kRes = 0.1;

struct VoxelKeyRange {
  map::VoxelKey lo, hi;
};

/// Marks every voxel of the box (world metres) free or occupied.
void fill(map::OccupancyMap* m, const AlignedBox3d& box, bool occupied) {
  VoxelKeyRange r;
  ASSERT_TRUE(m->keyRangeOfBox(box, &r.lo, &r.hi));
  for (int z = r.lo.z(); z <= r.hi.z(); ++z)
    for (int y = r.lo.y(); y <= r.hi.y(); ++y)
      for (int x = r.lo.x(); x <= r.hi.x(); ++x) {
        for (int k = 0; k < 4; ++k) m->update(map::VoxelKey(x, y, z), occupied);
      }
}

/// Every allocated block of the map, packed, as a scan that touched them all reports them.
std::vector<uint64_t> allBlocks(const map::OccupancyMap& m) {
  std::vector<uint64_t> all;
  for (const auto& b : m.sortedBlockIndices()) all.push_back(map::packBlock(b));
  return all;
}

TraversabilityGrid gridOver(double sx, double sy) {
  TraversabilityOptions o;
  o.bounds_W = Eigen::AlignedBox2d(Vector2d(0, 0), Vector2d(sx, sy));
  return TraversabilityGrid(o);
}

}  // namespace

// A box of known-free space [0,5]² inside [0,10]² unknown: the frontier is its open boundary.
TEST(Frontiers, BoundaryOfKnownFreeSpace) {
  map::OccupancyMap m({.resolution_m = kRes});
  fill(&m, AlignedBox3d(Vector3d(0.0, 0.0, 0.0), Vector3d(5.0, 5.0, 1.0)), false);
  TraversabilityGrid g = gridOver(10, 10);
  g.rebuild(m);
  EXPECT_EQ(g.state(g.cellOf({2.5, 2.5})), CellState::kFree);
  EXPECT_EQ(g.state(g.cellOf({7.5, 7.5})), CellState::kUnknown);
  const std::vector<FrontierCluster> fr = findFrontiers(g, 3);
  ASSERT_EQ(fr.size(), 1u);  // the L along x = 5 and y = 5 is one 8-connected cluster
  EXPECT_EQ(fr[0].cells.size(), 25u + 25u - 1u);
  for (int i : fr[0].cells) {
    const Vector2d c = g.centerOf(g.cellOfIndex(i));
    EXPECT_TRUE(std::abs(c.x() - 4.9) < 1e-6 || std::abs(c.y() - 4.9) < 1e-6) << c.transpose();
  }
  // A wall along the known region's east side: that edge is no frontier any more.
  fill(&m, AlignedBox3d(Vector3d(5.0, 0.0, 0.0), Vector3d(5.2, 5.0, 1.0)), true);
  g.rebuild(m);
  const std::vector<FrontierCluster> fr2 = findFrontiers(g, 3);
  ASSERT_EQ(fr2.size(), 1u);
  for (int i : fr2[0].cells) EXPECT_NEAR(g.centerOf(g.cellOfIndex(i)).y(), 4.9, 1e-6);
}

TEST(Traversability, IncrementalUpdateMatchesRebuild) {
  map::OccupancyMap m({.resolution_m = kRes});
  fill(&m, AlignedBox3d(Vector3d(0, 0, 0), Vector3d(6, 6, 1)), false);
  TraversabilityGrid inc = gridOver(10, 10);
  inc.rebuild(m);
  // New obstacle; only its blocks are passed to update().
  const AlignedBox3d wall(Vector3d(3, 1, 0), Vector3d(3.3, 5, 0.8));
  fill(&m, wall, true);
  VoxelKeyRange r;
  ASSERT_TRUE(m.keyRangeOfBox(wall, &r.lo, &r.hi));
  std::vector<uint64_t> touched;
  for (int z = r.lo.z(); z <= r.hi.z(); z += 8)
    for (int y = r.lo.y(); y <= r.hi.y() + 7; y += 8)
      for (int x = r.lo.x(); x <= r.hi.x() + 7; x += 8) touched.push_back(map::packBlock(map::blockOf({x, y, z})));
  inc.update(m, touched);
  TraversabilityGrid full = gridOver(10, 10);
  full.rebuild(m);
  for (int i = 0; i < full.numCells(); ++i) ASSERT_EQ(inc.state(i), full.state(i)) << i;
  EXPECT_GT(inc.lastChangedCells(), 0u);
  EXPECT_TRUE(inc.blocked(inc.cellOf({3.15, 3.0})));
  EXPECT_TRUE(inc.blocked(inc.cellOf({3.55, 3.0})));   // inflation
  EXPECT_FALSE(inc.blocked(inc.cellOf({4.5, 3.0})));
}

TEST(PathSearch, ShortestAroundAWallAndRefusesCollisions) {
  map::OccupancyMap m({.resolution_m = kRes});
  fill(&m, AlignedBox3d(Vector3d(0, 0, 0), Vector3d(10, 10, 1)), false);
  fill(&m, AlignedBox3d(Vector3d(4.9, 0, 0), Vector3d(5.1, 7, 1)), true);  // wall x = 5, y < 7
  TraversabilityGrid g = gridOver(10, 10);
  g.rebuild(m);
  const int a = g.index(g.cellOf({2.0, 2.0})), b = g.index(g.cellOf({8.0, 2.0}));
  const std::vector<int> path = findPath(g, a, b);
  ASSERT_FALSE(path.empty());
  for (int c : path) EXPECT_FALSE(g.blocked(c));
  // Around the wall's end (7 m + clearance): at least the two straight legs to (5, 7.5).
  const double lower = 2.0 * std::hypot(3.0, 5.5);
  const double len = pathLength(g, path);
  EXPECT_GT(len, lower - 0.2);
  EXPECT_LT(len, lower * 1.25);
  // Dijkstra agrees with A* on the weighted cost.
  const DistanceField f(g, a);
  EXPECT_TRUE(f.reached(b));
  EXPECT_NEAR(pathLength(g, f.cellsTo(b)), len, 0.5);
  // A goal inside the wall has no path; a walled-in goal neither.
  EXPECT_TRUE(findPath(g, a, g.index(g.cellOf({5.0, 3.0}))).empty());
  EXPECT_FALSE(f.reached(g.index(g.cellOf({5.0, 3.0}))));
  // The simplified path never cuts through blocked cells.
  const std::vector<Vector2d> wps = simplifyPath(g, path);
  ASSERT_GE(wps.size(), 3u);
  for (size_t k = 1; k < wps.size(); ++k) EXPECT_TRUE(g.segmentClear(wps[k - 1], wps[k]));
}

TEST(PathSearch, PlansThroughUnknownSpace) {
  map::OccupancyMap m({.resolution_m = kRes});
  fill(&m, AlignedBox3d(Vector3d(0, 0, 0), Vector3d(3, 10, 1)), false);  // the rest is unknown
  TraversabilityGrid g = gridOver(10, 10);
  g.rebuild(m);
  const std::vector<int> path = findPath(g, g.index(g.cellOf({1, 1})), g.index(g.cellOf({8, 8})));
  ASSERT_FALSE(path.empty());
  EXPECT_NEAR(pathLength(g, path), std::hypot(7.0, 7.0), 0.3);
}

TEST(Gain, FacingAnUnknownRoomBeatsFacingAWall) {
  // A known-free corridor y in [0, 2]; north of it, at x < 5 an unknown room, at x > 5 a wall.
  map::OccupancyMap m({.resolution_m = kRes});
  fill(&m, AlignedBox3d(Vector3d(0, 0, 0), Vector3d(10, 2, 3)), false);
  fill(&m, AlignedBox3d(Vector3d(5, 2, 0), Vector3d(10, 2.2, 3)), true);
  fill(&m, AlignedBox3d(Vector3d(0, -0.2, 0), Vector3d(10, 0, 3)), true);
  TraversabilityGrid g = gridOver(10, 10);
  g.rebuild(m);
  GainOptions go;
  go.region_W = AlignedBox3d(Vector3d(0, 0, 0), Vector3d(10, 10, 3));
  GainEvaluator gains(go);
  const double room = gains.gainAt(m, g, g.index(g.cellOf({2.5, 1.0})));
  const double wall = gains.gainAt(m, g, g.index(g.cellOf({7.5, 1.0})));
  EXPECT_GT(room, 1000.0);
  EXPECT_GT(room, 3.0 * wall);
  // Cached: the same query does not cast again; invalidation near the robot drops it.
  const size_t evals = gains.evaluations();
  (void)gains.gainAt(m, g, g.index(g.cellOf({2.5, 1.0})));
  EXPECT_EQ(gains.evaluations(), evals);
  gains.invalidateAround(g, {2.0, 1.0}, {3.0, 1.0}, 1.0);  // too fresh to drop
  (void)gains.gainAt(m, g, g.index(g.cellOf({2.5, 1.0})));
  EXPECT_EQ(gains.evaluations(), evals);
  gains.invalidateAround(g, {2.0, 1.0}, {3.0, 1.0}, 10.0);
  (void)gains.gainAt(m, g, g.index(g.cellOf({2.5, 1.0})));
  EXPECT_EQ(gains.evaluations(), evals + 1);
}

TEST(SemanticViewpoints, SectorGeometry) {
  SemanticViewpointOptions o;
  const Vector3d c(10, 10, 1);
  const std::vector<SemanticCandidate> cands = sectorCandidates(7, c, o);
  ASSERT_EQ(cands.size(), 8u * 3u);
  semantic::ObjectModel model(7, 1, kRes, 8);
  sensors::Detection d;
  d.class_id = 1;
  d.points_W = {Vector3f(10.0f, 10.0f, 1.0f)};
  d.mask_pixels = 10;
  model.integrate(d, cv::Mat(), Isometry3d::Identity(), 0.0);
  for (const SemanticCandidate& v : cands) {
    EXPECT_NEAR((v.position_W - c.head<2>()).norm(), v.standoff_m, 1e-9);
    // Base yaw faces the centroid.
    const Vector2d to_c = (c.head<2>() - v.position_W).normalized();
    EXPECT_NEAR(std::cos(v.yaw_rad), to_c.x(), 1e-9);
    EXPECT_NEAR(std::sin(v.yaw_rad), to_c.y(), 1e-9);
    EXPECT_EQ(model.sectorOf(Vector3d(v.position_W.x(), v.position_W.y(), 1.0)), v.sector);
  }
  // Retirement: the best per sector skips retired sectors.
  std::vector<SemanticCandidate> scored = cands;
  for (size_t k = 0; k < scored.size(); ++k) scored[k].score_px2 = 1000.0 + static_cast<double>(k % 3);
  SectorBook book;
  EXPECT_EQ(bestPerSector(scored, book).size(), 8u);
  book.retire(7, 2);
  const std::vector<SemanticCandidate> best = bestPerSector(scored, book);
  ASSERT_EQ(best.size(), 7u);
  for (const SemanticCandidate& v : best) {
    EXPECT_NE(v.sector, 2);
    EXPECT_DOUBLE_EQ(v.standoff_m, 5.0);  // the highest score of its sector
  }
}

TEST(SemanticViewpoints, OccludedCandidateScoresZero) {
  // An object (a 1 m cube of occupied voxels) at (5, 5); a wall between it and one camera.
  map::OccupancyMap m({.resolution_m = kRes});
  fill(&m, AlignedBox3d(Vector3d(0, 0, 0), Vector3d(10, 10, 2)), false);
  const AlignedBox3d cube(Vector3d(4.5, 4.5, 0.3), Vector3d(5.5, 5.5, 1.3));
  fill(&m, cube, true);
  fill(&m, AlignedBox3d(Vector3d(6.5, 3.0, 0), Vector3d(6.7, 7.0, 2.0)), true);
  semantic::ObjectModel model(1, 1, kRes, 8);
  sensors::Detection d;
  d.class_id = 1;
  for (double z = 0.35; z < 1.3; z += 0.1)
    for (double y = 4.55; y < 5.5; y += 0.1) {
      d.points_W.emplace_back(4.55f, static_cast<float>(y), static_cast<float>(z));  // west face
      d.points_W.emplace_back(5.45f, static_cast<float>(y), static_cast<float>(z));  // east face
    }
  d.mask_pixels = 100;
  model.integrate(d, cv::Mat(), Isometry3d::Identity(), 0.0);
  SemanticViewpointOptions o;
  const double open = visibilityScore(m, model, Vector3d(1.0, 5.0, 0.8), o);   // west, clear view
  const double hidden = visibilityScore(m, model, Vector3d(9.0, 5.0, 0.8), o);  // east, behind the wall
  EXPECT_GT(open, o.min_score_px2);
  EXPECT_EQ(hidden, 0.0);
}

TEST(Executor, EndsWhenNothingIsLeftToExplore) {
  // The robot stands in a closed, fully known room: no frontier, no object.
  map::OccupancyMap m({.resolution_m = kRes});
  fill(&m, AlignedBox3d(Vector3d(0, 0, 0), Vector3d(4, 4, 2)), false);
  fill(&m, AlignedBox3d(Vector3d(-0.2, -0.2, 0), Vector3d(4.2, 0, 2)), true);
  fill(&m, AlignedBox3d(Vector3d(-0.2, 4, 0), Vector3d(4.2, 4.2, 2)), true);
  fill(&m, AlignedBox3d(Vector3d(-0.2, 0, 0), Vector3d(0, 4, 2)), true);
  fill(&m, AlignedBox3d(Vector3d(4, 0, 0), Vector3d(4.2, 4, 2)), true);
  PlannerConfig cfg;
  cfg.bounds_W = AlignedBox3d(Vector3d(0, 0, 0), Vector3d(4, 4, 2));
  Executor ex(cfg, RobotModel{});
  ExecutorInput in;
  in.map = &m;
  in.position_W = {2, 2};
  ASSERT_TRUE(ex.next(in).has_value());  // the initial observation
  const std::vector<uint64_t> all = allBlocks(m);
  in.touched_blocks = all;
  EXPECT_FALSE(ex.next(in).has_value());
  EXPECT_EQ(ex.endReason(), "exploration_complete");
  EXPECT_EQ(ex.state(), Executor::State::kDone);
  EXPECT_FALSE(ex.next(in).has_value());  // stays done
}

TEST(Executor, RepeatedBlocksEndAsStuckNotAHang) {
  // Open known floor with unknown beyond: there is always a frontier to go to, but every
  // leg is reported blocked and the robot never moves.
  map::OccupancyMap m({.resolution_m = kRes});
  fill(&m, AlignedBox3d(Vector3d(0, 0, 0), Vector3d(6, 6, 1)), false);
  PlannerConfig cfg;
  cfg.bounds_W = AlignedBox3d(Vector3d(0, 0, 0), Vector3d(20, 20, 3));
  Executor ex(cfg, RobotModel{});
  ExecutorInput in;
  in.map = &m;
  in.position_W = {3, 3};
  const std::vector<uint64_t> all = allBlocks(m);
  int calls = 0;
  std::optional<robot::Command> cmd;
  do {
    in.t_s = calls;
    in.touched_blocks = calls == 1 ? std::span<const uint64_t>(all) : std::span<const uint64_t>();
    cmd = ex.next(in);
    in.blocked = cmd && cmd->kind != robot::Command::Kind::kCapture;
    ++calls;
  } while (cmd && calls < 200);
  EXPECT_FALSE(cmd.has_value());
  EXPECT_LT(calls, 200);
  EXPECT_EQ(ex.endReason(), "stuck");
  ASSERT_FALSE(ex.events().empty());
  EXPECT_NE(ex.events().back().text.find("stuck"), std::string::npos);
}

TEST(Executor, ReplansWhenALegBecomesBlocked) {
  map::OccupancyMap m({.resolution_m = kRes});
  fill(&m, AlignedBox3d(Vector3d(0, 0, 0), Vector3d(12, 4, 1)), false);
  PlannerConfig cfg;
  cfg.bounds_W = AlignedBox3d(Vector3d(0, 0, 0), Vector3d(12, 12, 3));
  Executor ex(cfg, RobotModel{});
  ExecutorInput in;
  in.map = &m;
  in.position_W = {1, 2};
  const std::vector<uint64_t> all = allBlocks(m);
  ASSERT_TRUE(ex.next(in));  // initial observation
  in.touched_blocks = all;
  const std::optional<robot::Command> first = ex.next(in);
  ASSERT_TRUE(first.has_value());
  EXPECT_EQ(first->kind, robot::Command::Kind::kMove);
  EXPECT_LE(std::hypot(first->x_m - 1, first->y_m - 2), 1.5 + 1e-9);
  const size_t cycles = ex.cycleTimesMs().size();
  // An obstacle appears right on the leg; the next call must re-plan and steer around it.
  const Vector2d mid = (Vector2d(1, 2) + Vector2d(first->x_m, first->y_m)) / 2;
  fill(&m, AlignedBox3d(Vector3d(mid.x() - 0.1, mid.y() - 0.1, 0), Vector3d(mid.x() + 0.1, mid.y() + 0.1, 1)), true);
  in.t_s = 0.5;
  const std::optional<robot::Command> second = ex.next(in);
  ASSERT_TRUE(second.has_value());
  EXPECT_GT(ex.cycleTimesMs().size(), cycles);
  EXPECT_TRUE(ex.planner().grid().segmentClear(Vector2d(1, 2) + (Vector2d(second->x_m, second->y_m) - Vector2d(1, 2)).normalized() * 0.3,
                                               Vector2d(second->x_m, second->y_m)));
}

}  // namespace pose::planning
