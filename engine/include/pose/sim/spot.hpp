#pragma once
/// Kinematic Spot (POSE Sec. V): planar base (x, y, ψ) plus body pitch θ and roll φ, moving
/// at constant speed u and turn rate ω from the parameter profile. Motion is a sequence of
/// segments whose durations are exact: a straight leg of length L takes L/u, an in-place
/// turn of angle α takes |α|/ω, a posture change takes the slower of |Δθ|/θ̇ and |Δφ|/φ̇.
#include <string>
#include <vector>

#include "pose/core/rotation.hpp"
#include "pose/robot/body_state.hpp"
#include "pose/core/types.hpp"
#include "pose/raycast/mesh_scene.hpp"

namespace pose::sim {

/// Robot parameters. Paper values: u, ω (Table "Summary of Key Parameters"), θ_max = 30°,
/// φ_max = 20°. Ours (not in the paper): posture rates, hold time, body height and mounts,
/// chosen from Spot's published dimensions (body 1.1 × 0.5 m, standing height 0.52 m).
/// The defaults are the `sim` profile's; a mission's come from its parameter profile
/// (methods::Profile::spot, engine/profiles/*.yaml).
struct SpotParams {
  double speed_mps = 1.2;
  double turn_rate_radps = 0.6;
  double pitch_max_rad = 30.0 * kDegToRad;
  double roll_max_rad = 20.0 * kDegToRad;
  double pitch_rate_radps = 30.0 * kDegToRad;  ///< body posture change rate
  double roll_rate_radps = 30.0 * kDegToRad;
  double posture_hold_s = 1.0;                 ///< dwell per posture observation
  double body_height_m = 0.52;                 ///< body centre above the floor
  Vector3d lidar_offset_B = Vector3d(0.0, 0.0, 0.18);   ///< LiDAR on top: 0.70 m when level
  Vector3d camera_offset_B = Vector3d(0.15, 0.0, 0.28);  ///< omni camera mast
  double footprint_length_m = 1.1;
  double footprint_width_m = 0.5;

  /// Throws InvalidArgument naming the first non-positive rate or limit.
  void validate() const;
};

/// Body-to-world transform of Spot in state s: translation (x, y, body height), rotation
/// R(ψ, θ, φ); the LiDAR and camera poses add their mounts.
Isometry3d bodyPose(const robot::BodyState& s, const SpotParams& p);
Isometry3d lidarPose(const robot::BodyState& s, const SpotParams& p);
Isometry3d cameraPose(const robot::BodyState& s, const SpotParams& p);

/// One motion segment; the state changes linearly from `from` to `to` over `duration_s`
/// (yaw along the shorter way round).
struct MotionSegment {
  enum class Kind { kTurn, kDrive, kPosture, kHold };
  Kind kind = Kind::kHold;
  robot::BodyState from, to;
  double duration_s = 0.0;
  robot::BodyState at(double t_s) const;  ///< state t_s into the segment (clamped)
  double distance_m() const { return std::hypot(to.x_m - from.x_m, to.y_m - from.y_m); }
};

using pose::wrapAngle;  // core/rotation.hpp

class SpotKinematics {
 public:
  explicit SpotKinematics(const SpotParams& params);
  const SpotParams& params() const { return params_; }

  /// Turn in place to face (x, y), then drive there; with `reverse`, turn to face away and
  /// walk backwards. Nothing for a zero-length leg.
  std::vector<MotionSegment> driveTo(const robot::BodyState& from, double x_m, double y_m, bool reverse = false) const;
  /// Turn in place to yaw ψ.
  std::vector<MotionSegment> turnTo(const robot::BodyState& from, double yaw_rad) const;
  /// Posture observation: tilt to (θ, φ), hold, return level. Throws InvalidArgument if the
  /// posture exceeds θ_max / φ_max.
  std::vector<MotionSegment> observe(const robot::BodyState& from, double pitch_rad, double roll_rad,
                                     double hold_s) const;
  void checkPosture(double pitch_rad, double roll_rad) const;

 private:
  SpotParams params_;
};

/// True if Spot's footprint rectangle at (x, y, ψ) touches scene geometry: horizontal rays
/// along its four edges and two diagonals at three heights (0.1, 0.3, 0.6 m) hit something.
bool footprintCollides(const raycast::MeshScene& scene, const SpotParams& p, double x_m, double y_m,
                       double yaw_rad);

}  // namespace pose::sim
