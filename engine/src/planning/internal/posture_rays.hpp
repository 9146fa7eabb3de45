#pragma once
// The posture grid's ray casting, Eigen-facing side (see posture_kernel.hpp for the walk).
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "pose/map/occupancy_map.hpp"
#include "pose/planning/posture.hpp"

namespace pose::planning::internal {

/// The inflated box as a dense voxel index space (voxels whose centres lie inside).
struct BoxIndex {
  map::VoxelKey lo, hi;
  int nx = 0, ny = 0, nz = 0;
  AlignedBox3d box_W;
  bool valid = false;
  BoxIndex(const map::OccupancyMap& map, const AlignedBox3d& box) : box_W(box) {
    valid = map.keyRangeOfBox(box, &lo, &hi);
    if (!valid) return;
    nx = hi.x() - lo.x() + 1;
    ny = hi.y() - lo.y() + 1;
    nz = hi.z() - lo.z() + 1;
  }
  size_t size() const { return static_cast<size_t>(nx) * ny * nz; }
  bool contains(const map::VoxelKey& k) const {
    return (k.array() >= lo.array()).all() && (k.array() <= hi.array()).all();
  }
  uint32_t index(const map::VoxelKey& k) const {
    return static_cast<uint32_t>(((k.z() - lo.z()) * ny + (k.y() - lo.y())) * nx + (k.x() - lo.x()));
  }
};

/// Directions of a (azimuth, elevation) lattice: dirs[i] points at azimuth
/// cells[i].first · azimuth_step and elevation cells[i].second · elevation_step, and leaves
/// the box (or reaches ρ_max) at sensor + dirs[i] · exit_t[i].
struct LatticeRays {
  std::vector<Vector3d> dirs;
  std::vector<std::pair<int, int>> cells;
  std::vector<double> exit_t;
  double azimuth_step_rad = 0.0, elevation_step_rad = 0.0;
};

/// A dense copy of the voxel codes (posture_kernel.hpp) over whole blocks, shared by the
/// queries of one object: the same box, several sensor positions.
struct PostureRegion {
  map::VoxelKey lo = map::VoxelKey::Zero();  ///< first key (a block corner)
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();  ///< extent in voxels
  std::vector<uint8_t> codes, pass_blocks;
  bool covers(const map::VoxelKey& a, const map::VoxelKey& b) const {
    return (a.array() >= lo.array()).all() && ((b - lo).array() < dims.array()).all();
  }
};

/// Codes of the blocks covering keys [key_lo, key_hi], for walks into `box`.
void buildPostureRegion(const map::OccupancyMap& map, const BoxIndex& box, const map::VoxelKey& key_lo,
                        const map::VoxelKey& key_hi, PostureRegion* region);

/// The keys any posture walk from `sensor_key` into `box` can visit: the box, one voxel
/// around it (where the walks end), and the sensor.
void postureWalkKeys(const BoxIndex& box, const map::VoxelKey& sensor_key, map::VoxelKey* lo, map::VoxelKey* hi);

/// Walks each ray from sensor_W along rays.dirs[i] to where it leaves the box (or ρ_max)
/// and ORs masks[i] into voxel_masks[box index] of every unknown box voxel it reaches before
/// the first occupied voxel (box.size() entries, zeroed here). Rays whose mask is 0 are not
/// walked. A ray whose lattice cell no occupied voxel outside the box can shadow (an
/// angular test, conservative) walks to the box without reading voxels. `region` must hold
/// postureWalkKeys(box, key of sensor_W). Runs on raycast::simdPath(); every path gives the
/// same masks.
void castPostureRays(const map::OccupancyMap& map, const PostureRegion& region, const Vector3d& sensor_W,
                     const LatticeRays& rays, std::span<const uint32_t> masks, const BoxIndex& box,
                     std::vector<uint32_t>* voxel_masks);

/// The inflated box of a query (throws InvalidArgument for an empty object box).
BoxIndex postureBox(const map::OccupancyMap& map, const PostureQuery& q, const PostureGridOptions& o);

/// The whole Θ × Φ grid of one query, its walks over `region` (which must hold
/// postureWalkKeys of the query).
PostureGains evaluateInRegion(const map::OccupancyMap& map, const PostureRegion& region, const PostureQuery& q,
                              const BoxIndex& box, const PostureGridOptions& o);

}  // namespace pose::planning::internal
