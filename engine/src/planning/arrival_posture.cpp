#include "pose/planning/arrival_posture.hpp"

#include <cmath>

namespace pose::planning {

ArrivalPosture chooseArrivalPosture(const map::OccupancyMap& map, const semantic::ObjectModel* object,
                                    const Vector2d& position_W, double arrival_yaw_rad, double viewpoint_yaw_rad,
                                    const PlannerConfig& config, const RobotModel& robot) {
  ArrivalPosture a;
  a.yaw_rad = viewpoint_yaw_rad;
  if (config.posture_mode == PostureMode::kLevel || object == nullptr) return a;
  const PostureQuery q{Vector3d(position_W.x(), position_W.y(), robot.lidar_height_m), viewpoint_yaw_rad,
                       object->box()};
  a.gains = evaluatePostureGrid(map, {&q, 1}, config.posture)[0];
  a.evaluated = true;
  if (!a.gains.adopt) {
    if (config.posture_mode == PostureMode::kAimAligned) a.yaw_rad = arrival_yaw_rad;
    return a;
  }
  a.tilted = true;
  a.pitch_rad = a.gains.pitch_rad;
  a.roll_rad = a.gains.roll_rad;
  a.how = "facing the object";
  if (config.posture_mode == PostureMode::kAimAligned) {
    a.aim = aimAlignedPosture(viewpoint_yaw_rad, a.gains.pitch_rad, a.gains.roll_rad, arrival_yaw_rad,
                              config.yaw_step_rad, robot.pitch_max_rad, robot.roll_max_rad);
    a.yaw_rad = a.aim.yaw_rad;
    a.pitch_rad = a.aim.pitch_rad;
    a.roll_rad = a.aim.roll_rad;
    a.how = "aim-aligned, turn " + std::to_string(static_cast<int>(std::lround(a.aim.delta_yaw_rad * kRadToDeg))) +
            " deg" + (a.aim.fallback ? " (target-facing fallback)" : "");
  }
  return a;
}

}  // namespace pose::planning
