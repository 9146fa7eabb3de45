#include "pose/planning/tour_costs.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace pose::planning {

CostMatrix tourCostMatrix(const TraversabilityGrid& grid, const DistanceField& robot_field, const Vector2d& robot_W,
                          double robot_yaw, const std::vector<Viewpoint>& nodes, const RobotModel& robot,
                          const TourCostOptions& options) {
  const int n = static_cast<int>(nodes.size()) + 1;
  std::vector<int> cells;
  for (const Viewpoint& v : nodes) cells.push_back(v.cell);
  std::vector<double> costs(static_cast<size_t>(n) * n, 0.0);
  for (int j = 1; j < n; ++j) {
    costs[static_cast<size_t>(j)] =
        travelTime(robot_W, true, robot_yaw, nodes[static_cast<size_t>(j - 1)], robot_field.cost(cells[j - 1]), robot);
  }
  for (int i = 1; i < n; ++i) {
    const Viewpoint& a = nodes[static_cast<size_t>(i - 1)];
    // Straight, clear legs cost their length. Of the targets out of sight, the
    // exact_neighbours nearest get an early-stopping Dijkstra field; the others (far apart,
    // rarely adjacent in a good tour) the estimate max(|ab|, |L(robot,b) - L(robot,a)|)
    // times detour_factor, from the triangle inequality on the robot's field.
    std::vector<double> path(static_cast<size_t>(n), kUnreachable);
    std::vector<std::pair<double, int>> hidden;
    for (int j = 1; j < n; ++j) {
      if (i == j) continue;
      const Viewpoint& b = nodes[static_cast<size_t>(j - 1)];
      const double d = (b.position_W - a.position_W).norm();
      if (grid.segmentClear(a.position_W, b.position_W)) {
        path[static_cast<size_t>(j)] = d;
      } else {
        hidden.emplace_back(d, j);
      }
    }
    std::sort(hidden.begin(), hidden.end());
    const size_t exact = std::min(hidden.size(), static_cast<size_t>(options.exact_neighbours));
    if (exact > 0) {
      std::vector<int> targets;
      for (size_t k = 0; k < exact; ++k) targets.push_back(cells[static_cast<size_t>(hidden[k].second - 1)]);
      const DistanceField fi(grid, a.cell, targets);
      for (size_t k = 0; k < exact; ++k) {
        const int j = hidden[k].second;
        path[static_cast<size_t>(j)] = fi.cost(cells[static_cast<size_t>(j - 1)]);
      }
    }
    for (size_t k = exact; k < hidden.size(); ++k) {
      const int j = hidden[k].second;
      const double dr = std::abs(robot_field.cost(cells[static_cast<size_t>(j - 1)]) - robot_field.cost(a.cell));
      path[static_cast<size_t>(j)] = options.detour_factor * std::max(hidden[k].first, dr);
    }
    for (int j = 1; j < n; ++j) {
      if (i == j) continue;
      costs[static_cast<size_t>(i) * n + j] =
          travelTime(a.position_W, a.hasYaw(), a.yaw_rad, nodes[static_cast<size_t>(j - 1)], path[static_cast<size_t>(j)], robot);
    }
  }
  return CostMatrix(n, std::move(costs));
}

}  // namespace pose::planning
