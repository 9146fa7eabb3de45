#pragma once
/// The free-space pass of scan insertion in three implementations with bit-identical
/// results: scalar (RayWalker, two-level: crosses clamped blocks without stepping), AVX2
/// (8 rays in lockstep) and AVX-512 (16 rays in lockstep). Every walk starts at the scan
/// origin and stores DenseMarkWindow::kFreeBit for each voxel before its end voxel, at
/// bases[window block] + voxel offset (the sink for clamped blocks). Plain arrays only: the
/// SIMD units must not instantiate inline code shared with baseline units.
#include <cstddef>
#include <cstdint>

#include "pose/raycast/ray_walker.hpp"

namespace pose::raycast::internal {

/// One scan's rays and the window they mark, all coordinates in voxel units (metres times
/// 1 / resolution, the same products RayWalker forms).
struct FreeSpaceJob {
  double origin[3] = {0, 0, 0};
  const double* end_x = nullptr;  ///< ray ends (after the max-range cut), valid rays only
  const double* end_y = nullptr;
  const double* end_z = nullptr;
  size_t num_rays = 0;
  int32_t window_key[3] = {0, 0, 0};  ///< key of the window's first voxel
  int32_t blocks_x = 0, blocks_y = 0;  ///< window extent in blocks
  const uint32_t* bases = nullptr;     ///< per window block: offset of its marks (or the sink)
  uint32_t sink = 0;
  uint8_t* marks = nullptr;
};

/// Marks rays [begin, end). `atomic`: other threads mark the same window concurrently.
void markFreeSpaceScalar(const FreeSpaceJob& job, size_t begin, size_t end, bool atomic);
void markFreeSpaceAvx2(const FreeSpaceJob& job, size_t begin, size_t end, bool atomic);
void markFreeSpaceAvx512(const FreeSpaceJob& job, size_t begin, size_t end, bool atomic);

/// The scalar two-level free-space walk of one ray: calls mark(key) for every voxel before
/// the end voxel, except in blocks for which skip(block_index) is true, which it crosses
/// with RayWalker::skipBlock (exact: the walk continues from the same state).
template <typename Skip, typename Mark>
POSE_ALWAYS_INLINE void walkFreeSpace(RayWalker& walker, Skip&& skip, Mark&& mark) {
  int left = walker.numVoxels() - 1;  // every voxel but the end voxel
  map::VoxelKey key = map::VoxelKey::Zero();
  while (left > 0) {
    const map::BlockIndex b = map::blockOf(walker.peek());
    if (skip(b)) {
      left -= walker.skipBlock();
      continue;
    }
    do {
      walker.step(&key);
      mark(static_cast<const map::VoxelKey&>(key));
    } while (--left > 0 && map::blockOf(walker.peek()) == b);
  }
}

}  // namespace pose::raycast::internal
