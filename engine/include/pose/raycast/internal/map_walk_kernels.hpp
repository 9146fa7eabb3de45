#pragma once
/// Lockstep walks of ray bundles through an OccupancyMap's voxels (castRays, the
/// unknown-voxel counts) over a dense table of block pointers: the SIMD counterpart of the
/// two-level scalar walks in ray_queries.cpp, with identical results (each lane does
/// RayWalker's arithmetic; a lane stops where the scalar walk stops). Plain arrays only.
#include <cstddef>
#include <cstdint>

namespace pose::raycast::internal {

/// What a ray of a map walk found (first-hit mode).
enum : uint8_t { kWalkNoHit = 0, kWalkOccupied = 1, kWalkUnknown = 2 };

/// Rays and the blocks they cross, coordinates in voxel units.
struct MapWalkJob {
  /// Per-ray origins; null: every ray starts at `origin`.
  const double* origin_x = nullptr;
  const double* origin_y = nullptr;
  const double* origin_z = nullptr;
  double origin[3] = {0, 0, 0};
  const double* end_x = nullptr;
  const double* end_y = nullptr;
  const double* end_z = nullptr;
  size_t num_rays = 0;
  /// Blocks [block_lo, block_lo + block_dims), x fastest; never null (an all-unknown block
  /// stands in for unallocated ones); every walk stays inside.
  int32_t block_lo[3] = {0, 0, 0};
  int32_t block_dims[3] = {0, 0, 0};
  const int16_t* const* blocks = nullptr;
  int16_t occupied_raw = 0;

  // First-hit mode (castRays), when `outcome` is set: a ray stops at its first occupied
  // voxel, or unknown one with stop_at_unknown; per ray the outcome, the key and the entry
  // parameter of the stopping voxel.
  bool stop_at_unknown = false;
  uint8_t* outcome = nullptr;
  int32_t* hit_key = nullptr;  ///< 3 per ray
  double* hit_t = nullptr;

  // Count mode (unknown voxels reached), when `found` is set: a ray stops at its first
  // occupied voxel; every unknown voxel before it inside [count_lo, count_hi] is appended to
  // found as (x - count_lo) | (y - count_lo) << 21 | (z - count_lo) << 42 (repeats allowed).
  int32_t count_lo[3] = {0, 0, 0};
  int32_t count_hi[3] = {0, 0, 0};
  uint64_t* found = nullptr;
  size_t found_capacity = 0;  ///< entries; the walk stops appending (and says so) when full
};

/// Runs the job on AVX-512 (16 lanes); returns the entries appended to `found` (count
/// mode), or SIZE_MAX when it ran out of capacity (then the caller walks the scalar way).
size_t walkMapAvx512(const MapWalkJob& job);

}  // namespace pose::raycast::internal
