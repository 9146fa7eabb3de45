#pragma once
/// Body rotation convention of the paper and DESIGN.md §3: R(ψ, θ, φ) = Rz(ψ)·Ry(θ)·Rx(φ),
/// yaw ψ about world z, pitch θ about body y, roll φ about body x. With this convention
/// θ < 0 pitches the nose up.
#include <cmath>

#include "pose/core/types.hpp"

namespace pose {

/// Rotation matrix R(ψ, θ, φ) = Rz(yaw)·Ry(pitch)·Rx(roll); angles in radians.
inline Matrix3d rotationYawPitchRoll(double yaw_rad, double pitch_rad, double roll_rad) {
  return (Eigen::AngleAxisd(yaw_rad, Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_rad, Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_rad, Vector3d::UnitX()))
      .toRotationMatrix();
}

/// Wraps an angle to (−π, π].
inline double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * kPi);
  return a <= -kPi ? a + 2.0 * kPi : a;
}

/// Rigid transform with rotation R(ψ, θ, φ) and translation t.
inline Isometry3d isometryFromYawPitchRoll(const Vector3d& t, double yaw_rad, double pitch_rad,
                                           double roll_rad) {
  Isometry3d T = Isometry3d::Identity();
  T.linear() = rotationYawPitchRoll(yaw_rad, pitch_rad, roll_rad);
  T.translation() = t;
  return T;
}

}  // namespace pose
