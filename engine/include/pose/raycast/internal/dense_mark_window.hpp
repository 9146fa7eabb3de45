#pragma once
/// Dense per-voxel byte marks over a box of whole map blocks: the scratch ScanInserter uses
/// when a scan's extent is small enough (indoor scans almost always are). A mark costs an
/// index computation instead of a hash lookup, which is what makes insertion fast.
///
/// Marks are bit sets (kFreeBit | kOccupiedBit), so marks from any number of threads combine
/// by OR, independent of order. The window is all zero between scans: the caller clears
/// every touched block after applying it (clearBlock).
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <vector>

#include "pose/core/types.hpp"
#include "pose/map/voxel_key.hpp"

namespace pose::raycast::internal {

class DenseMarkWindow {
 public:
  static constexpr uint8_t kFreeBit = 1;
  static constexpr uint8_t kOccupiedBit = 2;

  /// Covers keys in [min_key, max_key] (widened to whole blocks). Returns false, leaving the
  /// window unusable, when that needs more than max_voxels voxels.
  bool reset(const map::VoxelKey& min_key, const map::VoxelKey& max_key, size_t max_voxels) {
    const map::BlockIndex lo = map::blockOf(min_key), hi = map::blockOf(max_key);
    const Eigen::Vector3i n = hi - lo + Eigen::Vector3i::Ones();
    const size_t blocks = static_cast<size_t>(n.x()) * static_cast<size_t>(n.y()) *
                          static_cast<size_t>(n.z());
    if (blocks * map::kVoxelsPerBlock > max_voxels) return false;
    if (dirty_) {  // a previous insertion threw midway: restore the all-zero invariant
      std::fill(marks_.begin(), marks_.end(), uint8_t{0});
      std::fill(touched_.begin(), touched_.end(), uint8_t{0});
    }
    if (marks_.size() < blocks * map::kVoxelsPerBlock) {
      marks_.resize(blocks * map::kVoxelsPerBlock, 0);
      touched_.resize(blocks, 0);
    }
    origin_block_ = lo;
    origin_key_ = lo * map::kBlockSize;
    nx_ = n.x();
    ny_ = n.y();
    dirty_ = true;
    return true;
  }

  /// ORs `bit` into the mark of `key` (which must lie inside the window). When this is the
  /// first mark in its block, appends the block's local index to *touched. kAtomic selects
  /// relaxed atomics, for concurrent marking by several threads.
  template <bool kAtomic>
  POSE_ALWAYS_INLINE void mark(const map::VoxelKey& key, uint8_t bit, std::vector<uint32_t>* touched) {
    const Eigen::Vector3i local = key - origin_key_;
    const uint32_t block = static_cast<uint32_t>(
        ((local.z() >> map::kBlockSizeLog2) * ny_ + (local.y() >> map::kBlockSizeLog2)) * nx_ +
        (local.x() >> map::kBlockSizeLog2));
    uint8_t& m = marks_[(static_cast<size_t>(block) << 9) | static_cast<size_t>(map::voxelOffset(key))];
    if constexpr (kAtomic) {
      std::atomic_ref<uint8_t> am(m);
      if ((am.load(std::memory_order_relaxed) & bit) != 0) return;
      am.fetch_or(bit, std::memory_order_relaxed);
      std::atomic_ref<uint8_t> flag(touched_[block]);
      if (flag.load(std::memory_order_relaxed) == 0 &&
          flag.exchange(1, std::memory_order_relaxed) == 0) {
        touched->push_back(block);
      }
    } else {
      if ((m & bit) != 0) return;
      m = static_cast<uint8_t>(m | bit);
      if (touched_[block] == 0) {
        touched_[block] = 1;
        touched->push_back(block);
      }
    }
  }

  /// Map block index of local block `block`.
  map::BlockIndex blockIndex(uint32_t block) const {
    const int x = static_cast<int>(block % static_cast<uint32_t>(nx_));
    const int rest = static_cast<int>(block / static_cast<uint32_t>(nx_));
    return origin_block_ + map::BlockIndex(x, rest % ny_, rest / ny_);
  }
  /// The 512 marks of local block `block`, in map::voxelOffset order.
  const uint8_t* blockMarks(uint32_t block) const {
    return marks_.data() + (static_cast<size_t>(block) << 9);
  }
  /// Zeroes a block's marks and touched flag after it was applied.
  void clearBlock(uint32_t block) {
    std::memset(marks_.data() + (static_cast<size_t>(block) << 9), 0, map::kVoxelsPerBlock);
    touched_[block] = 0;
  }
  /// Declares every touched block cleared (call after the last clearBlock).
  void markClean() { dirty_ = false; }
  /// Bytes held (the window keeps its largest size for reuse).
  size_t capacityBytes() const { return marks_.capacity() + touched_.capacity(); }

 private:
  std::vector<uint8_t> marks_;    // block-major: local block * 512 + voxel offset
  std::vector<uint8_t> touched_;  // one flag per local block
  map::BlockIndex origin_block_ = map::BlockIndex::Zero();
  map::VoxelKey origin_key_ = map::VoxelKey::Zero();
  int nx_ = 0, ny_ = 0;
  bool dirty_ = false;
};

}  // namespace pose::raycast::internal
