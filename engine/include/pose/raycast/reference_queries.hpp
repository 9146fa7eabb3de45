#pragma once
/// The ray queries of ray_queries.hpp as plain voxel-by-voxel walks (one state lookup per
/// voxel, no block summaries, no bitsets): the obvious implementations the fast ones must
/// equal exactly. For the parity tests and as the "before" peer of the benchmarks.
#include <span>
#include <vector>

#include "pose/raycast/ray_queries.hpp"

namespace pose::raycast::reference {

/// castRay, voxel by voxel (same validation, same result).
RayCastResult castRay(const map::OccupancyMap& map, const Vector3d& origin_W, const Vector3d& direction_W,
                      double max_range_m, UnknownPolicy policy = UnknownPolicy::kPassThrough);

/// castRays, voxel by voxel (oneTBB over rays when `parallel`).
std::vector<RayCastResult> castRays(const map::OccupancyMap& map, std::span<const Vector3d> origins_W,
                                    std::span<const Vector3d> directions_W, double max_range_m,
                                    UnknownPolicy policy = UnknownPolicy::kPassThrough, bool parallel = true);

/// collectUnknownReached, voxel by voxel into a block hash, then sorted.
std::vector<uint64_t> collectUnknownReached(const map::OccupancyMap& map, const Vector3d& origin_W,
                                            std::span<const Vector3d> directions_W,
                                            const UnknownCountOptions& options);

}  // namespace pose::raycast::reference
