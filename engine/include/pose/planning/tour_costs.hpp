#pragma once
/// The open-TSP cost matrix of one planning cycle (DESIGN.md §5): node 0 is the robot,
/// nodes 1..n the viewpoints; cost = path cost / u + turning / ω (travelTime). Paths:
/// the robot's Dijkstra field for row 0; straight clear legs cost their length; of the
/// viewpoints out of each other's sight, the `exact_neighbours` nearest get an
/// early-stopping Dijkstra field, the rest the triangle-inequality estimate
/// max(|ab|, |L(robot, b) − L(robot, a)|) × detour_factor (far apart, rarely adjacent in a
/// good tour).
#include <cstdint>
#include <optional>
#include <unordered_map>
#include <vector>

#include "pose/planning/exploration_planner.hpp"
#include "pose/planning/tsp/cost_matrix.hpp"

namespace pose::planning {

struct TourCostOptions {
  int exact_neighbours = 6;
  double detour_factor = 1.2;
};

/// Exact path costs between viewpoint cells, kept across planning cycles. The
/// revalidation rule: a cached path (its cells and cost) is still the optimum — to the
/// last bit of what a fresh Dijkstra field would give — while no cell of the grid got
/// cheaper since it was stored (TraversabilityGrid::costDecreaseVersion) and the path's
/// cost recomputed on the current grid (pathCost) equals the stored one: every other path
/// can only have become dearer, and Dijkstra's cost is the minimum over paths of that same
/// floating-point sum. An unreachable pair stays unreachable while nothing got cheaper.
/// Entries unused for `max_idle_cycles` cycles are dropped. Not thread-safe.
class PathCostCache {
 public:
  explicit PathCostCache(int max_idle_cycles = 10) : max_idle_cycles_(max_idle_cycles) {}
  /// The exact cost from cell `from` to cell `to` if the cached path is still valid.
  std::optional<double> lookup(const TraversabilityGrid& grid, int from, int to);
  /// Stores the cost a DistanceField from `from` found for `to` (with its path cells).
  void store(const TraversabilityGrid& grid, int from, int to, double cost, std::vector<int> cells);
  /// Ends a planning cycle: drops entries unused for max_idle_cycles cycles.
  void endCycle();
  size_t size() const { return entries_.size(); }
  size_t hits() const { return hits_; }
  size_t misses() const { return misses_; }

 private:
  struct Entry {
    double cost;
    std::vector<int> cells;
    uint64_t decrease_version;
    uint64_t last_used_cycle;
  };
  static uint64_t key(int from, int to) {
    return (static_cast<uint64_t>(static_cast<uint32_t>(from)) << 32) | static_cast<uint32_t>(to);
  }
  std::unordered_map<uint64_t, Entry> entries_;
  uint64_t cycle_ = 0;
  int max_idle_cycles_;
  size_t hits_ = 0, misses_ = 0;
};

/// The cost matrix; with `cache`, exact pair costs come from it where the revalidation rule
/// holds and one early-stopping field runs only for the rest (results identical either way).
CostMatrix tourCostMatrix(const TraversabilityGrid& grid, const DistanceField& robot_field, const Vector2d& robot_W,
                          double robot_yaw_rad, const std::vector<Viewpoint>& nodes, const RobotModel& robot,
                          const TourCostOptions& options, PathCostCache* cache = nullptr);

}  // namespace pose::planning
