#pragma once
/// Dense per-voxel byte marks over a box of whole map blocks: the scratch ScanInserter uses
/// when a scan's extent is small enough (indoor scans almost always are). A mark costs an
/// index computation instead of a hash lookup, which is what makes insertion fast.
///
/// Marks are bit sets (kFreeBit | kOccupiedBit). The free pass only ever stores kFreeBit
/// (threads racing on a byte store the same value), the endpoint pass ORs kOccupiedBit
/// after it, so the result never depends on the thread count or order. Each window block
/// has a base offset into the marks: its own 512 bytes, or a shared sink for a block whose
/// voxels are all at the lower clamp (a miss there changes nothing, so its free marks are
/// dropped — the walkers store into the sink without a branch). The window is all zero
/// between scans: the caller clears every touched block after applying it.
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <vector>

#include "pose/core/types.hpp"
#include "pose/map/occupancy_map.hpp"

namespace pose::raycast::internal {

class DenseMarkWindow {
 public:
  static constexpr uint8_t kFreeBit = 1;
  static constexpr uint8_t kOccupiedBit = 2;
  /// The sink is one block long, so that sink + any voxel offset stays inside it.
  static constexpr size_t kSinkBytes = map::kVoxelsPerBlock;

  /// Covers keys in [min_key, max_key] (widened to whole blocks). Returns false, leaving the
  /// window unusable, when that needs more than max_voxels voxels.
  bool reset(const map::VoxelKey& min_key, const map::VoxelKey& max_key, size_t max_voxels) {
    const map::BlockIndex lo = map::blockOf(min_key), hi = map::blockOf(max_key);
    const Eigen::Vector3i n = hi - lo + Eigen::Vector3i::Ones();
    const size_t blocks = static_cast<size_t>(n.x()) * static_cast<size_t>(n.y()) * static_cast<size_t>(n.z());
    if (blocks * map::kVoxelsPerBlock > max_voxels) return false;
    if (dirty_) std::fill(marks_.begin(), marks_.end(), uint8_t{0});  // a previous insertion threw midway
    if (marks_.size() < blocks * map::kVoxelsPerBlock + kSinkBytes) marks_.resize(blocks * map::kVoxelsPerBlock + kSinkBytes, 0);
    base_.resize(blocks);
    num_blocks_ = blocks;
    origin_block_ = lo;
    origin_key_ = lo * map::kBlockSize;
    nx_ = n.x();
    ny_ = n.y();
    dirty_ = true;
    return true;
  }

  /// Points every window block at its own marks, or at the sink when the map's block is
  /// all at the lower clamp. Returns the number of sink blocks.
  size_t assignBases(const map::OccupancyMap& map) {
    size_t sinks = 0;
    const uint32_t sink = sinkOffset();
    for (size_t b = 0; b < num_blocks_; ++b) {
      const map::OccupancyBlock* block = map.findBlock(blockIndex(static_cast<uint32_t>(b)));
      const bool skip = block != nullptr && block->summary().allClampedFree();
      base_[b] = skip ? sink : static_cast<uint32_t>(b << 9);
      sinks += skip;
    }
    return sinks;
  }

  /// Local block index of `key` (inside the window).
  POSE_ALWAYS_INLINE uint32_t localBlock(const map::VoxelKey& key) const {
    const Eigen::Vector3i local = key - origin_key_;
    return static_cast<uint32_t>(((local.z() >> map::kBlockSizeLog2) * ny_ + (local.y() >> map::kBlockSizeLog2)) * nx_ +
                                 (local.x() >> map::kBlockSizeLog2));
  }
  /// Stores kFreeBit for `key` (or into the sink for a clamped block). kAtomic: a relaxed
  /// atomic store, for concurrent markers (same value from every thread).
  template <bool kAtomic>
  POSE_ALWAYS_INLINE void markFree(const map::VoxelKey& key) {
    uint8_t* m = marks_.data() + base_[localBlock(key)] + static_cast<uint32_t>(map::voxelOffset(key));
    if constexpr (kAtomic) {
      std::atomic_ref<uint8_t>(*m).store(kFreeBit, std::memory_order_relaxed);
    } else {
      *m = kFreeBit;
    }
  }
  /// ORs kOccupiedBit into the mark of `key` in its own block (never the sink: a hit always
  /// counts).
  template <bool kAtomic>
  POSE_ALWAYS_INLINE void markOccupied(const map::VoxelKey& key) {
    uint8_t* m = marks_.data() + (static_cast<size_t>(localBlock(key)) << 9) + static_cast<size_t>(map::voxelOffset(key));
    if constexpr (kAtomic) {
      std::atomic_ref<uint8_t>(*m).fetch_or(kOccupiedBit, std::memory_order_relaxed);
    } else {
      *m = static_cast<uint8_t>(*m | kOccupiedBit);
    }
  }
  /// True if the block's marks go to the sink.
  bool isSink(uint32_t block) const { return base_[block] == sinkOffset(); }

  /// Local indices of the blocks holding any mark, ascending (the sink excluded).
  void touchedBlocks(std::vector<uint32_t>* out) const {
    out->clear();
    for (size_t b = 0; b < num_blocks_; ++b) {
      const uint8_t* m = marks_.data() + (b << 9);
      uint64_t any = 0;
      for (int i = 0; i < map::kVoxelsPerBlock; i += 8) {
        uint64_t w;
        std::memcpy(&w, m + i, sizeof w);
        any |= w;
      }
      if (any != 0) out->push_back(static_cast<uint32_t>(b));
    }
  }

  /// Map block index of local block `block`.
  map::BlockIndex blockIndex(uint32_t block) const {
    const int x = static_cast<int>(block % static_cast<uint32_t>(nx_));
    const int rest = static_cast<int>(block / static_cast<uint32_t>(nx_));
    return origin_block_ + map::BlockIndex(x, rest % ny_, rest / ny_);
  }
  /// The 512 marks of local block `block`, in map::voxelOffset order.
  const uint8_t* blockMarks(uint32_t block) const { return marks_.data() + (static_cast<size_t>(block) << 9); }
  /// Zeroes a block's marks after it was applied.
  void clearBlock(uint32_t block) {
    std::memset(marks_.data() + (static_cast<size_t>(block) << 9), 0, map::kVoxelsPerBlock);
  }
  /// Declares every touched block cleared (call after the last clearBlock; the sink is
  /// zeroed here).
  void markClean() {
    std::memset(marks_.data() + sinkOffset(), 0, kSinkBytes);
    dirty_ = false;
  }
  /// Bytes held (the window keeps its largest size for reuse).
  size_t capacityBytes() const { return marks_.capacity() + base_.capacity() * sizeof(uint32_t); }

  // Raw layout, for the SIMD walkers (raycast/internal/free_space_kernels.hpp).
  uint8_t* marks() { return marks_.data(); }
  const uint32_t* bases() const { return base_.data(); }
  const map::VoxelKey& originKey() const { return origin_key_; }
  int blocksX() const { return nx_; }
  int blocksY() const { return ny_; }
  uint32_t sinkOffset() const { return static_cast<uint32_t>(num_blocks_ << 9); }

 private:
  std::vector<uint8_t> marks_;   // block-major: local block * 512 + voxel offset; then the sink
  std::vector<uint32_t> base_;   // per local block: offset of its marks, or of the sink
  size_t num_blocks_ = 0;
  map::BlockIndex origin_block_ = map::BlockIndex::Zero();
  map::VoxelKey origin_key_ = map::VoxelKey::Zero();
  int nx_ = 0, ny_ = 0;
  bool dirty_ = false;
};

}  // namespace pose::raycast::internal
