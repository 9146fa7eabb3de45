#include "pose/planning/tour_costs.hpp"

#include <algorithm>
#include <optional>
#include <cmath>
#include <utility>

#include "pose/planning/path_search.hpp"

namespace pose::planning {

std::optional<double> PathCostCache::lookup(const TraversabilityGrid& grid, int from, int to) {
  const auto it = entries_.find(key(from, to));
  if (it == entries_.end() || it->second.decrease_version != grid.costDecreaseVersion()) {
    ++misses_;
    return std::nullopt;
  }
  Entry& e = it->second;
  if (e.cost != kUnreachable && pathCost(grid, e.cells) != e.cost) {
    ++misses_;
    return std::nullopt;
  }
  e.last_used_cycle = cycle_;
  ++hits_;
  return e.cost;
}

void PathCostCache::store(const TraversabilityGrid& grid, int from, int to, double cost, std::vector<int> cells) {
  entries_[key(from, to)] = Entry{cost, std::move(cells), grid.costDecreaseVersion(), cycle_};
}

void PathCostCache::endCycle() {
  ++cycle_;
  for (auto it = entries_.begin(); it != entries_.end();) {
    if (cycle_ - it->second.last_used_cycle > static_cast<uint64_t>(max_idle_cycles_)) {
      it = entries_.erase(it);
    } else {
      ++it;
    }
  }
}

CostMatrix tourCostMatrix(const TraversabilityGrid& grid, const DistanceField& robot_field, const Vector2d& robot_W,
                          double robot_yaw, const std::vector<Viewpoint>& nodes, const RobotModel& robot,
                          const TourCostOptions& options, PathCostCache* cache) {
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
    std::vector<int> targets;  // exact pairs the cache cannot answer
    for (size_t k = 0; k < exact; ++k) {
      const int j = hidden[k].second;
      const int target = cells[static_cast<size_t>(j - 1)];
      const std::optional<double> cached = cache ? cache->lookup(grid, a.cell, target) : std::nullopt;
      if (cached) {
        path[static_cast<size_t>(j)] = *cached;
      } else {
        targets.push_back(target);
      }
    }
    if (!targets.empty()) {
      const DistanceField fi(grid, a.cell, targets);
      for (size_t k = 0; k < exact; ++k) {
        const int j = hidden[k].second;
        const int target = cells[static_cast<size_t>(j - 1)];
        if (std::find(targets.begin(), targets.end(), target) == targets.end()) continue;
        path[static_cast<size_t>(j)] = fi.cost(target);
        if (cache) cache->store(grid, a.cell, target, fi.cost(target), fi.cellsTo(target));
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
