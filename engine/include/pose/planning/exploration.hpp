#pragma once
/// Frontiers and exploration viewpoints (POSE Sec. IV-E, eq. (9), after SEDEM).
///
/// Frontier cells are known-free, unblocked cells with an unknown 4-neighbour on the
/// traversability grid (its band is the traversable height); 8-connected frontier cells form
/// clusters (cv::connectedComponentsWithStats). Candidates are sampled on each reachable
/// cluster. The gain g(n) of a position is the number of distinct unknown voxels that the
/// level LiDAR model reaches from there within ρ_max (raycast::collectUnknownReached); the
/// reward of the robot's path P = (n_1 … n_K) to a candidate is
///     r(P) = Σ_j γ^(K−j) g(n_j) / (L(P)/u),
/// with intermediate nodes every `node_spacing_m` along the path. Candidates are taken in
/// descending reward and kept only if at least `min_new_fraction` of their unknown voxels
/// are not already reached from a kept one.
#include <cstdint>
#include <vector>

#include <tsl/robin_map.h>

#include "pose/map/occupancy_map.hpp"
#include "pose/planning/path_search.hpp"
#include "pose/planning/traversability.hpp"

namespace pose::planning {

struct FrontierCluster {
  std::vector<int> cells;  ///< cell indices, ascending
  Vector2d centroid_W = Vector2d::Zero();
};

/// Frontier clusters with at least `min_cells` cells, ordered by their smallest cell index.
std::vector<FrontierCluster> findFrontiers(const TraversabilityGrid& grid, int min_cells);

/// The ray bundle and range of the gain g(n).
struct GainOptions {
  double sensor_height_m = 0.70;  ///< level LiDAR above the floor
  double half_fov_rad = 22.5 * 3.14159265358979323846 / 180.0;
  int channels = 8;               ///< rays per column (a subsample of the LiDAR's)
  int columns = 48;               ///< 7.5° apart: 1 m between rays at 8 m
  /// A cached gain near a new scan is recomputed only once it is this old: gains change
  /// slowly, and recomputing every cell within ρ_max every cycle dominated the cycle time.
  double refresh_s = 3.0;
  /// Gains are cached per square of this many grid cells (3: 0.6 m), evaluated at the first
  /// cell asked for in it: frontier samples move a little every cycle, and g(n) hardly
  /// changes over 0.6 m.
  int lattice_cells = 3;
  double range_m = 8.0;           ///< ρ_max
  AlignedBox3d region_W;          ///< only unknown voxels inside count (the exploration volume)
};

/// g(n) with a cache per lattice square. Entries near where the robot scanned are dropped with
/// invalidateAround(); everything else stays valid (the map changes only within ρ_max of a
/// scan).
class GainEvaluator {
 public:
  explicit GainEvaluator(const GainOptions& options);
  /// Distinct unknown voxels reached from the centre of grid cell `cell` (sorted packed keys).
  const std::vector<uint64_t>& unknownAt(const map::OccupancyMap& map, const TraversabilityGrid& grid, int cell);
  double gainAt(const map::OccupancyMap& map, const TraversabilityGrid& grid, int cell) {
    return static_cast<double>(unknownAt(map, grid, cell).size());
  }
  /// Marks cached cells within range_m (+ margin) of the segment a → b the robot scanned
  /// along at time t_s as changed: they are recomputed when next asked for, once at least
  /// refresh_s old.
  void invalidateAround(const TraversabilityGrid& grid, const Vector2d& a_W, const Vector2d& b_W, double t_s);
  /// Time stamped on entries computed from now on.
  void setTime(double t_s) { now_s_ = t_s; }
  void clear() { cache_.clear(); }
  size_t evaluations() const { return evaluations_; }
  const GainOptions& options() const { return options_; }
  /// The ray bundle of g(n) (unit vectors, level body).
  const std::vector<Vector3d>& directions() const { return directions_; }

 private:
  GainOptions options_;
  std::vector<Vector3d> directions_;
  struct Entry {
    std::vector<uint64_t> keys;
    double computed_s;
    bool changed = false;  ///< the map changed near it since computed_s
    int cell = -1;         ///< where it was evaluated
  };
  tsl::robin_map<int, Entry> cache_;
  size_t evaluations_ = 0;
  double now_s_ = 0.0;
};

struct ExplorationOptions {
  double gamma = 0.5;               ///< γ of eq. (9): discount of earlier path nodes
  double node_spacing_m = 3.0;      ///< intermediate gain nodes along the path
  double speed_mps = 1.2;           ///< u
  int max_clusters = 6;             ///< nearest (by path cost) clusters sampled
  int samples_per_cluster = 4;
  double min_gain = 40.0;           ///< candidates reaching fewer unknown voxels are dropped
  double min_new_fraction = 0.3;    ///< "sufficient additional coverage"
  int max_viewpoints = 6;
  double min_clearance_m = 0.6;     ///< candidates keep this far from obstacles
};

struct ExplorationViewpoint {
  Vector2d position_W = Vector2d::Zero();
  int cell = -1;
  int cluster = -1;
  double gain = 0.0;           ///< g(n_K)
  double path_length_m = 0.0;  ///< L(P) from the robot
  double reward = 0.0;         ///< r(P)
  double new_gain = 0.0;       ///< unknown voxels not reached from better viewpoints
};

/// Samples, scores and selects exploration viewpoints. `from_robot` is the robot's field.
std::vector<ExplorationViewpoint> selectExplorationViewpoints(const map::OccupancyMap& map,
                                                              const TraversabilityGrid& grid,
                                                              const DistanceField& from_robot,
                                                              const std::vector<FrontierCluster>& clusters,
                                                              GainEvaluator& gains, const ExplorationOptions& options);

}  // namespace pose::planning
