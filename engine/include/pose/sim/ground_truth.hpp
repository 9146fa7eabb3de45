#pragma once
/// Ground truth for the coverage metrics (POSE Sec. III and V-B, DESIGN.md §6), from the
/// geometry alone — primitives and imported meshes alike.
///
/// S_o* (per target): the voxels at map resolution that contain points sampled on the
/// target's surface (spacing res/3) whose outward offset q (0.25·res along the face normal)
/// lies in exterior free space: not inside any solid — a primitive, a closed mesh component,
/// the floor or a perimeter wall — and connected to where the robot stands (SceneSolids: a
/// flood fill of the free space from the LiDAR above every reachable base position). Faces
/// resting on the floor, against a wall, buried in other parts or touching other goods, and
/// faces inside sealed cavities, therefore do not count. Open mesh surfaces are sampled on
/// both sides. A q in a gap too narrow for the fill's cells to resolve (no free cell centre
/// in sight) counts, as it did before the fill.
///
/// S_o,res (per target): the voxels of S_o* that no reachable, collision-free configuration
/// within the posture limits can observe (observability.hpp). C_o max = Σ|S_o* \ S_o,res| /
/// Σ|S_o*|: the coverage an oracle observing every observable voxel would score.
///
/// V (scene volume): the voxels inside the floor bounds that the robot's LiDAR can reach
/// from somewhere it can stand: a reference sweep with the mission's LiDAR geometry (level
/// body, coarser beams) and ray-cast range from a grid of collision-free base poses
/// connected to the start, inserted into a reference map; V = its known voxels (free and
/// occupied) inside the bounds, i.e. V \ V_res of the paper with V_res what that sweep does
/// not reach. Tilting can reveal a little more than V; those voxels do not count, so C_s ≤ 1
/// and 90 % is reachable.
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
  double flood_cell_m = 0.05;       ///< cells of the exterior flood fill (SceneSolids)
  /// Base-position grid of the observability oracle (and the flood fill's seeds).
  double oracle_spacing_m = 0.25;
  /// Reach of a return that can count towards C_o (ObservabilityOptions::range_m); ≤ 0:
  /// ray_range_m.
  double observe_range_m = 0.0;
  double range_noise_std_m = 0.0;   ///< the mission LiDAR's range noise σ (returns land ±4σ)
  bool observability = true;        ///< false: every voxel of S_o* counts as observable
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
  /// Parallel to voxels: 1 for S_o* \ S_o,res (observable), 0 for S_o,res.
  std::vector<uint8_t> observable;
  size_t observable_voxels = 0;
  double top_height_m = 0.0;
  double coMax() const;  ///< |S_o* \ S_o,res| / |S_o*|
};

/// What ground truth found on the way (metrics.json "ground_truth").
struct GroundTruthStats {
  size_t closed_components = 0, open_components = 0;  ///< of the mesh objects
  size_t exterior_cells = 0;        ///< flood-fill cells reached
  double flood_cell_m = 0.0;
  size_t samples = 0;               ///< surface samples of the targets (sides tried)
  size_t samples_in_solid = 0;      ///< offset point inside a solid (touching or buried)
  size_t samples_enclosed = 0;      ///< offset point in free space not connected to the robot's
  size_t samples_unresolved = 0;    ///< counted; the fill could not resolve the gap
  size_t oracle_positions = 0;      ///< reachable base positions of the observability oracle
  double observe_range_m = 0.0;
  /// C_o max of a LiDAR without range noise (the noise margin set to 0), for comparison.
  double c_o_max_noise_free = 0.0;
  // Wall-clock seconds (metrics.json compute block): flood fill, S_o*, S_o,res, V.
  double solids_s = 0.0, surface_s = 0.0, observable_s = 0.0, volume_s = 0.0;
};

struct GroundTruth {
  double resolution_m = 0.1;
  std::vector<TargetTruth> targets;
  /// V as 512-bit masks per block, keyed by packed block index.
  tsl::robin_map<uint64_t, std::array<uint64_t, 8>, map::PackedBlockHash> scene_volume;
  size_t scene_volume_voxels = 0;
  size_t sweep_poses = 0;
  GroundTruthStats stats;
  size_t targetVoxels() const;      ///< Σ|S_o*|
  size_t observableVoxels() const;  ///< Σ|S_o* \ S_o,res|
  double coMax() const;             ///< C_o max of the scene
};

/// S_o*, S_o,res and V (see the top of this file). Throws InvalidArgument for a non-positive
/// oracle spacing or flood-fill cell.
GroundTruth buildGroundTruth(const SimWorld& world, const SpotParams& spot, const GroundTruthOptions& options);
/// The targets' part only (S_o*, S_o,res and stats; no scene volume V).
GroundTruth buildSurfaceTruth(const SimWorld& world, const SpotParams& spot, const GroundTruthOptions& options);

/// C_o(t) and C_s(t), updated incrementally.
/// C_o = Σ|S_o(t)| / Σ|S_o*| (the paper's); C_o of the observable surface =
/// Σ|S_o(t) ∩ (S_o* \ S_o,res)| / Σ|S_o* \ S_o,res|. With kObjectModels (the mission default, as in the paper),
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
  double observableCoverage() const;
  /// Voxels of S_o,res counted as observed: 0 unless the bound is wrong.
  size_t observedOutsideBound() const { return observed_total_ - observed_observable_; }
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
  size_t observed_total_ = 0, surface_total_ = 0, observed_observable_ = 0, observable_total_ = 0;
  tsl::robin_map<uint64_t, uint32_t, map::PackedBlockHash> known_in_block_;
  size_t known_total_ = 0;
};

}  // namespace pose::sim
