#pragma once
/// Per-block summary of an OccupancyMap block: how many of its 8³ voxels are unknown, free,
/// free at the lower clamp, and occupied. The map keeps it exact under every write, so that
/// a ray walk can decide a whole block from it (cross an all-free block without reading its
/// voxels, a block without occupied voxels when only occupancy stops the ray, ...) and scan
/// insertion can cross a block whose voxels are all at the lower clamp without marking it
/// (a miss there changes nothing, as OctoMap exploits).
#include <cstdint>

#include "pose/map/voxel_key.hpp"

namespace pose::map {

/// Voxel classes a summary counts. kClampedFree: free and exactly at the lower clamp, so a
/// miss leaves it unchanged.
enum class VoxelClass : uint8_t { kUnknown = 0, kFree = 1, kClampedFree = 2, kOccupied = 3 };

/// Counts per class; they always add up to kVoxelsPerBlock.
struct BlockSummary {
  uint16_t unknown = kVoxelsPerBlock;
  uint16_t free = 0;          ///< free, above the lower clamp
  uint16_t clamped_free = 0;  ///< free, at the lower clamp
  uint16_t occupied = 0;

  bool allUnknown() const { return unknown == kVoxelsPerBlock; }
  /// Every voxel free (clamped or not): nothing stops or counts a ray that only looks for
  /// occupied or unknown voxels.
  bool allFree() const { return free + clamped_free == kVoxelsPerBlock; }
  /// Every voxel at the lower clamp: a miss anywhere in the block is a no-op.
  bool allClampedFree() const { return clamped_free == kVoxelsPerBlock; }
  bool hasOccupied() const { return occupied != 0; }
  bool hasUnknown() const { return unknown != 0; }

  void add(VoxelClass c, int n) {
    switch (c) {
      case VoxelClass::kUnknown: unknown = static_cast<uint16_t>(unknown + n); break;
      case VoxelClass::kFree: free = static_cast<uint16_t>(free + n); break;
      case VoxelClass::kClampedFree: clamped_free = static_cast<uint16_t>(clamped_free + n); break;
      case VoxelClass::kOccupied: occupied = static_cast<uint16_t>(occupied + n); break;
    }
  }
  bool operator==(const BlockSummary&) const = default;
};

/// Summary of a block that was never allocated (all unknown).
inline constexpr BlockSummary kUnallocatedSummary{};

}  // namespace pose::map
