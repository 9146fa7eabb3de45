// The per-block summary stays exact under every write path (a checker recounts it from the
// voxels after each), and block generations change exactly when a block's contents do.
#include <gtest/gtest.h>

#include <random>

#include "common/test_maps.hpp"
#include "pose/map/map_snapshot.hpp"
#include "pose/map/occupancy_map.hpp"

namespace pose::map {
namespace {

/// Recount from the voxels, without the map's own checker: the obvious reference.
BlockSummary recount(const OccupancyMap& m, const OccupancyBlock& b) {
  BlockSummary s{0, 0, 0, 0};
  const int16_t clamped = test::ClassValues(m).clamped;
  for (int16_t v : b.log_odds()) {
    const VoxelClass c = v == kUnknownLogOdds                 ? VoxelClass::kUnknown
                         : m.stateOf(v) == VoxelState::kOccupied ? VoxelClass::kOccupied
                         : v == clamped                        ? VoxelClass::kClampedFree
                                                               : VoxelClass::kFree;
    s.add(c, 1);
  }
  return s;
}

void expectExact(const OccupancyMap& m, const char* after) {
  EXPECT_EQ(m.checkSummaries(), "") << "after " << after;
  for (const BlockIndex& i : m.sortedBlockIndices()) {
    ASSERT_EQ(m.findBlock(i)->summary(), recount(m, *m.findBlock(i))) << "after " << after;
  }
}

TEST(BlockSummary, ExactAfterEveryWritePath) {
  OccupancyMap m;
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> coord(-20, 20);
  std::uniform_int_distribution<int> raw(-40000, 40000);
  for (int i = 0; i < 20000; ++i) m.update({coord(rng), coord(rng), coord(rng)}, rng() % 3 == 0);
  expectExact(m, "update");
  for (int i = 0; i < 20000; ++i) m.update({coord(rng) / 4, coord(rng) / 4, coord(rng) / 4}, false);  // clamp some
  expectExact(m, "repeated misses");
  const test::ClassValues v(m);
  for (int i = 0; i < 5000; ++i) {
    const int pick = static_cast<int>(rng() % 5);
    const int16_t value = pick == 0   ? kUnknownLogOdds
                          : pick == 1 ? v.clamped
                          : pick == 2 ? static_cast<int16_t>(v.clamped - 1)  // below the clamp: a miss raises it
                                      : static_cast<int16_t>(std::clamp(raw(rng), -32767, 32767));
    m.setRawLogOdds({coord(rng), coord(rng), coord(rng)}, value);
  }
  expectExact(m, "setRawLogOdds");
  OccupancyMap::Accessor acc(m);
  for (int i = 0; i < 20000; ++i) acc.update({coord(rng), coord(rng), coord(rng)}, rng() % 4 == 0);
  expectExact(m, "Accessor::update");
  std::array<uint8_t, kVoxelsPerBlock> codes;
  const uint64_t stamp = m.beginWrite();
  for (const BlockIndex& b : m.sortedBlockIndices()) {
    for (uint8_t& c : codes) c = static_cast<uint8_t>(rng() % 4);
    m.applyUpdates(m.getOrCreateBlock(b), codes.data(), stamp);
  }
  expectExact(m, "applyUpdates");
  std::array<int16_t, kVoxelsPerBlock> values;
  for (int16_t& x : values) x = static_cast<int16_t>(rng() % 3 == 0 ? kUnknownLogOdds : v.free);
  m.setBlock({9, 9, 9}, values.data());
  expectExact(m, "setBlock");
  const OccupancyMap loaded = decodeSnapshot(encodeSnapshot(m), "memory");
  expectExact(loaded, "snapshot load");
  OccupancyMap copy;
  copy.copyFrom(m);
  expectExact(copy, "copyFrom");
  OccupancyMap moved = std::move(copy);
  expectExact(moved, "move");
  moved.clear();
  expectExact(moved, "clear");
  EXPECT_EQ(moved.numBlocks(), 0u);
  expectExact(test::randomBlockMap(3), "setBlock (random block map)");
}

TEST(BlockSummary, ClassesOfWholeBlocks) {
  OccupancyMap m;
  const test::ClassValues v(m);
  EXPECT_TRUE(m.summaryOf({0, 0, 0}).allUnknown());  // never allocated
  EXPECT_TRUE(m.getOrCreateBlock({0, 0, 0}).summary().allUnknown());
  for (int x = 0; x < 8; ++x)
    for (int y = 0; y < 8; ++y)
      for (int z = 0; z < 8; ++z) {
        for (int k = 0; k < 5; ++k) m.update({x, y, z}, false);  // five misses reach the clamp
      }
  const BlockSummary s = m.summaryOf({0, 0, 0});
  EXPECT_TRUE(s.allFree());
  EXPECT_TRUE(s.allClampedFree());
  EXPECT_FALSE(s.hasOccupied());
  m.update({3, 3, 3}, false);  // a miss at the clamp changes nothing
  EXPECT_TRUE(m.summaryOf({0, 0, 0}).allClampedFree());
  for (int k = 0; k < 4; ++k) m.update({3, 3, 3}, true);  // from the clamp, four hits make it occupied
  EXPECT_EQ(m.summaryOf({0, 0, 0}).occupied, 1);
  EXPECT_FALSE(m.summaryOf({0, 0, 0}).allFree());
  EXPECT_EQ(m.summaryOf({0, 0, 0}).clamped_free, kVoxelsPerBlock - 1);
  m.setRawLogOdds({1, 1, 1}, v.free);
  EXPECT_EQ(m.summaryOf({0, 0, 0}).free, 1);
}

TEST(BlockGeneration, ChangesExactlyWhenContentsDo) {
  OccupancyMap m;
  OccupancyBlock& b = m.getOrCreateBlock({0, 0, 0});
  EXPECT_EQ(b.generation(), 0u) << "a new block still means all unknown";
  EXPECT_EQ(m.generationOf({5, 5, 5}), 0u);
  m.update({1, 1, 1}, true);
  const uint64_t g1 = b.generation();
  EXPECT_NE(g1, 0u);
  EXPECT_EQ(m.lastWriteStamp(), g1);
  for (int k = 0; k < 10; ++k) m.update({2, 2, 2}, false);
  const uint64_t g2 = b.generation();
  EXPECT_NE(g2, g1);
  m.update({2, 2, 2}, false);  // at the clamp already: no change
  EXPECT_EQ(b.generation(), g2);
  m.setRawLogOdds({1, 1, 1}, m.rawLogOdds({1, 1, 1}));  // same value
  EXPECT_EQ(b.generation(), g2);
  // Batched: a block whose codes change nothing keeps its generation.
  std::array<uint8_t, kVoxelsPerBlock> codes{};
  codes[voxelOffset({2, 2, 2})] = 1;
  EXPECT_FALSE(m.applyUpdates(b, codes.data(), m.beginWrite()).changed);
  EXPECT_EQ(b.generation(), g2);
  codes[voxelOffset({3, 2, 2})] = 1;
  const uint64_t stamp = m.beginWrite();
  EXPECT_TRUE(m.applyUpdates(b, codes.data(), stamp).changed);
  EXPECT_EQ(b.generation(), stamp);
  // A copy keeps the stamps (same contents); stamps are never reused.
  OccupancyMap copy;
  copy.copyFrom(m);
  EXPECT_EQ(copy.generationOf({0, 0, 0}), stamp);
  EXPECT_EQ(copy.lastWriteStamp(), m.lastWriteStamp());
  copy.update({4, 4, 4}, true);
  EXPECT_GT(copy.generationOf({0, 0, 0}), stamp);
  EXPECT_EQ(m.generationOf({0, 0, 0}), stamp);
  const uint64_t before_clear = copy.lastWriteStamp();
  copy.clear();
  EXPECT_NE(copy.lastWriteStamp(), before_clear);
  EXPECT_EQ(copy.generationOf({0, 0, 0}), 0u);
  // Loading a snapshot gives new stamps (the file says nothing about them).
  const OccupancyMap loaded = decodeSnapshot(encodeSnapshot(m), "memory");
  EXPECT_NE(loaded.generationOf({0, 0, 0}), 0u);
  EXPECT_NE(loaded.generationOf({0, 0, 0}), stamp);
}

}  // namespace
}  // namespace pose::map
