#pragma once
// The ray queries' SIMD path (Eigen-facing side of map_walk_kernels.hpp): a dense table of
// the blocks a bundle of rays can cross, and the lockstep walk over it. Each function
// returns false, having done nothing, where the SIMD path does not apply (CPU, batch too
// small for the table to pay, table too large); the caller then walks the scalar way.
#include <span>
#include <vector>

#include "pose/map/occupancy_map.hpp"
#include "pose/raycast/ray_queries.hpp"

namespace pose::raycast::internal {

/// castRays for rays that were validated and whose ends were cut to the key range
/// (ends_W[i] = origin + unit direction · length[i]); fills out (size n) exactly as the
/// scalar walk would. `lengths` are |end - origin|.
bool castRaysSimd(const map::OccupancyMap& map, std::span<const Vector3d> origins_W, std::span<const Vector3d> ends_W,
                  std::span<const double> lengths, UnknownPolicy policy, bool parallel, std::vector<RayCastResult>* out);

/// The unknown voxels in [count_lo, count_hi] that the rays origin_W → ends_W[i] reach before
/// their first occupied voxel, as packed offsets from count_lo (x | y << 21 | z << 42;
/// repeats allowed) in `found`.
bool unknownReachedSimd(const map::OccupancyMap& map, const Vector3d& origin_W, std::span<const Vector3d> ends_W,
                        const map::VoxelKey& count_lo, const map::VoxelKey& count_hi, std::vector<uint64_t>* found);

}  // namespace pose::raycast::internal
