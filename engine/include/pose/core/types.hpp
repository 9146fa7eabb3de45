#pragma once
/// Math aliases used across the engine. Frames and units live in variable names
/// (`T_W_S`: sensor-to-world transform, `points_W`: points in the world frame, `range_m`).
#include <Eigen/Core>
#include <Eigen/Geometry>

/// For the few per-voxel-step functions whose inlining the compiler's size heuristics
/// would otherwise decline (measured: a call per DDA step costs ~25 % of scan insertion).
#if defined(__GNUC__)
#define POSE_ALWAYS_INLINE inline __attribute__((always_inline))
#define POSE_ALWAYS_INLINE_LAMBDA __attribute__((always_inline))
#else
#define POSE_ALWAYS_INLINE inline
#define POSE_ALWAYS_INLINE_LAMBDA
#endif

namespace pose {

using Vector3d = Eigen::Vector3d;
using Vector3f = Eigen::Vector3f;
using Vector4f = Eigen::Vector4f;
using Vector3i = Eigen::Vector3i;
using Matrix3d = Eigen::Matrix3d;
using Isometry3d = Eigen::Isometry3d;
using AlignedBox3d = Eigen::AlignedBox3d;
using AlignedBox3f = Eigen::AlignedBox3f;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

}  // namespace pose
