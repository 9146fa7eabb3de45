#pragma once
/// The observable part of the targets' surfaces, S_o* \ S_o,res (POSE Sec. III): what some
/// reachable, collision-free configuration within the posture limits can observe, judged the
/// way the coverage tracker counts (DESIGN.md §6).
///
/// An oracle stands at every base position of a grid that Spot's footprint fits (at one of
/// four headings) and that connects to the start; its LiDAR sits at the level mount height and
/// may look along any direction whose elevation is within the beam band widened by the largest
/// body tilt the posture limits allow (band + acos(cos θ_max · cos φ_max): the base can turn
/// any tilt towards the target). A voxel v of S_o* is observable when a ray from such an
/// origin, within `range_m`, first hits an object of v's target class in a voxel that
/// confirms v (v itself or its neighbour along one of v's face normals, as the tracker
/// counts), aiming at the exterior surface samples of that class — or when a return of such
/// a ray may land in one of them: within `noise_margin_m` along the ray (points carry the
/// LiDAR's range noise into the object models), from any direction, so every voxel within
/// that margin (plus the aim spacing) of a point in sight counts as reachable.
/// Approximations, all towards observing more (an upper bound): continuous directions instead
/// of beams, no camera visibility or mask test, the mount height of the level body.
#include <cstdint>
#include <vector>

#include "pose/core/types.hpp"
#include "pose/sim/sim_world.hpp"
#include "pose/sim/spot.hpp"

namespace pose::sim {

struct TargetTruth;

struct ObservabilityOptions {
  double resolution_m = 0.1;
  /// Reach of a return that can count: ρ_max for map-based C_o; with object models also at
  /// most d_max from the camera, i.e. d_max plus the camera–LiDAR offset from the LiDAR.
  double range_m = 8.0;
  double lidar_half_fov_rad = 22.5 * kDegToRad;  ///< the LiDAR's elevation half-band
  int max_samples_per_voxel = 8;                 ///< aim points per confirming voxel and class
  /// How far along its ray a return may land from the surface: 4 σ of the range noise
  /// (a Gaussian draw beyond that: 6 in 100 000).
  double noise_margin_m = 0.0;
  double aim_spacing_m = 0.1 / 3.0;  ///< spacing of the aim points (the surface samples')
};

/// A point on an exterior face of an object (outward normal), for aiming.
struct SurfaceSample {
  Vector3d p_W;
  Vector3d n_W;
  uint16_t class_id = 0;
};

/// Collision-free base positions on a grid of `spacing_m` over the floor, 4-connected to the
/// start; a cell is free when Spot's footprint fits at one of the headings 0°, 45°, 90°, 135°
/// (and so is the midpoint to a neighbour).
std::vector<Eigen::Vector2d> reachablePositions(const SimWorld& world, const SpotParams& spot, double spacing_m);

/// Fills targets[i].observable (parallel to targets[i].voxels) and observable_voxels; returns
/// the C_o max the same oracle gives without the noise margin.
double markObservable(const SimWorld& world, const SpotParams& spot, const std::vector<Eigen::Vector2d>& positions,
                    const std::vector<SurfaceSample>& samples, const ObservabilityOptions& options,
                    std::vector<TargetTruth>* targets);

}  // namespace pose::sim
