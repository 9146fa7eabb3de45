#pragma once
/// Files a mission run writes (DESIGN.md §6): metrics.json (keys are a contract),
/// timeseries.csv, topdown.png (the paper's trajectory-figure style) and the map as PLY.
#include <filesystem>
#include <string>
#include <vector>

#include "pose/sim/mission.hpp"

namespace pose::sim {

/// Summary of per-cycle wall-clock times (metrics.json compute.planner; p95 nearest-rank).
struct CycleTimeStats {
  size_t cycles = 0;
  double mean_ms = 0.0, p95_ms = 0.0, max_ms = 0.0;
};
CycleTimeStats cycleTimeStats(std::vector<double> ms);

/// metrics.json: scene, method, seed, finished, t_eff_s, l_eff_m, n_post, c_o, c_s,
/// c_o_max (the scene's bound), c_o_observable (C_o over S_o* \ S_o,res at t_eff), tokens_k,
/// auc_o_own, compute{...}, timeseries[{t, c_o, c_s, dist_m, n_post}] (the paper's run, to
/// where the rule stopped it), plus end_reason, per-target coverage and bounds,
/// ground_truth{...} (how S_o* and the bound came out; observed_outside_bound > 0 would mean
/// the bound is wrong) and completion{reached, end_reason, t_s, l_m, n_post, c_o, c_s,
/// c_o_observable, targets, timeseries_after_cutoff} (the planner's own end). `compute` holds
/// the only wall-clock figures.
std::string metricsJson(const MissionResult& r, const GroundTruth& truth);
/// Top-down view: free floor light, occupied (0.1–2.5 m) dark, unknown grey; targets as
/// black squares, the driven track in blue, executed postures as red stars. `px_per_m` scale.
void writeTopDownPng(const MissionResult& r, const SimWorld& world, const std::filesystem::path& path,
                     double px_per_m = 10.0);
/// The scene's object footprints (axis-aligned, world frame), the driven path (x, y of the
/// track, MissionResult::track) and the executed postures, for trajectory figures
/// (trajectory.json).
std::string trajectoryJson(const MissionResult& r, const SimWorld& world);

/// Writes timeseries.csv (the whole mission, both ends), topdown.png, trajectory.json,
/// view3d_data.js (the 3D view's data, sim/view3d_data.hpp), events.log, with semantic mapping
/// objects.json, with `clouds` also occupied_voxels.ply and objects.{ply,pcd} (tens of MB in
/// the large scenes), and metrics.json last — a folder with metrics.json is complete.
void writeMissionOutputs(const MissionResult& r, const SimWorld& world, const GroundTruth& truth,
                         const std::filesystem::path& dir, bool clouds = true);

}  // namespace pose::sim
