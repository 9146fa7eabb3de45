#pragma once
/// The open-TSP cost matrix of one planning cycle (DESIGN.md §5): node 0 is the robot,
/// nodes 1..n the viewpoints; cost = path cost / u + turning / ω (travelTime). Paths:
/// the robot's Dijkstra field for row 0; straight clear legs cost their length; of the
/// viewpoints out of each other's sight, the `exact_neighbours` nearest get an
/// early-stopping Dijkstra field, the rest the triangle-inequality estimate
/// max(|ab|, |L(robot, b) − L(robot, a)|) × detour_factor (far apart, rarely adjacent in a
/// good tour).
#include <vector>

#include "pose/planning/exploration_planner.hpp"
#include "pose/planning/tsp/cost_matrix.hpp"

namespace pose::planning {

struct TourCostOptions {
  int exact_neighbours = 6;
  double detour_factor = 1.2;
};

CostMatrix tourCostMatrix(const TraversabilityGrid& grid, const DistanceField& robot_field, const Vector2d& robot_W,
                          double robot_yaw_rad, const std::vector<Viewpoint>& nodes, const RobotModel& robot,
                          const TourCostOptions& options);

}  // namespace pose::planning
