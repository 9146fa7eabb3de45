#include "pose/planning/arrival_posture.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"
#include "pose/robot/body_state.hpp"

namespace pose::planning {

double postureExecutionTime(double delta_yaw_rad, double pitch_rad, double roll_rad, const RobotModel& robot) {
  const double tilt_s = robot::tiltTimeS(pitch_rad, roll_rad, robot.pitch_rate_radps, robot.roll_rate_radps);
  return std::abs(delta_yaw_rad) / robot.turn_rate_radps + 2.0 * tilt_s;
}

TolerantChoice tolerantAimAlignedChoice(const PostureGains& g, const PostureGridOptions& grid, double yaw_vp,
                                        double yaw_arrival, double epsilon, double yaw_step, const RobotModel& robot) {
  requireArgument(epsilon >= 0.0 && epsilon < 1.0, "tolerantAimAlignedChoice", "epsilon", epsilon,
                  "must lie in [0, 1)");
  requireArgument(g.adopt && g.best >= 0, "tolerantAimAlignedChoice", "gains.adopt", g.adopt ? 1.0 : 0.0,
                  "must hold (G* > G0)");
  const size_t n_roll = grid.rolls_rad.size();
  auto posture = [&](int k) {
    return std::pair{grid.pitches_rad[static_cast<size_t>(k) / n_roll], grid.rolls_rad[static_cast<size_t>(k) % n_roll]};
  };
  auto aimed = [&](int k) {
    TolerantChoice c;
    c.index = k;
    const auto [pitch, roll] = posture(k);
    c.aim = aimAlignedPosture(yaw_vp, pitch, roll, yaw_arrival, yaw_step, robot.pitch_max_rad, robot.roll_max_rad);
    c.time_s = postureExecutionTime(c.aim.delta_yaw_rad, c.aim.pitch_rad, c.aim.roll_rad, robot);
    return c;
  };
  if (epsilon == 0.0) return aimed(g.best);  // the paper: argmax, then eqs. (5)–(8)
  const double best = static_cast<double>(g.gains[static_cast<size_t>(g.best)]);
  std::optional<TolerantChoice> chosen;
  size_t chosen_gain = 0;
  for (int k = 0; k < static_cast<int>(g.gains.size()); ++k) {
    const size_t gain = g.gains[static_cast<size_t>(k)];
    if (static_cast<double>(gain) < (1.0 - epsilon) * best) continue;
    const auto [pitch, roll] = posture(k);
    if (pitch == 0.0 && roll == 0.0) {  // level: nothing to execute
      TolerantChoice level;
      level.index = k;
      level.level = true;
      return level;
    }
    const TolerantChoice c = aimed(k);
    if (!chosen || c.time_s < chosen->time_s || (c.time_s == chosen->time_s && gain > chosen_gain)) {
      chosen = c;
      chosen_gain = gain;
    }
  }
  return *chosen;  // the argmax itself is always admissible
}

ArrivalPosture chooseArrivalPosture(const map::OccupancyMap& map, const semantic::ObjectModel* object,
                                    const Vector2d& position_W, double arrival_yaw_rad, double viewpoint_yaw_rad,
                                    const PlannerConfig& config, const RobotModel& robot) {
  if (config.posture_mode == PostureMode::kLevel || object == nullptr) {
    ArrivalPosture a;
    a.yaw_rad = viewpoint_yaw_rad;
    return a;
  }
  const PostureQuery q{Vector3d(position_W.x(), position_W.y(), robot.lidar_height_m), viewpoint_yaw_rad,
                       object->box()};
  return arrivalPosture(evaluatePostureGrid(map, {&q, 1}, config.posture)[0], arrival_yaw_rad, viewpoint_yaw_rad,
                        config, robot);
}

ArrivalPosture arrivalPosture(const PostureGains& gains, double arrival_yaw_rad, double viewpoint_yaw_rad,
                              const PlannerConfig& config, const RobotModel& robot) {
  ArrivalPosture a;
  a.yaw_rad = viewpoint_yaw_rad;
  if (config.posture_mode == PostureMode::kLevel) return a;
  a.gains = gains;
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
    if (config.posture_gain_tolerance > 0.0) {
      const TolerantChoice c = tolerantAimAlignedChoice(a.gains, config.posture, viewpoint_yaw_rad, arrival_yaw_rad,
                                                        config.posture_gain_tolerance, config.yaw_step_rad, robot);
      if (c.level) {  // within tolerance of the best: a level capture, no turn
        a.tilted = false;
        a.yaw_rad = arrival_yaw_rad;
        a.how = "level within the gain tolerance";
        return a;
      }
      a.aim = c.aim;
    } else {
      a.aim = aimAlignedPosture(viewpoint_yaw_rad, a.gains.pitch_rad, a.gains.roll_rad, arrival_yaw_rad,
                                config.yaw_step_rad, robot.pitch_max_rad, robot.roll_max_rad);
    }
    a.yaw_rad = a.aim.yaw_rad;
    a.pitch_rad = a.aim.pitch_rad;
    a.roll_rad = a.aim.roll_rad;
    a.how = "aim-aligned, turn " + std::to_string(static_cast<int>(std::lround(a.aim.delta_yaw_rad * kRadToDeg))) +
            " deg" + (a.aim.fallback ? " (target-facing fallback)" : "");
  }
  return a;
}

}  // namespace pose::planning
