#pragma once
/// Two-level ray walk over an OccupancyMap: block by block, and voxel by voxel only inside
/// the blocks whose summary does not already decide the query (an all-free block for a ray
/// that stops at occupied or unknown voxels, a block without occupied voxels outside the
/// region a query counts in, ...). Crossing a block uses RayWalker::skipBlock, which leaves
/// the walker in exactly the state that stepping through the block would, so every query
/// built on this walk returns what the plain voxel-by-voxel walk returns — the same voxels,
/// keys and entry parameters (tests/raycast/block_walk_test.cpp checks 10⁶ rays).
///
/// Block lookups come from a `Blocks` source with `const OccupancyBlock* find(BlockIndex)`:
/// MapBlocks (the map's hash table, with a small direct-mapped cache for bundles of nearby
/// rays) or a caller's dense table.
#include <array>
#include <cstdint>

#include "pose/map/occupancy_map.hpp"
#include "pose/raycast/ray_walker.hpp"

namespace pose::raycast {

/// What a query makes of a block before reading its voxels.
enum class BlockAction : uint8_t {
  kCross,  ///< the summary decides: nothing in this block stops or counts for the ray
  kVisit,  ///< visit the ray's voxels in this block one by one
};

/// Block lookups through the map's hash table, remembering the last kSlots blocks found
/// (nearby rays of a bundle cross the same blocks). Read-only; one per thread.
class MapBlocks {
 public:
  explicit MapBlocks(const map::OccupancyMap& map) : map_(&map) { packed_.fill(~uint64_t{0}); }
  const map::OccupancyBlock* find(const map::BlockIndex& index) {
    const uint64_t packed = map::packBlock(index);
    const size_t slot = map::PackedBlockHash{}(packed) & (kSlots - 1);
    if (packed_[slot] != packed) {
      packed_[slot] = packed;
      blocks_[slot] = map_->findBlock(index);
    }
    return blocks_[slot];
  }
  const map::OccupancyMap& map() const { return *map_; }

 private:
  static constexpr size_t kSlots = 256;
  const map::OccupancyMap* map_;
  std::array<uint64_t, kSlots> packed_;
  std::array<const map::OccupancyBlock*, kSlots> blocks_{};
};

/// Walks `walker` to its end or until `visit` stops it. For each block of the walk,
/// decide(block, index) (block nullptr when never allocated) returns kCross or kVisit; in a
/// visited block visit(key, raw_log_odds) is called for each voxel in walk order and returns
/// false to stop the walk (the walker's entryParameter() then belongs to that voxel).
/// Returns false when visit stopped it.
template <typename Blocks, typename Decide, typename Visit>
POSE_ALWAYS_INLINE bool walkTwoLevel(RayWalker& walker, Blocks& blocks, Decide&& decide, Visit&& visit) {
  map::VoxelKey key = map::VoxelKey::Zero();
  while (!walker.done()) {
    const map::BlockIndex b = map::blockOf(walker.peek());
    const map::OccupancyBlock* block = blocks.find(b);
    if (decide(block, b) == BlockAction::kCross) {
      walker.skipBlock();
      continue;
    }
    const int16_t* log_odds = block != nullptr ? block->log_odds().data() : nullptr;
    do {
      walker.step(&key);
      const int16_t raw = log_odds != nullptr ? log_odds[map::voxelOffset(key)] : map::kUnknownLogOdds;
      if (!visit(static_cast<const map::VoxelKey&>(key), raw)) return false;
    } while (!walker.done() && map::blockOf(walker.peek()) == b);
  }
  return true;
}

/// Inclusive key range of block `b`.
inline bool blockOverlapsKeys(const map::BlockIndex& b, const map::VoxelKey& lo, const map::VoxelKey& hi) {
  const map::VoxelKey first = b * map::kBlockSize;
  const map::VoxelKey last = first + map::VoxelKey::Constant(map::kBlockSize - 1);
  return (first.array() <= hi.array()).all() && (last.array() >= lo.array()).all();
}

}  // namespace pose::raycast
