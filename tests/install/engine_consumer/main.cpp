// Uses the installed engine: a map, a scan inserted into it, a ray cast, and the shipped
// parameter profile (embedded in the library).
#include <cstdio>
#include <vector>

#include "pose/map/occupancy_map.hpp"
#include "pose/methods/profile.hpp"
#include "pose/raycast/ray_queries.hpp"
#include "pose/raycast/scan_inserter.hpp"

int main() {
  pose::map::OccupancyMap map;
  pose::raycast::ScanInserter inserter;
  std::vector<pose::Vector3f> wall;
  for (int i = -10; i <= 10; ++i) wall.emplace_back(3.0f, 0.1f * static_cast<float>(i), 0.5f);
  inserter.insert(pose::Vector3d(0, 0, 0.5), wall, &map);
  const pose::raycast::RayCastResult hit = pose::raycast::castRay(map, pose::Vector3d(0, 0, 0.5), pose::Vector3d(1, 0, 0), 8.0);
  const pose::methods::Profile profile = pose::methods::builtinProfile("real");
  std::printf("engine consumer: %zu occupied voxels, hit at %.2f m, real profile rho_max %.1f m\n",
              map.countAll().occupied, hit.distance_m, profile.mission.ray_range_m);
  return map.countAll().occupied > 0 && hit.outcome == pose::raycast::RayCastResult::Outcome::kOccupied ? 0 : 1;
}
