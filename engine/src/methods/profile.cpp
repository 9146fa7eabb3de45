#include "pose/methods/profile.hpp"

#include <algorithm>

#include "pose/core/error.hpp"
#include "pose/sensors/omni_camera.hpp"

namespace pose::methods {
namespace {

Vector3d vector3(params::ParameterReader& p, const std::string& key) {
  const std::vector<double> v = p.numbers(key, -10, 10, 3);
  if (v.size() != 3) throw InvalidArgument("parameter '" + key + "' (" + p.set().origin(key) + ") must be [x, y, z]");
  return {v[0], v[1], v[2]};
}

sim::SpotParams spotParams(params::ParameterReader& p) {
  sim::SpotParams s;
  s.speed_mps = p.number("robot.speed_mps", 0.01, 10);
  s.turn_rate_radps = p.number("robot.turn_rate_radps", 0.01, 20);
  s.pitch_max_rad = p.radian("robot.pitch_max_deg", 0.1, 89);
  s.roll_max_rad = p.radian("robot.roll_max_deg", 0.1, 89);
  s.pitch_rate_radps = p.radian("robot.pitch_rate_dps", 0.1, 3600);
  s.roll_rate_radps = p.radian("robot.roll_rate_dps", 0.1, 3600);
  s.posture_hold_s = p.number("robot.posture_hold_s", 0, 600);
  s.body_height_m = p.number("robot.body_height_m", 0, 10);
  s.lidar_offset_B = vector3(p, "robot.lidar_mount_m");
  s.camera_offset_B = vector3(p, "robot.camera_mount_m");
  s.footprint_length_m = p.number("robot.footprint_length_m", 0.01, 10);
  s.footprint_width_m = p.number("robot.footprint_width_m", 0.01, 10);
  s.validate();
  return s;
}

vlm::SessionOptions sessionOptions(params::ParameterReader& p) {
  vlm::SessionOptions v;
  v.max_keep = p.integer("vlm.max_keep", 1, 64);
  v.consult_period_s = p.number("vlm.consult_period_s", 0.1, 86400);
  v.ttl_s = p.number("vlm.ttl_s", 0, 86400);
  v.heartbeat_period_s = p.number("vlm.heartbeat_period_s", 0.1, 86400);
  v.drift_tolerance_m = p.number("vlm.drift_tolerance_m", 0, 100);
  v.idle_periods = p.integer("vlm.idle_periods", 1, 10000);
  v.regrow_fraction = p.number("vlm.regrow_fraction", 0, 100);
  v.skip_unchanged = p.integer("vlm.skip_unchanged_consults", 0, 1) != 0;
  v.input_tolerance = p.number("vlm.input_tolerance", 0, 1);
  return v;
}

}  // namespace

Profile buildProfile(const params::ParameterSet& parameters) {
  params::ParameterReader p(parameters);
  Profile out;
  out.name = parameters.name();
  out.spot = spotParams(p);

  // Shared by several modules: read once, set everywhere.
  const double resolution_m = p.number("map.resolution_m", 0.05, 2);
  const double rho_max_m = p.number("map.ray_range_m", 0.5, 100);
  const double d_max_m = p.number("camera.detection_range_m", 0.1, 100);
  const double half_fov_rad = p.number("lidar.fov_deg", 1, 180) / 2.0 * kDegToRad;
  const int panorama_width = p.integer("camera.panorama_width_px", 0, sensors::kMaxImageSide);
  const int panorama_height = p.integer("camera.panorama_height_px", 0, sensors::kMaxImageSide);
  const int sectors = p.integer("semantic.sectors", 1, 64);
  const double box_inflation_m = p.number("semantic.box_inflation_m", 0, 10);
  out.detection_range_m = d_max_m;

  sim::MissionOptions& m = out.mission;
  m.time_limit_s = p.number("mission.time_limit_s", 1, sim::MissionOptions::kMaxTimeLimitS);
  m.scan_rate_hz = p.number("lidar.scan_rate_hz", 0.01, sim::MissionOptions::kMaxScanRateHz);
  m.sample_period_s = p.number("mission.sample_period_s", sim::MissionOptions::kMinSamplePeriodS, 3600);
  m.coverage_goal = p.number("mission.coverage_goal", 0.01, 1);
  m.plateau_window_s = p.number("mission.plateau_window_s", 0, 86400);
  m.plateau_growth = p.number("mission.plateau_growth", 0, 1);
  m.resolution_m = resolution_m;
  m.ray_range_m = rho_max_m;
  m.lidar.channels = p.integer("lidar.channels", 1, sensors::LidarOptions::kMaxChannels);
  m.lidar.columns = p.integer("lidar.columns", 1, sensors::LidarOptions::kMaxColumns);
  m.lidar.elevation_min_rad = -half_fov_rad;
  m.lidar.elevation_max_rad = half_fov_rad;
  m.lidar.range_noise_std_m = p.number("lidar.range_noise_std_m", 0, 1);
  m.start_jitter_m = p.number("mission.start_jitter_m", 0, 100);
  m.panorama_width = panorama_width;
  m.panorama_height = panorama_height;
  m.camera_period_s = p.number("camera.period_s", 0, 3600);
  m.fusion.detection_range_m = d_max_m;
  m.object_map.resolution_m = resolution_m;
  m.object_map.num_sectors = sectors;
  m.object_map.box_inflation_m = box_inflation_m;

  sim::GroundTruthOptions& g = out.ground_truth;
  g.resolution_m = resolution_m;
  g.ray_range_m = rho_max_m;
  g.sweep_spacing_m = p.number("ground_truth.sweep_spacing_m", 0.1, 100);
  g.sweep_lidar.channels = p.integer("ground_truth.sweep_channels", 1, sensors::LidarOptions::kMaxChannels);
  g.sweep_lidar.columns = p.integer("ground_truth.sweep_columns", 1, sensors::LidarOptions::kMaxColumns);
  g.sweep_lidar.elevation_min_rad = -half_fov_rad;
  g.sweep_lidar.elevation_max_rad = half_fov_rad;
  g.oracle_spacing_m = p.number("ground_truth.oracle_spacing_m", 0.05, 10);
  g.flood_cell_m = p.number("ground_truth.flood_cell_m", 0.025, 1);
  g.range_noise_std_m = m.lidar.range_noise_std_m;
  // Object-model C_o counts returns within d_max of the camera: at most d_max plus the
  // camera's offset from the LiDAR (DESIGN.md §6). Without semantic mapping: ρ_max.
  g.observe_range_m = std::min(rho_max_m, d_max_m + (out.spot.camera_offset_B - out.spot.lidar_offset_B).norm());

  mapping::FrameMapperOptions& f = out.mapping;
  f.resolution_m = resolution_m;
  f.ray_range_m = rho_max_m;
  f.panorama_width = panorama_width;
  f.panorama_height = panorama_height;
  f.fusion = m.fusion;
  f.object_map = m.object_map;

  planning::PlannerConfig& c = out.planner;
  c.semantic.num_sectors = sectors;
  c.semantic.standoffs_m = p.numbers("semantic.standoffs_m", 0.1, 50, 16);
  c.semantic.min_score_px2 = p.number("semantic.min_score_px2", 0, 1e9);
  c.semantic.panorama_width_px = panorama_width;
  c.semantic.ray_range_m = rho_max_m;
  c.gain.range_m = rho_max_m;
  c.gain.half_fov_rad = half_fov_rad;
  c.exploration.gamma = p.number("exploration.gamma", 0, 100);
  c.posture.pitches_rad = p.radians("posture.pitches_deg", -89, 89, 32);
  c.posture.rolls_rad = p.radians("posture.rolls_deg", -89, 89, 32);
  c.posture.half_fov_rad = half_fov_rad;
  c.posture.azimuth_step_rad = 2.0 * kPi / p.integer("posture.lattice_columns", 8, 8192);
  c.posture.elevation_step_rad = 2.0 * half_fov_rad / (p.integer("posture.lattice_channels", 2, 1024) - 1);
  c.posture.range_m = rho_max_m;
  c.posture.box_inflation_m = box_inflation_m;
  c.yaw_step_rad = p.radian("posture.yaw_step_deg", 0.1, 180);
  c.posture_gain_tolerance = p.number("posture.gain_tolerance");
  if (!(c.posture_gain_tolerance >= 0.0 && c.posture_gain_tolerance < 1.0)) {
    throw InvalidArgument("parameter 'posture.gain_tolerance' (" + parameters.origin("posture.gain_tolerance") +
                          ") must lie in [0, 1)");
  }

  out.vlm_session = sessionOptions(p);

  if (const std::vector<std::string> unused = p.unread(); !unused.empty()) {
    std::string list;
    for (const std::string& k : unused) list += (list.empty() ? "" : ", ") + k + " (" + parameters.origin(k) + ")";
    throw InvalidArgument("profile '" + parameters.name() + "' defines parameters nothing uses: " + list);
  }
  return out;
}

Profile builtinProfile(const std::string& name) { return buildProfile(params::ParameterSet::builtin(name)); }

}  // namespace pose::methods
