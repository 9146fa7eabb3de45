#pragma once
/// Integer voxel and block indices of the block-sparse grid.
///
/// A voxel key is floor(p_W / resolution) per axis. Keys are limited to
/// [-kMaxKeyAbs, kMaxKeyAbs) so that a block index packs into 64 bits (21 bits per axis);
/// at 0.1 m that is ±838 km, far beyond any building.
#include <cstdint>

#include "pose/core/types.hpp"

namespace pose::map {

using VoxelKey = Eigen::Vector3i;   ///< voxel index, floor(p / resolution)
using BlockIndex = Eigen::Vector3i; ///< block index, floor(key / kBlockSize)

inline constexpr int kBlockSizeLog2 = 3;
inline constexpr int kBlockSize = 1 << kBlockSizeLog2;  ///< voxels per block edge (8)
inline constexpr int kVoxelsPerBlock = kBlockSize * kBlockSize * kBlockSize;  // 512
inline constexpr int32_t kMaxKeyAbs = 1 << 23;

/// True if every component lies in [-kMaxKeyAbs, kMaxKeyAbs).
inline bool keyInRange(const VoxelKey& key) {
  return (key.array() >= -kMaxKeyAbs).all() && (key.array() < kMaxKeyAbs).all();
}

/// Block containing `key` (arithmetic shift = floor division for negative keys too).
inline BlockIndex blockOf(const VoxelKey& key) {
  return BlockIndex(key.x() >> kBlockSizeLog2, key.y() >> kBlockSizeLog2,
                    key.z() >> kBlockSizeLog2);
}

/// Linear offset of `key` inside its block, x fastest.
inline int voxelOffset(const VoxelKey& key) {
  constexpr int kMask = kBlockSize - 1;
  return (key.x() & kMask) | ((key.y() & kMask) << kBlockSizeLog2) |
         ((key.z() & kMask) << (2 * kBlockSizeLog2));
}

/// Key of the voxel at linear `offset` inside block `block`.
inline VoxelKey keyOf(const BlockIndex& block, int offset) {
  constexpr int kMask = kBlockSize - 1;
  return VoxelKey((block.x() << kBlockSizeLog2) | (offset & kMask),
                  (block.y() << kBlockSizeLog2) | ((offset >> kBlockSizeLog2) & kMask),
                  (block.z() << kBlockSizeLog2) | (offset >> (2 * kBlockSizeLog2)));
}

/// Packs a block index (valid for in-range keys) into one 64-bit word; order-preserving
/// per axis, so sorting packed indices sorts blocks by (x, y, z).
inline uint64_t packBlock(const BlockIndex& b) {
  constexpr int kBits = 21;
  constexpr int64_t kBias = int64_t{1} << (kBits - 1);
  return (static_cast<uint64_t>(b.x() + kBias) << (2 * kBits)) |
         (static_cast<uint64_t>(b.y() + kBias) << kBits) | static_cast<uint64_t>(b.z() + kBias);
}

/// Inverse of packBlock.
inline BlockIndex unpackBlock(uint64_t packed) {
  constexpr int kBits = 21;
  constexpr int64_t kBias = int64_t{1} << (kBits - 1);
  constexpr uint64_t kMask = (uint64_t{1} << kBits) - 1;
  return BlockIndex(static_cast<int>(static_cast<int64_t>((packed >> (2 * kBits)) & kMask) - kBias),
                    static_cast<int>(static_cast<int64_t>((packed >> kBits) & kMask) - kBias),
                    static_cast<int>(static_cast<int64_t>(packed & kMask) - kBias));
}

/// Packs a voxel key with |components| < 2^20 (±105 km at 0.1 m) into 64 bits, 21 bits
/// per axis; order-preserving per axis, so sorted packed keys are sorted by (x, y, z).
inline uint64_t packVoxelKey(const VoxelKey& k) { return packBlock(k); }
inline VoxelKey unpackVoxelKey(uint64_t packed) { return unpackBlock(packed); }

/// Hash for packed block indices and packed voxel keys (the packing itself is not well
/// spread: std::hash<uint64_t> is the identity, and tsl maps index buckets by the low bits).
struct PackedBlockHash {
  size_t operator()(uint64_t packed) const noexcept {
    packed ^= packed >> 33;
    packed *= 0xff51afd7ed558ccdULL;
    packed ^= packed >> 33;
    return static_cast<size_t>(packed);
  }
};

}  // namespace pose::map
