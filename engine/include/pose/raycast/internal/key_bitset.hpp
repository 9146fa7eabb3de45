#pragma once
/// One bit per voxel over a box of keys, laid out x-major and z fastest, so that walking the
/// set bits in memory order yields keys in ascending map::packVoxelKey order (x, then y,
/// then z) without a sort. The scratch of the unknown-voxel queries: a bit costs an index
/// computation, and collecting the result is a scan of the words with ctz.
#include <atomic>
#include <bit>
#include <cstdint>
#include <vector>

#include "pose/map/voxel_key.hpp"

namespace pose::raycast::internal {

class KeyBitset {
 public:
  /// Covers [lo, hi] (inclusive); false (unusable) when that is more than max_bits voxels.
  /// All bits are zero after reset (the collect/count calls leave them zero).
  bool reset(const map::VoxelKey& lo, const map::VoxelKey& hi, size_t max_bits) {
    const Eigen::Vector3i n = hi - lo + Eigen::Vector3i::Ones();
    if ((n.array() <= 0).any()) return false;
    const size_t bits = static_cast<size_t>(n.x()) * static_cast<size_t>(n.y()) * static_cast<size_t>(n.z());
    if (bits > max_bits) return false;
    lo_ = lo;
    hi_ = hi;
    ny_ = n.y();
    nz_ = n.z();
    const size_t words = (bits + 63) / 64;
    if (words_.size() < words) words_.resize(words, 0);
    used_words_ = words;
    return true;
  }
  bool contains(const map::VoxelKey& k) const {
    return (k.array() >= lo_.array()).all() && (k.array() <= hi_.array()).all();
  }
  size_t indexOf(const map::VoxelKey& k) const {
    return (static_cast<size_t>(k.x() - lo_.x()) * static_cast<size_t>(ny_) + static_cast<size_t>(k.y() - lo_.y())) *
               static_cast<size_t>(nz_) +
           static_cast<size_t>(k.z() - lo_.z());
  }
  /// Sets the bit of `k` (inside the box).
  void set(const map::VoxelKey& k) {
    const size_t i = indexOf(k);
    words_[i >> 6] |= uint64_t{1} << (i & 63);
  }
  /// The same for concurrent writers (relaxed atomics; the locked OR only on a new bit).
  void setAtomic(const map::VoxelKey& k) {
    const size_t i = indexOf(k);
    const uint64_t bit = uint64_t{1} << (i & 63);
    std::atomic_ref<uint64_t> w(words_[i >> 6]);
    if ((w.load(std::memory_order_relaxed) & bit) == 0) w.fetch_or(bit, std::memory_order_relaxed);
  }
  /// Number of set bits; clears them.
  size_t countAndClear() {
    size_t n = 0;
    for (size_t w = 0; w < used_words_; ++w) {
      n += static_cast<size_t>(std::popcount(words_[w]));
      words_[w] = 0;
    }
    return n;
  }
  /// Appends the packed keys of the set bits in ascending packed order; clears them.
  void collectAndClear(std::vector<uint64_t>* out) {
    // Row (x, y) holds bits [row_start, row_start + nz); rows advance as the index grows,
    // so no division per bit.
    const size_t nz = static_cast<size_t>(nz_);
    size_t row_start = 0;
    int x = lo_.x(), y = lo_.y();
    for (size_t w = 0; w < used_words_; ++w) {
      uint64_t bits = words_[w];
      if (bits == 0) continue;
      words_[w] = 0;
      while (bits != 0) {
        const size_t i = (w << 6) + static_cast<size_t>(std::countr_zero(bits));
        bits &= bits - 1;
        while (i >= row_start + nz) {
          row_start += nz;
          if (++y > hi_.y()) {
            y = lo_.y();
            ++x;
          }
        }
        out->push_back(map::packVoxelKey(map::VoxelKey(x, y, lo_.z() + static_cast<int>(i - row_start))));
      }
    }
  }

 private:
  std::vector<uint64_t> words_;
  size_t used_words_ = 0;
  map::VoxelKey lo_ = map::VoxelKey::Zero(), hi_ = map::VoxelKey::Zero();
  int ny_ = 0, nz_ = 0;
};

}  // namespace pose::raycast::internal
