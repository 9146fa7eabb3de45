#pragma once
/// Read-only ray queries against an OccupancyMap: first hit along a ray, and the number of
/// distinct unknown voxels a bundle of rays reaches (the core of the exploration gain and
/// the posture gain G(v, θ, φ) of POSE Sec. IV-B (c)).
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "pose/map/occupancy_map.hpp"

namespace pose::raycast {

/// How castRay treats unknown voxels.
enum class UnknownPolicy {
  kPassThrough,  ///< unknown space is transparent; only occupied voxels stop the ray
  kStop,         ///< the first unknown voxel stops the ray (reported as kUnknown)
};

struct RayCastResult {
  enum class Outcome { kOccupied, kUnknown, kNoHit };
  Outcome outcome = Outcome::kNoHit;
  map::VoxelKey key = map::VoxelKey::Zero();  ///< the stopping voxel (unset for kNoHit)
  double distance_m = 0.0;  ///< distance from the origin to where the ray enters that voxel
};

/// Slab test: narrows [*t0, *t1] (set them first, e.g. to [0, range]) to the parameters t
/// for which origin + t·dir lies in `box`; false when nothing is left.
bool clipRayToBox(const Vector3d& origin_W, const Vector3d& dir_W, const AlignedBox3d& box_W, double* t0,
                  double* t1);

/// Walks from origin_W along direction_W (any non-zero length; normalised here) up to
/// max_range_m and reports the first occupied voxel (or unknown, per policy). The origin
/// voxel itself counts. Throws InvalidArgument for a non-finite/zero direction or a
/// non-positive range, OutOfRange for an origin beyond the key range.
RayCastResult castRay(const map::OccupancyMap& map, const Vector3d& origin_W,
                      const Vector3d& direction_W, double max_range_m,
                      UnknownPolicy policy = UnknownPolicy::kPassThrough);

/// castRay for a batch of rays (origins[i], directions[i]), spread over oneTBB threads when
/// `parallel` (results identical). The CastRays RPC's kernel. Throws like castRay, naming
/// the first bad ray, before casting anything.
std::vector<RayCastResult> castRays(const map::OccupancyMap& map, std::span<const Vector3d> origins_W,
                                    std::span<const Vector3d> directions_W, double max_range_m,
                                    UnknownPolicy policy = UnknownPolicy::kPassThrough, bool parallel = true);

struct UnknownCountOptions {
  double max_range_m = 8.0;  ///< ρ_max: rays end here
  /// When set, only unknown voxels whose centres lie in this box count, and each ray ends
  /// where it leaves the box (it still walks the map up to the box, for occlusion).
  std::optional<AlignedBox3d> region_W;
  bool parallel = true;  ///< spread rays over oneTBB threads (result is identical)
};

/// Number of distinct unknown voxels reached by rays from origin_W along each direction
/// (unit vectors, world frame). Rays pass through unknown voxels and stop at the first
/// occupied one (which is not counted). Throws like castRay.
size_t countUnknownReached(const map::OccupancyMap& map, const Vector3d& origin_W,
                           std::span<const Vector3d> directions_W,
                           const UnknownCountOptions& options);

/// The distinct unknown voxels that countUnknownReached counts, as sorted packed keys
/// (map::packVoxelKey) — for set arithmetic such as "new coverage over already chosen
/// viewpoints". Sequential.
std::vector<uint64_t> collectUnknownReached(const map::OccupancyMap& map, const Vector3d& origin_W,
                                            std::span<const Vector3d> directions_W,
                                            const UnknownCountOptions& options);

}  // namespace pose::raycast
