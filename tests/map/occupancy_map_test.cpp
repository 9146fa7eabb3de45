#include "pose/map/occupancy_map.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "pose/core/error.hpp"

namespace pose::map {
namespace {

TEST(VoxelKeyTest, BlockAndOffsetRoundTripIncludingNegativeKeys) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> coord(-5000, 5000);
  for (int i = 0; i < 10000; ++i) {
    const VoxelKey key(coord(rng), coord(rng), coord(rng));
    const BlockIndex block = blockOf(key);
    const int offset = voxelOffset(key);
    ASSERT_GE(offset, 0);
    ASSERT_LT(offset, kVoxelsPerBlock);
    ASSERT_EQ(keyOf(block, offset), key);
    ASSERT_EQ(unpackBlock(packBlock(block)), block);
    // floor division, not truncation
    ASSERT_EQ(block.x(), static_cast<int>(std::floor(key.x() / 8.0)));
  }
}

TEST(VoxelKeyTest, PackingIsOrderPreservingPerAxis) {
  EXPECT_LT(packBlock({-3, 0, 0}), packBlock({2, 0, 0}));
  EXPECT_LT(packBlock({0, 0, -1}), packBlock({0, 0, 0}));
}

TEST(OccupancyMapTest, RejectsInvalidOptionsNamingTheField) {
  for (double bad : {0.0, -0.1, std::numeric_limits<double>::quiet_NaN(),
                     std::numeric_limits<double>::infinity()}) {
    OccupancyMapOptions o;
    o.resolution_m = bad;
    try {
      OccupancyMap map(o);
      FAIL() << "resolution " << bad << " accepted";
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find("resolution_m"), std::string::npos) << e.what();
    }
  }
  OccupancyMapOptions o;
  o.prob_hit = 0.3;
  EXPECT_THROW(OccupancyMap{o}, InvalidArgument);
  o = {};
  o.clamp_min = 0.99;
  EXPECT_THROW(OccupancyMap{o}, InvalidArgument);
}

TEST(OccupancyMapTest, KeyOfFloorsAndRejectsOutOfRangePoints) {
  OccupancyMap map;  // 0.1 m
  EXPECT_EQ(map.keyOf({0.05, -0.05, 0.0}), VoxelKey(0, -1, 0));
  EXPECT_EQ(map.keyOf({-0.25, 0.31, 1.0}), VoxelKey(-3, 3, 10));
  EXPECT_THROW(map.keyOf({1e7, 0, 0}), OutOfRange);
  EXPECT_THROW(map.keyOf({std::nan(""), 0, 0}), OutOfRange);
  VoxelKey k;
  EXPECT_FALSE(map.tryKeyOf({0, std::numeric_limits<double>::infinity(), 0}, &k));
  EXPECT_THROW(map.update(VoxelKey(kMaxKeyAbs, 0, 0), true), OutOfRange);
  const Vector3d c = map.centerOf({-3, 3, 10});
  EXPECT_NEAR(c.x(), -0.25, 1e-12);
  EXPECT_NEAR(c.z(), 1.05, 1e-12);
}

TEST(OccupancyMapTest, UpdatesFollowOctomapLogOddsWithClamping) {
  OccupancyMap map;
  const VoxelKey k(1, 2, 3);
  EXPECT_EQ(map.state(k), VoxelState::kUnknown);
  EXPECT_TRUE(std::isnan(map.probability(k)));
  map.update(k, true);
  EXPECT_EQ(map.state(k), VoxelState::kOccupied);
  EXPECT_NEAR(map.probability(k), 0.7, 1e-3);
  map.update(k, false);
  map.update(k, false);
  map.update(k, false);  // 0.847 - 3 * 0.405 < 0
  EXPECT_EQ(map.state(k), VoxelState::kFree);
  for (int i = 0; i < 100; ++i) map.update(k, true);
  EXPECT_NEAR(map.probability(k), 0.971, 1e-3);  // clamped at clamp_max
  for (int i = 0; i < 100; ++i) map.update(k, false);
  EXPECT_NEAR(map.probability(k), 0.1192, 1e-3);  // clamped at clamp_min
}

TEST(OccupancyMapTest, ConstAccessorReadMissThenWriteSeesTheWrite) {
  // Bonxai's accessor cached a read miss and then dereferenced it: never cache a stale miss.
  OccupancyMap map;
  OccupancyMap::ConstAccessor reader(map);
  const VoxelKey k(-9, 4, 2);
  EXPECT_EQ(reader.state(k), VoxelState::kUnknown);
  map.update(k, true);
  EXPECT_EQ(reader.state(k), VoxelState::kOccupied);
  OccupancyMap::Accessor writer(map);
  const VoxelKey other(100, 100, 100);
  EXPECT_EQ(writer.rawLogOdds(other), kUnknownLogOdds);  // read miss
  writer.update(other, false);                            // then write
  EXPECT_EQ(map.state(other), VoxelState::kFree);
  EXPECT_EQ(reader.state(other), VoxelState::kFree);
}

TEST(OccupancyMapTest, CountInBoxMatchesVoxelByVoxelReference) {
  OccupancyMap map;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> coord(-20, 20);
  std::bernoulli_distribution hit(0.5);
  for (int i = 0; i < 3000; ++i) map.update({coord(rng), coord(rng), coord(rng)}, hit(rng));
  std::uniform_real_distribution<double> corner(-2.5, 2.5);
  for (int trial = 0; trial < 50; ++trial) {
    Vector3d a(corner(rng), corner(rng), corner(rng)), b(corner(rng), corner(rng), corner(rng));
    const AlignedBox3d box(a.cwiseMin(b), a.cwiseMax(b));
    const StateCounts counts = map.countInBox(box);
    StateCounts reference;
    map.forEachVoxelInBox(box, [&](const VoxelKey& key, VoxelState s) {
      ASSERT_TRUE(box.contains(map.centerOf(key)));
      ++(s == VoxelState::kUnknown ? reference.unknown
         : s == VoxelState::kFree  ? reference.free
                                   : reference.occupied);
    });
    EXPECT_EQ(counts.unknown, reference.unknown);
    EXPECT_EQ(counts.free, reference.free);
    EXPECT_EQ(counts.occupied, reference.occupied);
  }
  EXPECT_EQ(map.countInBox(AlignedBox3d()).total(), 0u);  // empty box
}

TEST(OccupancyMapTest, CopyFromIsDeepAndClearEmpties) {
  OccupancyMap a;
  a.update({1, 1, 1}, true);
  OccupancyMap b;
  b.copyFrom(a);
  a.update({1, 1, 1}, false);
  a.update({1, 1, 1}, false);
  a.update({1, 1, 1}, false);
  EXPECT_EQ(b.state({1, 1, 1}), VoxelState::kOccupied);
  EXPECT_EQ(a.state({1, 1, 1}), VoxelState::kFree);
  a.clear();
  EXPECT_EQ(a.numBlocks(), 0u);
  EXPECT_EQ(a.state({1, 1, 1}), VoxelState::kUnknown);
}

}  // namespace
}  // namespace pose::map
