// The two-level walk against the plain voxel-by-voxel walk: RayWalker::skipBlock leaves the
// walker exactly as stepping would (10⁶ rays, many on block faces and edges), and every
// query built on it returns what the voxel walk returns on random block-structured maps,
// from inside and outside the mapped region, with range cuts inside blocks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <ostream>
#include <random>
#include <vector>

#include "pose/raycast/block_walk.hpp"
#include "pose/raycast/reference_queries.hpp"
#include "pose/raycast/simd.hpp"
#include "common/test_maps.hpp"

namespace pose::raycast {
namespace {

using map::VoxelKey;

/// A random segment in metres (0.1 m voxels) that often starts, ends or runs on voxel and
/// block boundaries, along axes and within axis planes.
struct SegmentGen {
  std::mt19937_64 rng;
  explicit SegmentGen(uint64_t seed) : rng(seed) {}
  double u(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng); }
  /// A coordinate in [-4, 4] m: free, on a voxel face, or on a block face (0.8 m).
  double coord() {
    switch (pick(4)) {
      case 0: return 0.1 * std::round(u(-40, 40));
      case 1: return 0.8 * std::round(u(-5, 5));
      default: return u(-4, 4);
    }
  }
  Vector3d point() { return {coord(), coord(), coord()}; }
  std::pair<Vector3d, Vector3d> segment() {
    const Vector3d a = point();
    Vector3d d(u(-1, 1), u(-1, 1), u(-1, 1));
    switch (pick(5)) {
      case 0: d = Vector3d::Zero(), d[pick(3)] = pick(2) ? 1.0 : -1.0; break;  // along an axis
      case 1: d[pick(3)] = 0.0; break;                                          // in an axis plane
      case 2: return {a, point()};                                              // lattice to lattice
      default: break;
    }
    if (d.norm() == 0.0) d = Vector3d::UnitX();
    const double len = pick(4) == 0 ? u(0.0, 0.3) : u(0.0, 8.0);
    return {a, a + d.normalized() * len};
  }
};

struct Visit {
  VoxelKey key;
  double t;
};

TEST(BlockWalk, SkipBlockLeavesTheWalkerExactlyAsSteppingDoes) {
  SegmentGen gen(42);
  std::mt19937 coin(3);
  size_t skips = 0, voxels = 0;
  for (int ray = 0; ray < 1000000; ++ray) {
    const auto [a, b] = gen.segment();
    RayWalker plain(a, b, 10.0);
    std::vector<Visit> ref;
    VoxelKey k;
    while (plain.step(&k)) ref.push_back({k, plain.entryParameter()});
    voxels += ref.size();
    RayWalker w(a, b, 10.0);
    size_t i = 0;
    while (!w.done()) {
      ASSERT_LT(i, ref.size()) << "ray " << ray;
      ASSERT_EQ(w.peek(), ref[i].key) << "ray " << ray << " voxel " << i;
      if (coin() % 2 == 0) {
        const map::BlockIndex blk = map::blockOf(w.peek());
        const int n = w.skipBlock();
        ++skips;
        ASSERT_GT(n, 0);
        for (int j = 0; j < n; ++j) ASSERT_EQ(map::blockOf(ref[i + static_cast<size_t>(j)].key), blk) << "ray " << ray;
        i += static_cast<size_t>(n);
        if (i < ref.size()) {
          ASSERT_NE(map::blockOf(ref[i].key), blk) << "ray " << ray << ": stopped inside the block";
        }
      } else {
        ASSERT_TRUE(w.step(&k));
        ASSERT_EQ(k, ref[i].key);
        ASSERT_EQ(w.entryParameter(), ref[i].t) << "ray " << ray << " voxel " << i;  // bit for bit
        ++i;
      }
    }
    ASSERT_EQ(i, ref.size()) << "ray " << ray;
  }
  EXPECT_GT(skips, 1000000u);
  EXPECT_GT(voxels, 10000000u);
}

/// The batch queries on each SIMD path (forced with POSE_SIMD; paths the CPU lacks skip).
class BlockWalkPaths : public ::testing::TestWithParam<SimdPath> {
 protected:
  void SetUp() override {
    if (!cpuSupports(GetParam())) GTEST_SKIP() << "this CPU cannot run " << simdPathName(GetParam());
    setenv("POSE_SIMD", simdPathName(GetParam()).c_str(), 1);
  }
  void TearDown() override { unsetenv("POSE_SIMD"); }
};

/// Compares castRay with the voxel walk for `n` rays on `m`; origins inside and outside.
void expectCastRaysEqual(const map::OccupancyMap& m, SegmentGen& gen, int n, double origin_spread_m) {
  for (int i = 0; i < n; ++i) {
    Vector3d o = gen.point() * (origin_spread_m / 4.0);
    const auto seg = gen.segment();
    Vector3d d = seg.second - seg.first;
    if (d.norm() == 0.0) d = Vector3d::UnitZ();
    const double range = gen.pick(3) == 0 ? gen.u(0.05, 1.0) : gen.u(1.0, 12.0);
    for (UnknownPolicy p : {UnknownPolicy::kPassThrough, UnknownPolicy::kStop}) {
      const RayCastResult fast = castRay(m, o, d, range, p);
      const RayCastResult ref = reference::castRay(m, o, d, range, p);
      ASSERT_EQ(fast.outcome, ref.outcome) << "ray " << i << " policy " << static_cast<int>(p);
      if (ref.outcome == RayCastResult::Outcome::kNoHit) continue;
      ASSERT_EQ(fast.key, ref.key) << "ray " << i;
      ASSERT_EQ(fast.distance_m, ref.distance_m) << "ray " << i;  // exactly
    }
  }
}

TEST(BlockWalk, CastRayEqualsTheVoxelWalkOnRandomBlockMaps) {
  SegmentGen gen(7);
  for (uint32_t seed = 1; seed <= 10; ++seed) {
    const map::OccupancyMap m = test::randomBlockMap(seed);
    // 10 maps × 10⁵ rays × 2 policies; origins within the mapped cube and up to 3 m beyond.
    expectCastRaysEqual(m, gen, 100000, seed % 2 ? 4.0 : 7.0);
  }
}

TEST_P(BlockWalkPaths, CastRaysBatchEqualsTheVoxelWalk) {
  const map::OccupancyMap m = test::randomBlockMap(11);
  SegmentGen gen(8);
  std::vector<Vector3d> o(20000), d(20000);
  for (size_t i = 0; i < o.size(); ++i) {
    o[i] = gen.point();
    d[i] = Vector3d(gen.u(-1, 1), gen.u(-1, 1), gen.u(-1, 1));
  }
  for (bool parallel : {false, true}) {
    const auto fast = castRays(m, o, d, 6.0, UnknownPolicy::kPassThrough, parallel);
    const auto ref = reference::castRays(m, o, d, 6.0, UnknownPolicy::kPassThrough, false);
    for (size_t i = 0; i < o.size(); ++i) {
      ASSERT_EQ(fast[i].outcome, ref[i].outcome) << i;
      ASSERT_EQ(fast[i].key, ref[i].key) << i;
      ASSERT_EQ(fast[i].distance_m, ref[i].distance_m) << i;
    }
  }
}

TEST_P(BlockWalkPaths, UnknownCountsEqualTheVoxelWalkOnRandomBlockMaps) {
  SegmentGen gen(9);
  size_t bundles = 0, nonempty = 0;
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    const map::OccupancyMap m = test::randomBlockMap(seed);
    for (int q = 0; q < 40; ++q, ++bundles) {
      const Vector3d origin = gen.point() * (q % 3 == 0 ? 1.6 : 1.0);
      std::vector<Vector3d> dirs(400);
      for (Vector3d& d : dirs) {
        d = Vector3d(gen.u(-1, 1), gen.u(-1, 1), gen.u(-1, 1));
        if (gen.pick(6) == 0) d[gen.pick(3)] = 0.0;
        d = d.norm() > 0 ? d.normalized() : Vector3d::UnitY();
      }
      UnknownCountOptions o{.max_range_m = gen.u(0.5, 9.0), .region_W = std::nullopt, .parallel = false};
      if (q % 2 == 1) {
        const Vector3d c = gen.point();
        o.region_W = AlignedBox3d(c - Vector3d(1.5, 2.0, 1.0), c + Vector3d(2.5, 1.0, 1.7));
      }
      const std::vector<uint64_t> ref = reference::collectUnknownReached(m, origin, dirs, o);
      ASSERT_EQ(collectUnknownReached(m, origin, dirs, o), ref) << "seed " << seed << " bundle " << q;
      EXPECT_EQ(countUnknownReached(m, origin, dirs, o), ref.size());
      o.parallel = true;
      EXPECT_EQ(countUnknownReached(m, origin, dirs, o), ref.size());
      nonempty += !ref.empty();
    }
  }
  EXPECT_GT(nonempty, bundles / 2);
}

INSTANTIATE_TEST_SUITE_P(EveryPath, BlockWalkPaths,
                         ::testing::Values(SimdPath::kScalar, SimdPath::kAvx2, SimdPath::kAvx512),
                         [](const auto& path) { return simdPathName(path.param); });

}  // namespace

/// Test names and messages print the path's name.
void PrintTo(SimdPath p, std::ostream* os) { *os << simdPathName(p); }

}  // namespace pose::raycast
