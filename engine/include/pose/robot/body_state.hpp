#pragma once
/// The robot's planar base pose and body posture — the state every robot (the simulated
/// Spot, a real one behind the planning server) reports and every planner reads.
#include <algorithm>
#include <cmath>

namespace pose::robot {

/// Base pose (x, y, ψ) in the world frame and body posture (θ, φ). Radians; θ < 0 pitches
/// the nose up (DESIGN.md §3). The body-to-world transform R(ψ, θ, φ) = Rz·Ry·Rx needs the
/// robot's body height and sensor mounts, which the robot's own model knows
/// (sim::bodyPose for the simulated Spot).
struct BodyState {
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0, pitch_rad = 0.0, roll_rad = 0.0;
};

/// Seconds to change the body's posture by (Δθ, Δφ): both axes move at once, so the slower
/// one decides. An axis whose rate is <= 0 is not modelled and costs nothing. The executor
/// (sim::Spot), the planner's posture cost and the geometric VLM provider all time it so.
inline double tiltTimeS(double dpitch_rad, double droll_rad, double pitch_rate_radps, double roll_rate_radps) {
  const double pitch_s = pitch_rate_radps > 0 ? std::abs(dpitch_rad) / pitch_rate_radps : 0.0;
  const double roll_s = roll_rate_radps > 0 ? std::abs(droll_rad) / roll_rate_radps : 0.0;
  return std::max(pitch_s, roll_s);
}

}  // namespace pose::robot
