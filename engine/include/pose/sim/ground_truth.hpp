#pragma once
/// Ground truth for the coverage metrics (POSE Sec. V-B, DESIGN.md §6).
///
/// S_o* (per target): the voxels at map resolution that contain points sampled on the
/// target's surface (spacing res/3), keeping only samples whose outward offset
/// (0.25·res along the face normal) lies in free space — not below the floor, not inside any
/// primitive of any object. Faces resting on the floor or buried in other parts are
/// therefore not counted.
///
/// V (scene volume): the voxels inside the floor bounds that the robot's LiDAR can reach
/// from somewhere it can stand: a reference sweep with the mission's LiDAR geometry (level
/// body, coarser beams) and ray-cast range from a grid of collision-free base poses
/// connected to the start, inserted into a reference map; V = its known voxels (free and
/// occupied) inside the bounds. Tilting can reveal a little more than V; those voxels do
/// not count, so C_s ≤ 1 and 90 % is reachable.
#include <cstdint>
#include <string>
#include <vector>

#include <tsl/robin_map.h>

#include "pose/map/occupancy_map.hpp"
#include "pose/sensors/lidar_model.hpp"
#include "pose/sim/sim_world.hpp"
#include "pose/sim/spot.hpp"

namespace pose::sim {

struct GroundTruthOptions {
  double resolution_m = 0.1;
  double ray_range_m = 8.0;         ///< ρ_max of the mission
  double sweep_spacing_m = 2.0;     ///< grid of reference poses for V
  sensors::LidarOptions sweep_lidar{.channels = 32, .columns = 512};
};

/// One voxel of S_o*: its key and the axes (bit 0 x, 1 y, 2 z) of the face normals sampled
/// in it. A LiDAR hit one voxel off along such an axis still counts (a face lying on a voxel
/// boundary lands on either side).
struct SurfaceVoxel {
  map::VoxelKey key;
  uint8_t normal_axes = 0;
};

struct TargetTruth {
  uint32_t instance_id = 0;
  uint16_t class_id = 0;  ///< SimWorld::classId of the target's class
  std::string name;
  std::vector<SurfaceVoxel> voxels;  ///< S_o*, sorted by key
  double top_height_m = 0.0;
};

struct GroundTruth {
  double resolution_m = 0.1;
  std::vector<TargetTruth> targets;
  /// V as 512-bit masks per block, keyed by packed block index.
  tsl::robin_map<uint64_t, std::array<uint64_t, 8>, map::PackedBlockHash> scene_volume;
  size_t scene_volume_voxels = 0;
  size_t sweep_poses = 0;
  size_t targetVoxels() const;
};

GroundTruth buildGroundTruth(const SimWorld& world, const SpotParams& spot, const GroundTruthOptions& options);

/// C_o(t) and C_s(t), updated incrementally.
/// C_o = Σ|S_o(t)| / Σ|S_o*|. With kObjectModels (the mission default, as in the paper),
/// S_o(t) is the set of voxels of S_o* that the semantic object models have reconstructed;
/// with kMapOccupancy (no semantic mapping) those the occupancy map has seen occupied. In
/// both a voxel counts when it, or its neighbour along one of its face normals, is hit,
/// and stays counted. C_s = |(V_free ∪ V_occ) ∩ V| / |V|, from the touched map blocks.
class CoverageTracker {
 public:
  enum class ObjectSource { kObjectModels, kMapOccupancy };
  explicit CoverageTracker(const GroundTruth& truth, ObjectSource source = ObjectSource::kObjectModels);
  /// Re-examines the given blocks (packed indices) of `map`.
  void update(const map::OccupancyMap& map, const std::vector<uint64_t>& touched_blocks);
  /// Voxels that object models of class `class_id` reconstructed for the first time
  /// (kObjectModels); only targets of that class can be covered by them.
  void markReconstructed(const std::vector<map::VoxelKey>& voxels, uint16_t class_id);
  double objectCoverage() const;
  double objectCoverage(size_t target_index) const;
  double sceneCoverage() const;

 private:
  void markObserved(uint32_t target, uint32_t voxel);

  const GroundTruth* truth_;
  ObjectSource source_;
  struct Ref {
    uint32_t target;
    uint32_t voxel;
  };
  tsl::robin_map<uint64_t, std::vector<Ref>, map::PackedBlockHash> surface_by_block_;
  tsl::robin_map<uint64_t, std::vector<Ref>, map::PackedBlockHash> surface_by_key_;  // object mode
  std::vector<std::vector<uint8_t>> observed_;
  std::vector<size_t> observed_count_;
  size_t observed_total_ = 0, surface_total_ = 0;
  tsl::robin_map<uint64_t, uint32_t, map::PackedBlockHash> known_in_block_;
  size_t known_total_ = 0;
};

}  // namespace pose::sim
