#pragma once
/// The robot's planar base pose and body posture — the state every robot (the simulated
/// Spot, a real one behind the planning server) reports and every planner reads.
namespace pose::robot {

/// Base pose (x, y, ψ) in the world frame and body posture (θ, φ). Radians; θ < 0 pitches
/// the nose up (DESIGN.md §3). The body-to-world transform R(ψ, θ, φ) = Rz·Ry·Rx needs the
/// robot's body height and sensor mounts, which the robot's own model knows
/// (sim::bodyPose for the simulated Spot).
struct BodyState {
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0, pitch_rad = 0.0, roll_rad = 0.0;
};

}  // namespace pose::robot
