#pragma once
/// Path search on the traversability grid (POSE Sec. IV-E: "the execution state machine
/// permits planning into unknown space"): 8-connected moves through free and unknown cells,
/// never through blocked ones; a move's cost is its length times the entered cell's cost
/// factor. Two forms: a Dijkstra field from one source (all costs-to-go at once: the robot's
/// reachability, L(P) of every candidate, and the tour's cost rows) and a point-to-point A*
/// (octile heuristic, admissible since every factor is >= 1).
#include <limits>
#include <span>
#include <vector>

#include "pose/planning/traversability.hpp"

namespace pose::planning {

inline constexpr double kUnreachable = std::numeric_limits<double>::infinity();

/// Dijkstra field from one source cell.
class DistanceField {
 public:
  /// Runs Dijkstra from `source` (a cell index). A blocked source is allowed: the search
  /// leaves it through blocked cells until the first unblocked one (a robot that starts
  /// against a wall can still drive away). With `targets`, the search stops once all of
  /// them are settled (their costs are then final; others may be kUnreachable).
  DistanceField(const TraversabilityGrid& grid, int source, std::span<const int> targets = {});

  int source() const { return source_; }
  /// Weighted cost-to-go (metres × cost factor) to cell i; kUnreachable if not reached.
  double cost(int i) const { return cost_[static_cast<size_t>(i)]; }
  bool reached(int i) const { return cost(i) < kUnreachable; }
  /// Cells from the source to i (inclusive), empty if unreachable.
  std::vector<int> cellsTo(int i) const;
  /// Geometric length (m) of the path to i: the polyline through cell centres.
  double lengthTo(int i) const;
  size_t settledCells() const { return settled_; }

 private:
  const TraversabilityGrid* grid_;
  int source_;
  std::vector<double> cost_;
  std::vector<int> parent_;
  size_t settled_ = 0;
};

/// A* from cell `from` to cell `to`; returns the cells (inclusive), empty if none.
std::vector<int> findPath(const TraversabilityGrid& grid, int from, int to);

/// The cost a DistanceField from cells.front() gives cells.back() when `cells` is its path:
/// the move costs summed from the source in path order (the same floating-point sum, so a
/// path the field found gets back exactly its cost). kUnreachable if a move is impossible
/// or two cells are not neighbours.
double pathCost(const TraversabilityGrid& grid, std::span<const int> cells);

/// Polyline length (m) through the centres of the given cells.
double pathLength(const TraversabilityGrid& grid, std::span<const int> cells);

/// Shortens a cell path to waypoints (world coordinates): greedy line-of-sight shortcuts
/// that never cross a blocked cell. The first waypoint is the first cell's centre.
std::vector<Vector2d> simplifyPath(const TraversabilityGrid& grid, std::span<const int> cells);

}  // namespace pose::planning
