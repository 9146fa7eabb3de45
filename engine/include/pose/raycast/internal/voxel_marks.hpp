#pragma once
/// Sparse per-voxel byte marks used as scratch by batched ray operations: a scan's hits and
/// misses are collected here, merged across threads by max, then applied once per voxel
/// (OctoMap's computeUpdate, without a hash lookup per voxel).
#include <algorithm>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include <tsl/robin_map.h>

#include "pose/map/voxel_key.hpp"

namespace pose::raycast::internal {

class VoxelMarks {
 public:
  using BlockMarks = std::array<uint8_t, map::kVoxelsPerBlock>;

  /// Forgets all marks; keeps the allocated storage for the next use.
  void clear() {
    for (size_t i = 0; i < used_; ++i) pool_[i]->fill(0);
    used_ = 0;
    slots_.clear();
    cached_packed_ = ~uint64_t{0};
    cached_ = nullptr;
  }

  /// Marks of the block holding `key`, created (all zero) on first use.
  BlockMarks& blockOf(const map::VoxelKey& key) {
    const uint64_t packed = map::packBlock(map::blockOf(key));
    if (packed == cached_packed_) return *cached_;
    cached_packed_ = packed;
    cached_ = &slotFor(packed);
    return *cached_;
  }

  /// Raises the mark of `key` to at least `value`.
  void raise(const map::VoxelKey& key, uint8_t value) {
    uint8_t& m = blockOf(key)[map::voxelOffset(key)];
    m = std::max(m, value);
  }

  /// Sets the mark of `key` to 1; true if it was 0 before (first visit).
  bool testAndSet(const map::VoxelKey& key) {
    uint8_t& m = blockOf(key)[map::voxelOffset(key)];
    const bool first = m == 0;
    m = 1;
    return first;
  }

  /// Element-wise max with `other`.
  void mergeFrom(const VoxelMarks& other) {
    for (size_t i = 0; i < other.used_; ++i) {
      BlockMarks& mine = slotFor(other.packed_[i]);
      const BlockMarks& theirs = *other.pool_[i];
      for (int v = 0; v < map::kVoxelsPerBlock; ++v) mine[v] = std::max(mine[v], theirs[v]);
    }
    cached_packed_ = ~uint64_t{0};
  }

  size_t numBlocks() const { return used_; }
  uint64_t packedIndex(size_t i) const { return packed_[i]; }
  const BlockMarks& marks(size_t i) const { return *pool_[i]; }

  /// Slot order sorted by packed block index (deterministic application order).
  std::vector<size_t> sortedSlots() const {
    std::vector<size_t> order(used_);
    for (size_t i = 0; i < used_; ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [this](size_t a, size_t b) { return packed_[a] < packed_[b]; });
    return order;
  }

 private:
  BlockMarks& slotFor(uint64_t packed) {
    auto [it, inserted] = slots_.try_emplace(packed, static_cast<uint32_t>(used_));
    if (!inserted) return *pool_[it->second];
    if (used_ == pool_.size()) pool_.push_back(std::make_unique<BlockMarks>(BlockMarks{}));
    if (used_ == packed_.size()) packed_.push_back(packed);
    packed_[used_] = packed;
    return *pool_[used_++];
  }

  tsl::robin_map<uint64_t, uint32_t, map::PackedBlockHash> slots_;
  std::vector<std::unique_ptr<BlockMarks>> pool_;  // unique_ptr: addresses survive growth
  std::vector<uint64_t> packed_;
  size_t used_ = 0;
  uint64_t cached_packed_ = ~uint64_t{0};
  BlockMarks* cached_ = nullptr;
};

}  // namespace pose::raycast::internal
