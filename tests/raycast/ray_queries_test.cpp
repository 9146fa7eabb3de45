#include "pose/raycast/ray_queries.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <tuple>

#include "pose/core/error.hpp"
#include "pose/raycast/ray_walker.hpp"

namespace pose::raycast {
namespace {

using map::VoxelKey;
using map::VoxelState;
constexpr double kDistanceToleranceM = 1e-9;

/// Map with everything free in [-2, 2]³ except a wall of occupied voxels at key x = 10.
map::OccupancyMap wallMap() {
  map::OccupancyMap map;
  for (int z = -20; z < 20; ++z)
    for (int y = -20; y < 20; ++y)
      for (int x = -20; x < 20; ++x) map.update({x, y, z}, x == 10);
  return map;
}

TEST(CastRayTest, HitsTheWallAtTheVoxelEntryDistance) {
  const map::OccupancyMap map = wallMap();
  const RayCastResult r = castRay(map, {0.05, 0.05, 0.05}, {1, 0, 0}, 5.0);
  ASSERT_EQ(r.outcome, RayCastResult::Outcome::kOccupied);
  EXPECT_EQ(r.key, VoxelKey(10, 0, 0));
  EXPECT_NEAR(r.distance_m, 0.95, kDistanceToleranceM);
  // Away from the wall: no hit inside the free cube, then unknown space.
  const RayCastResult away = castRay(map, {0.05, 0.05, 0.05}, {-1, 0, 0}, 5.0);
  EXPECT_EQ(away.outcome, RayCastResult::Outcome::kNoHit);
  const RayCastResult stop = castRay(map, {0.05, 0.05, 0.05}, {-1, 0, 0}, 5.0, UnknownPolicy::kStop);
  ASSERT_EQ(stop.outcome, RayCastResult::Outcome::kUnknown);
  EXPECT_EQ(stop.key, VoxelKey(-21, 0, 0));
  EXPECT_NEAR(stop.distance_m, 2.05, kDistanceToleranceM);
  // Short range: stops before the wall.
  EXPECT_EQ(castRay(map, {0.05, 0.05, 0.05}, {2, 0, 0}, 0.5).outcome,
            RayCastResult::Outcome::kNoHit);
}

TEST(CastRayTest, RejectsBadInput) {
  const map::OccupancyMap map;
  EXPECT_THROW(castRay(map, {0, 0, 0}, {0, 0, 0}, 1.0), InvalidArgument);
  EXPECT_THROW(castRay(map, {std::nan(""), 0, 0}, {1, 0, 0}, 1.0), InvalidArgument);
  EXPECT_THROW(castRay(map, {0, 0, 0}, {1, 0, 0}, -1.0), InvalidArgument);
  EXPECT_THROW(castRay(map, {1e9, 0, 0}, {1, 0, 0}, 1.0), OutOfRange);
}

/// Slow obvious reference: walk each ray, collect unknown keys in a std::set.
size_t referenceUnknownCount(const map::OccupancyMap& map, const Vector3d& origin,
                             const std::vector<Vector3d>& dirs, double range,
                             const std::optional<AlignedBox3d>& region) {
  std::set<std::tuple<int, int, int>> seen;
  for (const Vector3d& d : dirs) {
    RayWalker w(origin, origin + d * range, 1.0 / map.resolution());
    VoxelKey k;
    while (w.step(&k)) {
      const VoxelState s = map.state(k);
      if (s == VoxelState::kOccupied) break;
      if (s != VoxelState::kUnknown) continue;
      if (region && !region->contains(map.centerOf(k))) continue;
      seen.insert({k.x(), k.y(), k.z()});
    }
  }
  return seen.size();
}

TEST(CountUnknownReachedTest, MatchesReferenceOnRandomMapsSerialAndParallel) {
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> coord(-30, 30);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    map::OccupancyMap map;
    for (int i = 0; i < 20000; ++i) {
      map.update({coord(rng), coord(rng), coord(rng)}, std::bernoulli_distribution(0.1)(rng));
    }
    std::vector<Vector3d> dirs(2000);
    for (Vector3d& d : dirs) d = Vector3d(u(rng), u(rng), u(rng)).normalized();
    const Vector3d origin(0.01, 0.02, 0.03);
    for (const auto& region : {std::optional<AlignedBox3d>{},
                               std::optional<AlignedBox3d>{AlignedBox3d(
                                   Vector3d(0.5, -1.0, -1.0), Vector3d(2.0, 1.0, 1.0))}}) {
      const size_t expected = referenceUnknownCount(map, origin, dirs, 3.0, region);
      for (bool parallel : {false, true}) {
        UnknownCountOptions o{.max_range_m = 3.0, .region_W = region, .parallel = parallel};
        EXPECT_EQ(countUnknownReached(map, origin, dirs, o), expected)
            << "trial " << trial << " parallel " << parallel;
      }
    }
  }
}

TEST(CountUnknownReachedTest, OccupiedVoxelsOccludeWhatLiesBehind) {
  const map::OccupancyMap map = wallMap();  // wall at x = 1.0 .. 1.1, unknown beyond x = 2
  const std::vector<Vector3d> dirs = {{1, 0, 0}, {-1, 0, 0}};
  const size_t n = countUnknownReached(map, {0.05, 0.05, 0.05}, dirs, {.max_range_m = 4.0, .region_W = std::nullopt});
  // +x is blocked by the wall; -x reaches unknown from x = -2.0 to -3.95: 20 voxels.
  EXPECT_EQ(n, 20u);
}

}  // namespace
}  // namespace pose::raycast
