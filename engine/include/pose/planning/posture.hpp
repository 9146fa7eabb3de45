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
  /// Also return the reach set of each query's adopted posture (PostureGains::reach_keys):
  /// what the coverage-driven verdicts (vlm::GeometricProvider) weigh. Off for the RPC.
  bool reach_sets = false;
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
  /// With PostureGridOptions::reach_sets: the unknown voxels of the inflated box that the
  /// adopted posture (θ*, φ* if adopted, else level) reaches, as map::packVoxelKey codes,
  /// ascending; reach_keys.size() is that posture's G. Empty otherwise.
  std::vector<uint64_t> reach_keys;
};

/// Evaluates the whole Θ × Φ grid for each query (the EvaluatePostureGrid RPC's kernel).
/// Queries with the same object box form a group sharing one box grid. Memory is bounded by
/// the sensors' reach, not by the box: only the part of the inflated box within range_m
/// (+ one voxel) of one of the group's sensors is indexed (postureBoxGroups). Throws
/// InvalidArgument for an empty grid, a non-positive step or range, a half FOV outside
/// (0, π/2], an empty or non-finite box, a sensor beyond the map's key range, or more than
/// 2^31 box voxels within a group's reach.
std::vector<PostureGains> evaluatePostureGrid(const map::OccupancyMap& map, std::span<const PostureQuery> queries,
                                              const PostureGridOptions& options);

/// One group of evaluatePostureGrid: the queries with the same object box (indices, in
/// order) and the voxels of the box grid they share (the inflated box within the bounding
/// box of the parts within each sensor's reach; 4 bytes of masks each while evaluated).
struct PostureBoxGroup {
  std::vector<size_t> queries;
  double voxels = 0.0;  ///< may exceed what the kernel accepts (a double: no overflow)
};

/// The groups evaluatePostureGrid forms, before any work (the planning server's memory
/// limit). Throws like evaluatePostureGrid for bad options, an empty or non-finite box, or
/// a sensor beyond the map's key range; never for the voxel count.
std::vector<PostureBoxGroup> postureBoxGroups(const map::OccupancyMap& map, std::span<const PostureQuery> queries,
                                              const PostureGridOptions& options);

/// The directions evaluatePostureGrid considers for one query (the lattice window towards
/// its inflated box, before each is clipped against it): at least the rays it casts, known
/// before any work (the planning server's work budget). Throws like evaluatePostureGrid
/// for bad options.
size_t postureDirectionsBound(const PostureQuery& query, const PostureGridOptions& options);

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
