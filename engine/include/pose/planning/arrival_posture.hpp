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

/// Time to execute a posture observation from the arrival heading, hold aside (the same
/// for every posture): the turn |Δψ|/ω and the tilt there and back, 2·max(|θ|/θ̇, |φ|/φ̇).
double postureExecutionTime(double delta_yaw_rad, double pitch_rad, double roll_rad, const RobotModel& robot);

/// The gain-tolerant aim-aligned choice (beyond the paper): among the grid postures whose
/// gain is within ε of the best, G ≥ (1 − ε)·G*, the one — with its heading from eqs.
/// (5)–(8) — that is quickest to execute from the arrival heading (ties: the higher gain,
/// then grid order). The level posture, when it is in the grid and within tolerance, costs
/// nothing: no tilt and no turn. ε = 0 is the paper's rule exactly: eq. (4)'s argmax (the
/// first maximum) executed per eqs. (5)–(8).
struct TolerantChoice {
  int index = -1;          ///< grid index (ip · |Φ| + ir) of the chosen posture
  bool level = false;      ///< the level posture won: a level capture where the robot stands
  AimAlignedPosture aim;   ///< heading and executed posture (tilted choices)
  double time_s = 0.0;     ///< postureExecutionTime of the choice
};
/// Requires gains.adopt (G* > G0). Throws InvalidArgument for ε outside [0, 1).
TolerantChoice tolerantAimAlignedChoice(const PostureGains& gains, const PostureGridOptions& grid,
                                        double viewpoint_yaw_rad, double arrival_yaw_rad, double epsilon,
                                        double yaw_step_rad, const RobotModel& robot);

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
///    at the aim-aligned heading and posture (kAimAligned; with
///    config.posture_gain_tolerance > 0 the tolerant choice above); not adopted (or the
///    tolerant choice is level): a level capture, facing the viewpoint (kFacing) or with no
///    turn at all (kAimAligned — a level band is the same at every heading).
ArrivalPosture chooseArrivalPosture(const map::OccupancyMap& map, const semantic::ObjectModel* object,
                                    const Vector2d& position_W, double arrival_yaw_rad, double viewpoint_yaw_rad,
                                    const PlannerConfig& config, const RobotModel& robot);

/// The same decision from eq. (4)'s grid already at hand: the posture a candidate carries
/// from sampling (ExplorationPlanner::postureGains). chooseArrivalPosture is this after
/// evaluating the grid at the robot's position.
ArrivalPosture arrivalPosture(const PostureGains& gains, double arrival_yaw_rad, double viewpoint_yaw_rad,
                              const PlannerConfig& config, const RobotModel& robot);

}  // namespace pose::planning
