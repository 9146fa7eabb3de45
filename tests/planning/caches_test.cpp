// The generation-keyed caches of the posture grid and the exploration gains: a candidate
// (or ray) whose blocks did not change returns the cached result, one whose blocks changed
// is recomputed, and both equal a cold evaluation.
#include <gtest/gtest.h>

#include <random>

#include "common/test_maps.hpp"
#include "pose/planning/posture_cache.hpp"
#include "pose/raycast/reach_cache.hpp"

namespace pose::planning {
namespace {

/// A hall map: free space in [-6, 6]² × [0, 3) m with a few random occupied voxels, the rest
/// unknown; objects are boxes inside it.
map::OccupancyMap hallMap(uint32_t seed) {
  map::OccupancyMap m({.resolution_m = 0.1});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int z = 0; z < 30; ++z)
    for (int y = -60; y < 60; ++y)
      for (int x = -60; x < 60; ++x) {
        const double r = u(rng);
        if (r < 0.6) m.update({x, y, z}, false);
        if (r > 0.998) m.update({x, y, z}, true);
      }
  return m;
}

std::vector<PostureQuery> candidatesAround(const AlignedBox3d& object, int n) {
  std::vector<PostureQuery> out;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * kPi * i / n;
    const Vector3d c = object.center();
    out.push_back({Vector3d(c.x() + 3.5 * std::cos(a), c.y() + 3.5 * std::sin(a), 0.7), a + kPi, object});
  }
  return out;
}

void expectSameGains(const std::vector<PostureGains>& a, const std::vector<PostureGains>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].gains, b[i].gains) << "candidate " << i;
    EXPECT_EQ(a[i].best, b[i].best);
    EXPECT_EQ(a[i].adopt, b[i].adopt);
    EXPECT_EQ(a[i].rays_cast, b[i].rays_cast);
  }
}

TEST(PostureGridCache, UnchangedBlocksReturnTheCachedGridChangedOnesAreRecomputed) {
  map::OccupancyMap m = hallMap(3);
  PostureGridOptions o;
  o.azimuth_step_rad *= 4;  // a coarser lattice keeps the test quick
  o.elevation_step_rad *= 2;
  const AlignedBox3d left(Vector3d(-4.0, -0.5, 0.0), Vector3d(-3.0, 0.5, 2.0));
  const AlignedBox3d right(Vector3d(3.0, -0.5, 0.0), Vector3d(4.0, 0.5, 2.0));
  std::vector<PostureQuery> queries = candidatesAround(left, 4);
  for (const PostureQuery& q : candidatesAround(right, 4)) queries.push_back(q);
  PostureGridCache cache(o);
  expectSameGains(cache.evaluate(m, queries), evaluatePostureGrid(m, queries, o));
  EXPECT_EQ(cache.misses(), 8u);
  EXPECT_EQ(cache.hits(), 0u);
  // Nothing changed: every grid comes from the cache.
  expectSameGains(cache.evaluate(m, queries), evaluatePostureGrid(m, queries, o));
  EXPECT_EQ(cache.hits(), 8u);
  // Occupy voxels inside the left object's box: its candidates are recomputed (and see the
  // change), the right object's are not.
  const std::vector<PostureGains> before = evaluatePostureGrid(m, queries, o);
  for (int z = 0; z < 20; ++z)
    for (int k = 0; k < 4; ++k) m.update(m.keyOf(Vector3d(-3.45, 0.05, 0.05 + 0.1 * z)), true);
  const std::vector<PostureGains> cold = evaluatePostureGrid(m, queries, o);
  expectSameGains(cache.evaluate(m, queries), cold);
  EXPECT_EQ(cache.misses(), 8u + 4u);
  EXPECT_EQ(cache.hits(), 8u + 4u);
  bool changed = false;
  for (size_t i = 0; i < 4; ++i) changed |= before[i].gains != cold[i].gains;
  EXPECT_TRUE(changed) << "the change must reach the left candidates' grids";
  // A change far from every footprint keeps all of them.
  m.update({-500, -500, 5}, true);
  expectSameGains(cache.evaluate(m, queries), evaluatePostureGrid(m, queries, o));
  EXPECT_EQ(cache.hits(), 8u + 4u + 8u);
}

TEST(UnknownReachCache, ReWalksOnlyTheRaysWhoseBlocksChanged) {
  map::OccupancyMap m = test::randomBlockMap(21);
  std::vector<Vector3d> dirs;
  for (int c = 0; c < 8; ++c)
    for (int a = 0; a < 48; ++a) {
      const double el = (-22.5 + 45.0 * c / 7) * kDegToRad, az = 2 * kPi * a / 48;
      dirs.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    }
  const Vector3d origin(0.33, -0.21, 0.47);
  const raycast::UnknownCountOptions o{.max_range_m = 6.0,
                                       .region_W = AlignedBox3d(Vector3d(-3.5, -3.5, -2.0), Vector3d(3.5, 3.5, 2.5)),
                                       .parallel = false};
  raycast::UnknownReachCache cache;
  EXPECT_EQ(cache.collect(m, origin, dirs, o), raycast::collectUnknownReached(m, origin, dirs, o));
  EXPECT_EQ(cache.stats().cold, 1u);
  EXPECT_EQ(cache.stats().rays_walked, dirs.size());
  EXPECT_EQ(cache.collect(m, origin, dirs, o), raycast::collectUnknownReached(m, origin, dirs, o));
  EXPECT_EQ(cache.stats().rays_reused, dirs.size()) << "nothing changed";
  // Free the block the +x rays start into and occupy one voxel on their way: only the rays
  // that entered those blocks are walked again, and the result is the cold one.
  const size_t walked = cache.stats().rays_walked;
  m.update(m.keyOf(Vector3d(1.25, -0.15, 0.45)), true);
  for (int k = 0; k < 3; ++k) m.update(m.keyOf(Vector3d(1.25, -0.15, 0.45)), true);
  const std::vector<uint64_t> cold = raycast::collectUnknownReached(m, origin, dirs, o);
  EXPECT_EQ(cache.collect(m, origin, dirs, o), cold);
  const size_t rewalked = cache.stats().rays_walked - walked;
  EXPECT_GT(rewalked, 0u);
  EXPECT_LT(rewalked, dirs.size() / 2);
  // Other origins are separate entries.
  EXPECT_EQ(cache.collect(m, -origin, dirs, o), raycast::collectUnknownReached(m, -origin, dirs, o));
  EXPECT_EQ(cache.stats().cold, 2u);
}

}  // namespace
}  // namespace pose::planning
