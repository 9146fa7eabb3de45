#pragma once
/// Ground-robot view of the 3D occupancy map (POSE Sec. IV-E, after SEDEM): a 2D grid over
/// the exploration bounds whose cells are Unknown, Free or Obstacle according to the voxels
/// of the body-height band above the floor, with a clearance field (distance to the nearest
/// obstacle cell) that blocks cells closer than the footprint inflation radius.
///
/// A cell aggregates the map columns whose centres fall into it: Obstacle if any voxel of
/// the band is occupied, else Free if any is free, else Unknown. The floor is the plane
/// z = 0 (all built-in scenes are flat). Updates are incremental: update() recomputes only
/// the cells under the map blocks a scan touched; the clearance field (cv::distanceTransform,
/// ~1 ms on the largest scene) is recomputed at the end of the update that moved an
/// obstacle cell.
///
/// Each update also refreshes a per-cell step-cost array (blocked, unknown factor, clearance
/// penalty), so that a path search reads one number per relaxation instead of recomputing
/// the clearance penalty, and counts the updates in which some cell became cheaper
/// (costDecreaseVersion): while it stays the same, costs have only risen, so a path whose
/// cost is unchanged is still optimal (the revalidation rule of the tour's cost cache).
///
/// Thread-safety: updates are not thread-safe; the const accessors write nothing, so any
/// number of threads may read a grid that nobody updates.
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "pose/map/occupancy_map.hpp"

namespace pose::planning {

using Vector2d = Eigen::Vector2d;
using Vector2i = Eigen::Vector2i;

enum class CellState : uint8_t { kUnknown = 0, kFree = 1, kObstacle = 2 };

struct TraversabilityOptions {
  Eigen::AlignedBox2d bounds_W{Vector2d(0, 0), Vector2d(10, 10)};  ///< exploration bounds
  double cell_m = 0.2;          ///< planning grid resolution (a multiple of the map's is best)
  double band_min_z_m = 0.1;    ///< obstacle band above the floor: lowest voxel centre counted
  double band_max_z_m = 0.9;    ///< highest voxel centre counted (Spot with its LiDAR ~0.8 m)
  /// Cells whose centre is closer than this (plus half a cell: an obstacle cell's surface
  /// may lie that much nearer than its centre) to an obstacle cell centre are blocked.
  /// Spot is 0.5 m wide: 0.4 m leaves 0.15 m each side when driving straight.
  double inflation_m = 0.4;
  double comfort_m = 1.0;       ///< free cells closer than this cost more (paths keep off walls)
  double proximity_cost = 2.0;  ///< extra cost factor at the inflation radius, falling to 0 at comfort_m
  double unknown_cost = 1.0;    ///< cost factor of unknown cells (1: unknown is as cheap as free)
};

class TraversabilityGrid {
 public:
  /// Throws InvalidArgument for an empty bounds box or a non-positive cell size / band.
  explicit TraversabilityGrid(const TraversabilityOptions& options);

  /// Recomputes the cells under the given map blocks (packed indices, as
  /// ScanInserter::lastTouchedBlocks reports them). Blocks outside the band are skipped.
  void update(const map::OccupancyMap& map, std::span<const uint64_t> touched_blocks);
  /// Recomputes every cell from the map.
  void rebuild(const map::OccupancyMap& map);

  const TraversabilityOptions& options() const { return options_; }
  int width() const { return width_; }
  int height() const { return height_; }
  int numCells() const { return width_ * height_; }
  bool inside(const Vector2i& c) const { return c.x() >= 0 && c.y() >= 0 && c.x() < width_ && c.y() < height_; }
  int index(const Vector2i& c) const { return c.y() * width_ + c.x(); }
  Vector2i cellOfIndex(int i) const { return {i % width_, i / width_}; }
  /// Cell containing p (may lie outside the grid; check inside()).
  Vector2i cellOf(const Vector2d& p_W) const;
  Vector2d centerOf(const Vector2i& c) const;

  CellState state(int i) const { return static_cast<CellState>(state_[i]); }
  CellState state(const Vector2i& c) const { return state(index(c)); }
  /// Distance (m) from the cell centre to the nearest obstacle cell centre, or to the
  /// centre of the nearest cell just outside the bounds (the bounds are walls).
  double clearance(int i) const;
  /// Obstacle or within the inflation radius of one: the robot's centre may not enter.
  bool blocked(int i) const { return blocked_[static_cast<size_t>(i)] != 0; }
  bool blocked(const Vector2i& c) const { return blocked(index(c)); }
  /// Cost factor of entering cell i (>= 1), infinity when blocked.
  double stepCost(int i) const { return step_cost_[static_cast<size_t>(i)]; }
  /// Incremented by every update after which some cell's step cost is lower than before
  /// (an obstacle gone, unknown turned into cheaper free space). Unchanged: costs only rose.
  uint64_t costDecreaseVersion() const { return cost_decrease_version_; }
  /// True if the straight segment a → b crosses no blocked cell (sampled every cell/2).
  bool segmentClear(const Vector2d& a_W, const Vector2d& b_W) const;
  /// True if Spot's footprint rectangle (length × width, plus `margin_m` on every side) at
  /// (p, ψ) covers no obstacle cell. Unknown cells are allowed.
  bool footprintClear(const Vector2d& p_W, double yaw_rad, double length_m, double width_m,
                      double margin_m) const;

  /// Increments whenever a cell's state changes.
  uint64_t version() const { return version_; }
  /// Cells changed by the last update()/rebuild().
  size_t lastChangedCells() const { return last_changed_; }
  size_t count(CellState s) const;

 private:
  void recomputeCell(const map::OccupancyMap& map, map::OccupancyMap::ConstAccessor& acc, int cx, int cy);
  /// Recomputes the clearance field when an update moved an obstacle cell, then the step
  /// costs of every cell (after a clearance change) or of the cells the update changed.
  void refreshCosts();
  void refreshClearance();
  /// Blocked flag and step cost of cell i from its state and clearance; true if it got cheaper.
  bool refreshCellCost(int i);

  TraversabilityOptions options_;
  int width_ = 0, height_ = 0;
  std::vector<uint8_t> state_;
  std::vector<float> clearance_;  // metres; refreshed by every update that moved an obstacle
  bool clearance_dirty_ = true;
  std::vector<double> step_cost_;   // stepCost(i), refreshed with the clearance / the cell
  std::vector<uint8_t> blocked_;    // blocked(i)
  std::vector<int> changed_cells_;  // cells whose state the current update changed
  uint64_t cost_decrease_version_ = 0;
  uint64_t version_ = 0;
  size_t last_changed_ = 0;
};

}  // namespace pose::planning
