#pragma once
/// The robot as the planner sees it: speed, turn and body rates, footprint, sensor mounts.
#include "pose/core/types.hpp"

namespace pose::planning {

/// What the planner needs to know about the robot (filled from the robot's profile).
struct RobotModel {
  double speed_mps = 1.2;        ///< u
  double turn_rate_radps = 0.6;  ///< ω
  double footprint_length_m = 1.1, footprint_width_m = 0.5;
  double lidar_height_m = 0.70;
  double camera_height_m = 0.80;
  double camera_forward_m = 0.15;
  double pitch_max_rad = 30.0 * kDegToRad;  ///< θ_max
  double roll_max_rad = 20.0 * kDegToRad;   ///< φ_max
  double pitch_rate_radps = 30.0 * kDegToRad;  ///< body posture change rates
  double roll_rate_radps = 30.0 * kDegToRad;
  double posture_hold_s = 1.0;              ///< dwell per posture observation
};

}  // namespace pose::planning
