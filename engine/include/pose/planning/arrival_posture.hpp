#pragma once
/// The observation a robot takes on arrival at a semantic viewpoint: the heading to turn
/// to and, for the pose-aware methods, the posture of eq. (4) executed per the method's
/// PostureMode (facing the object, or aim-aligned per eqs. (5)–(8)). The one place this
/// decision is made: the executor uses it in every mission, and the planning server's
/// ReportArrival answers with it for robots that run their own executor.
#include <string>

#include "pose/map/occupancy_map.hpp"
#include "pose/planning/exploration_planner.hpp"
#include "pose/semantic/object_model.hpp"

namespace pose::planning {

struct ArrivalPosture {
  double yaw_rad = 0.0;    ///< heading to turn to before observing
  bool tilted = false;     ///< false: a level capture
  double pitch_rad = 0.0, roll_rad = 0.0;
  bool evaluated = false;  ///< eq. (4) was evaluated (a posture-aware method, object known)
  PostureGains gains;      ///< eq. (4) over the grid, when evaluated
  AimAlignedPosture aim;   ///< kAimAligned and tilted: eqs. (5)–(8)
  /// For the event log: "facing the object" / "aim-aligned, turn 15 deg (...)".
  std::string how;
};

/// The observation at `position_W` (robot heading `arrival_yaw_rad`) for a semantic
/// viewpoint of `object` whose base yaw is `viewpoint_yaw_rad`:
///  - kLevel, or no object model: level capture facing the viewpoint's yaw;
///  - otherwise eq. (4) over the grid at the robot's position (sensor at the LiDAR height,
///    facing the viewpoint's yaw); adopted (G* > G0): tilt, facing the object (kFacing) or
///    at the aim-aligned heading and posture (kAimAligned); not adopted: a level capture,
///    facing the viewpoint (kFacing) or with no turn at all (kAimAligned — a level band is
///    the same at every heading).
ArrivalPosture chooseArrivalPosture(const map::OccupancyMap& map, const semantic::ObjectModel* object,
                                    const Vector2d& position_W, double arrival_yaw_rad, double viewpoint_yaw_rad,
                                    const PlannerConfig& config, const RobotModel& robot);

}  // namespace pose::planning
