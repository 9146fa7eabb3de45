#pragma once
/// Planar semantic inspection viewpoints (POSE Sec. IV-B (a)–(b), SEDEM's viewpoints and
/// the base the posture-aware candidates build on).
///
/// Around each target object: N_s sectors around its centroid c_o (sector s spans
/// [s, s+1)·2π/N_s counter-clockwise from +x, as ObjectModel::sectorOf); in every sector,
/// candidates on the ray through the sector centre at each standoff d ∈ D, base yaw facing
/// c_o. A candidate is removed when its footprint covers an obstacle cell or no path reaches
/// it. Its visibility score S(v) is the panoramic area (px²) of the object's mapped voxels
/// visible from the camera at v: each voxel is ray cast from the camera (occluded if the
/// first occupied voxel on the way is not the voxel itself or a neighbour of it) and
/// counted with its projected area (voxel edge / range × W/2π)² in the equirectangular
/// panorama of width W. Candidates with S < S_min are dropped (an occluded one has S = 0).
/// The geometric default keeps the best candidate per sector; a sector retires once one of
/// its candidates was visited (SectorBook).
#include <cstdint>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "pose/map/occupancy_map.hpp"
#include "pose/planning/path_search.hpp"
#include "pose/planning/posture.hpp"
#include "pose/planning/traversability.hpp"
#include "pose/semantic/object_map.hpp"

namespace pose::planning {

struct SemanticViewpointOptions {
  int num_sectors = 8;                      ///< N_s
  std::vector<double> standoffs_m = {3.0, 4.0, 5.0};  ///< D
  double min_score_px2 = 1000.0;            ///< S_min
  int panorama_width_px = 1024;             ///< W of the panorama S is measured in
  double camera_height_m = 0.80;            ///< camera centre above the floor when level
  double camera_forward_m = 0.15;           ///< camera ahead of the body centre
  double footprint_length_m = 1.1, footprint_width_m = 0.5;
  double footprint_margin_m = 0.1;
  double ray_range_m = 8.0;                 ///< ρ_max for the visibility ray casts
  int max_voxels_scored = 200;              ///< larger objects are scored on an even subsample
  size_t min_object_voxels = 30;            ///< smaller models (fragments) get no viewpoints
};

struct SemanticCandidate {
  uint32_t object_id = 0;
  /// Stable number within the object, 1-based: sector · |D| + standoff index + 1 (the ids a
  /// VLM verdict keeps; the same candidate keeps its id in every cycle).
  int id = 0;
  int sector = 0;
  double standoff_m = 0.0;
  Vector2d position_W = Vector2d::Zero();
  double yaw_rad = 0.0;      ///< base yaw facing the centroid
  int cell = -1;
  double score_px2 = 0.0;    ///< S(v)
  double path_length_m = 0.0;
  /// The object's box when the candidate was scored (eq. 4 looks into it inflated by δ_b);
  /// fixed until the candidate set is rescored, so its posture grid can be reused.
  AlignedBox3d object_box_W;
  /// Eq. (4) for this candidate (POSE Sec. IV-B (c)): set by the planning cycle for the
  /// pose-aware methods (ExplorationPlanner::plan; see lastCandidates), empty otherwise.
  std::optional<PostureGains> posture;
};

/// Sector × standoff positions around `centroid_W` (no checks): ordered by sector, then standoff.
std::vector<SemanticCandidate> sectorCandidates(uint32_t object_id, const Vector3d& centroid_W,
                                                const SemanticViewpointOptions& options);

/// S(v) for a camera at `camera_W` looking at the object's voxels (see file comment).
double visibilityScore(const map::OccupancyMap& map, const semantic::ObjectModel& object, const Vector3d& camera_W,
                       const SemanticViewpointOptions& options);
/// The same for an already extracted voxel list (object.voxels(), sorted). With a band axis
/// n (unit, world frame), only voxels whose direction d from the camera has
/// |asin(d · n)| <= half_fov count: S(v) within a tilted LiDAR band.
double visibilityScore(const map::OccupancyMap& map, const std::vector<map::VoxelKey>& voxels,
                       const Vector3d& camera_W, const SemanticViewpointOptions& options,
                       const Vector3d* band_axis_W = nullptr, double half_fov_rad = 0.0);

/// The occlusion test of S(v): true when the first occupied voxel on the ray from `from_W`
/// to the centre of `key` is `key` itself or a neighbour of it (or there is none). `from_W`
/// must not lie in `key`'s own voxel.
bool voxelUnoccluded(const map::OccupancyMap& map, const Vector3d& from_W, const map::VoxelKey& key);

/// Which sectors are retired (visited).
class SectorBook {
 public:
  void retire(uint32_t object_id, int sector) { retired_.insert({object_id, sector}); }
  bool retired(uint32_t object_id, int sector) const { return retired_.count({object_id, sector}) > 0; }
  size_t size() const { return retired_.size(); }

 private:
  std::set<std::pair<uint32_t, int>> retired_;
};

/// All surviving candidates of one object (checked, scored, S >= S_min), sector order.
std::vector<SemanticCandidate> objectCandidates(const map::OccupancyMap& map, const TraversabilityGrid& grid,
                                                const DistanceField& from_robot, const semantic::ObjectModel& object,
                                                const SemanticViewpointOptions& options);

/// objectCandidates with the scoring (the expensive part: one ray per sampled voxel per
/// candidate) cached per object: scores are recomputed when the object has grown by
/// `regrow_fraction` or they are older than `max_age_s`; the footprint and path checks run
/// every time.
class CandidateCache {
 public:
  double regrow_fraction = 0.1;
  double max_age_s = 10.0;
  std::vector<SemanticCandidate> candidates(const map::OccupancyMap& map, const TraversabilityGrid& grid,
                                            const DistanceField& from_robot, const semantic::ObjectModel& object,
                                            const SemanticViewpointOptions& options, double t_s);
  size_t scorings() const { return scorings_; }

 private:
  struct Entry {
    size_t voxels = 0;
    double t_s = 0.0;
    std::vector<SemanticCandidate> scored;  ///< every sector × standoff, S filled (may be < S_min)
  };
  std::vector<std::pair<uint32_t, Entry>> entries_;
  size_t scorings_ = 0;
};

/// The geometric default: the best-scored candidate of every sector not yet retired.
std::vector<SemanticCandidate> bestPerSector(const std::vector<SemanticCandidate>& candidates, const SectorBook& book);

}  // namespace pose::planning
