#pragma once
/// Pose-aware semantic viewpoints (POSE Sec. IV-B (c), eq. 4) and aim-aligned posture
/// execution (Sec. IV-D, eqs. 5–8).
///
/// Posture gain G(v, θ, φ): the number of unique unknown voxels inside the object box
/// inflated by δ_b that the tilted LiDAR band (360° about the tilted body z axis, ±half_fov
/// elevation) reaches from the sensor, up to ρ_max, stopping at occupied voxels.
///
/// Fast grid evaluation: the rays from one sensor position do not depend on the posture.
/// Directions come from one fixed world lattice (azimuth × elevation steps of the LiDAR's
/// angular resolution); each direction that can enter the inflated box is cast once and
/// remembers the box voxels it reaches; a posture selects the directions inside its band,
/// |asin(d · n(θ, φ))| <= half_fov with n = R(ψ, θ, φ) e_z, and counts the union of their
/// voxels. The sensor position is the level one for every posture (the paper's footnote:
/// the mount offset moves it by a fraction of 0.2 m, negligible at 3–5 m standoffs).
#include <cstddef>
#include <span>
#include <vector>

#include "pose/map/occupancy_map.hpp"

namespace pose::planning {

struct PostureGridOptions {
  std::vector<double> pitches_rad = {-30 * kDegToRad, -15 * kDegToRad, 0.0, 15 * kDegToRad, 30 * kDegToRad};  ///< Θ
  std::vector<double> rolls_rad = {-20 * kDegToRad, 0.0, 20 * kDegToRad};  ///< Φ
  double half_fov_rad = 22.5 * kDegToRad;
  /// Ray lattice: the OS-1-64's resolution (1024 columns, 64 channels over 45°). The
  /// mapping LiDAR's 32 × 512 misses ~13 % of the voxels a dense bundle reaches at 4–6 m.
  double azimuth_step_rad = 2.0 * kPi / 1024.0;
  double elevation_step_rad = 45.0 * kDegToRad / 63.0;
  double range_m = 8.0;                           ///< ρ_max
  double box_inflation_m = 0.5;                   ///< δ_b (0: sedem-5dof's uninflated box)
};

/// One candidate: sensor position when level, base yaw, and the object's box.
struct PostureQuery {
  Vector3d sensor_W = Vector3d::Zero();
  double yaw_rad = 0.0;
  AlignedBox3d object_box_W;
};

struct PostureGains {
  /// G for every posture, index ip · |Φ| + ir (pitch-major).
  std::vector<size_t> gains;
  size_t level_gain = 0;   ///< G0 = G(v, 0, 0) (0 if the level posture is not in the grid)
  int best = -1;           ///< argmax index (first maximum in grid order)
  bool adopt = false;      ///< eq. (4): G(θ*, φ*) > G0
  double pitch_rad = 0.0, roll_rad = 0.0;  ///< the adopted posture (level if not adopted)
  size_t rays_cast = 0;    ///< directions cast (each once)
};

/// Evaluates the whole Θ × Φ grid for each query (the EvaluatePostureGrid RPC's kernel).
/// Throws InvalidArgument for an empty grid, a non-positive step or range, or an empty box.
std::vector<PostureGains> evaluatePostureGrid(const map::OccupancyMap& map, std::span<const PostureQuery> queries,
                                              const PostureGridOptions& options);

/// The shared-ray kernel as it was before the two-level walk: each direction walked voxel by
/// voxel through the map, per-posture unions by stamps. Same result; the benchmark's
/// before/after peer.
PostureGains evaluatePostureGridVoxelWalk(const map::OccupancyMap& map, const PostureQuery& query,
                                          const PostureGridOptions& options);

/// Reference: casts every posture's directions separately (same lattice, same band test),
/// no sharing. For tests and the speed-up benchmark.
PostureGains evaluatePostureGridReference(const map::OccupancyMap& map, const PostureQuery& query,
                                          const PostureGridOptions& options);

/// The executed posture of aim-aligned execution.
struct AimAlignedPosture {
  double yaw_rad = 0.0;        ///< ψ* = ψ0 + Δψ*
  double pitch_rad = 0.0;      ///< θ(ψ*)
  double roll_rad = 0.0;       ///< φ(ψ*)
  double delta_yaw_rad = 0.0;  ///< Δψ*
  bool fallback = false;       ///< no multiple of δψ worked: the target-facing turn β0 (θ*, φ*)
};

/// Eqs. (5)–(8): n* = R(ψ_vp, θ*, φ*) e_z; for heading ψ, m = Rz(−ψ) n*, φ(ψ) = −asin m_y,
/// θ(ψ) = atan2(m_x, m_z); candidates {k δψ : |k δψ| <= |β0|} ∪ {β0}, β0 = wrap(ψ_vp − ψ0),
/// tried in increasing |Δψ| from 0 (at equal |Δψ| the one turning towards β0 first); the
/// first within |θ| <= θ_max, |φ| <= φ_max wins; β0 itself always does (it reproduces θ*, φ*).
/// Throws InvalidArgument when θ*, φ* exceed the limits or δψ <= 0.
AimAlignedPosture aimAlignedPosture(double yaw_vp_rad, double pitch_rad, double roll_rad, double yaw_arrival_rad,
                                    double yaw_step_rad, double pitch_max_rad, double roll_max_rad);

/// θ(ψ), φ(ψ) of eq. (6) for band axis n (world frame) at heading ψ.
void postureForHeading(const Vector3d& band_axis_W, double yaw_rad, double* pitch_rad, double* roll_rad);

}  // namespace pose::planning
