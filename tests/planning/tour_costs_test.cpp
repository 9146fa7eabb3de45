// The tour's cost matrix with the path-cost cache: after random map updates (obstacles
// added, obstacles removed, unknown space mapped free) the cached matrix equals a fresh
// one bit for bit, cycle after cycle, and the cache does answer most pairs.
#include <gtest/gtest.h>

#include <random>

#include "pose/planning/path_search.hpp"
#include "pose/planning/tour_costs.hpp"

namespace pose::planning {
namespace {

/// Marks every voxel of the box (world metres) free or occupied.
void fill(map::OccupancyMap* m, const AlignedBox3d& box, bool occupied) {
  map::VoxelKey lo, hi;
  ASSERT_TRUE(m->keyRangeOfBox(box, &lo, &hi));
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        for (int k = 0; k < 6; ++k) m->update(map::VoxelKey(x, y, z), occupied);
      }
}

TEST(TourCosts, CachedRowsEqualFreshOnesAfterRandomMapUpdates) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.5, 19.5);
  TraversabilityOptions to;
  to.bounds_W = Eigen::AlignedBox2d(Vector2d(0, 0), Vector2d(20, 20));
  TraversabilityGrid grid(to);
  map::OccupancyMap map;
  fill(&map, AlignedBox3d(Vector3d(0, 0, 0.15), Vector3d(10, 20, 0.5)), false);  // half mapped free
  std::vector<AlignedBox3d> walls;
  for (int k = 0; k < 10; ++k) {
    const Vector3d c(u(rng), u(rng), 0.3);
    walls.emplace_back(c - Vector3d(1.5, 0.15, 0.2), c + Vector3d(1.5, 0.15, 0.2));
    fill(&map, walls.back(), true);
  }
  grid.rebuild(map);
  const RobotModel robot;
  const TourCostOptions options{4, 1.2};
  PathCostCache cache;
  size_t decreases = 0;
  for (int cycle = 0; cycle < 12; ++cycle) {
    std::vector<Viewpoint> nodes;
    std::mt19937 vrng(100 + cycle / 3);  // nodes persist over a few cycles, as tours do
    std::uniform_real_distribution<double> v(0.5, 19.5);
    while (nodes.size() < 14) {
      Viewpoint vp;
      vp.position_W = Vector2d(v(vrng), v(vrng));
      const Vector2i c = grid.cellOf(vp.position_W);
      if (!grid.inside(c) || grid.blocked(c)) continue;
      vp.cell = grid.index(c);
      vp.kind = nodes.size() % 3 == 0 ? Viewpoint::Kind::kSemantic : Viewpoint::Kind::kExploration;
      vp.yaw_rad = v(vrng);
      nodes.push_back(vp);
    }
    const Vector2d robot_W(1.0, 1.0);
    const DistanceField field(grid, grid.index(grid.cellOf(robot_W)));
    const CostMatrix fresh = tourCostMatrix(grid, field, robot_W, 0.3, nodes, robot, options);
    const CostMatrix cached = tourCostMatrix(grid, field, robot_W, 0.3, nodes, robot, options, &cache);
    // Nothing changed since: every exact pair comes from the cache, none from a field.
    const size_t misses = cache.misses();
    const CostMatrix again = tourCostMatrix(grid, field, robot_W, 0.3, nodes, robot, options, &cache);
    EXPECT_EQ(cache.misses(), misses) << "cycle " << cycle;
    EXPECT_EQ(again.rowMajor(), cached.rowMajor());
    cache.endCycle();
    ASSERT_EQ(fresh.size(), cached.size());
    for (int i = 0; i < fresh.size(); ++i)
      for (int j = 0; j < fresh.size(); ++j) ASSERT_EQ(fresh(i, j), cached(i, j)) << "cycle " << cycle << " " << i << "," << j;
    // The map changes: a new wall, sometimes a wall removed (costs fall), more free space.
    const uint64_t before = grid.costDecreaseVersion();
    const Vector3d c(u(rng), u(rng), 0.3);
    fill(&map, AlignedBox3d(c - Vector3d(0.2, 1.0, 0.2), c + Vector3d(0.2, 1.0, 0.2)), true);
    if (cycle % 4 == 3) fill(&map, walls[static_cast<size_t>(cycle / 4)], false);
    fill(&map, AlignedBox3d(Vector3d(10, 0, 0.15), Vector3d(10.5 + cycle, 20, 0.5)), false);
    grid.rebuild(map);
    decreases += grid.costDecreaseVersion() != before;
  }
  EXPECT_GT(decreases, 0u) << "no update lowered a cost: the invalidation path is untested";
  EXPECT_GT(cache.hits(), cache.misses()) << "hits " << cache.hits() << ", misses " << cache.misses();
}

TEST(TourCosts, PathCostIsTheFieldsOwnCostAlongItsPath) {
  TraversabilityOptions to;
  to.bounds_W = Eigen::AlignedBox2d(Vector2d(0, 0), Vector2d(10, 10));
  TraversabilityGrid grid(to);
  map::OccupancyMap map;
  fill(&map, AlignedBox3d(Vector3d(4.0, 1.0, 0.2), Vector3d(4.4, 9.0, 0.5)), true);
  grid.rebuild(map);
  const int from = grid.index(grid.cellOf({1, 5})), to_cell = grid.index(grid.cellOf({8, 5}));
  const DistanceField f(grid, from);
  const std::vector<int> cells = f.cellsTo(to_cell);
  ASSERT_FALSE(cells.empty());
  EXPECT_EQ(pathCost(grid, cells), f.cost(to_cell));
  EXPECT_EQ(pathCost(grid, std::vector<int>{from, to_cell}), kUnreachable);  // not neighbours
}

}  // namespace
}  // namespace pose::planning
