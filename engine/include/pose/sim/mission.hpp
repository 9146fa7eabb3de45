#pragma once
/// The mission loop: a tour source says what to do, Spot's kinematics say how long it takes,
/// the LiDAR scans at its rate from the tilted body, scans go into the occupancy map, and
/// the coverage metrics are sampled on simulated time (POSE Sec. V-B, DESIGN.md §6).
///
/// Two ends of a mission, both reported (DESIGN.md §6):
///
/// The paper's cutoff (contract, the tables use it): scene coverage C_s > 90 % and grown by
/// < 0.1 points over the last 30 s, or the 1200 s limit; effective terminal t_eff = start of
/// that last 30 s window (finished), else the limit. A tour source that runs out first ends
/// the mission there (finished = false, t_eff = that time) — unless the source
/// settlesAtEnd() (planners) and C_s is already past the goal: then the robot stands still
/// for one window and the rule decides. Every metric of the paper (MissionMetrics outside
/// `completion`) uses data up to the cutoff, exactly as if the mission had stopped there.
///
/// The planner's own completion: the source has no command left (for a planner: no
/// frontier and no semantic viewpoint, end reason "exploration_complete"). It needs no
/// ground truth; it is how `pose robot` and a real robot end. With run_to_completion (the
/// default) the mission goes on past the cutoff until the source ends or the time limit,
/// and `completion` holds time, distance, postures and coverage at that end.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pose/map/occupancy_map.hpp"
#include "pose/robot/command_source.hpp"
#include "pose/sensors/lidar_model.hpp"
#include "pose/sensors/fusion.hpp"
#include "pose/sensors/omni_camera.hpp"
#include "pose/semantic/object_map.hpp"
#include "pose/sim/ground_truth.hpp"
#include "pose/sim/sim_world.hpp"
#include "pose/sim/spot.hpp"
#include "pose/sim/tour.hpp"

namespace pose::sim {

struct MissionOptions {
  double time_limit_s = 1200.0;
  /// Mapping scans per second. Every posture hold also takes one scan when it starts, so
  /// observations never depend on the scan phase.
  double scan_rate_hz = 1.0;
  double sample_period_s = 1.0;    ///< metrics time series step
  double coverage_goal = 0.90;     ///< C_s threshold of the termination rule
  double plateau_window_s = 30.0;
  double plateau_growth = 0.001;   ///< 0.1 percentage points
  double resolution_m = 0.1;
  double ray_range_m = 8.0;        ///< ρ_max: scans are inserted up to this range
  /// Mapping LiDAR: ±22.5° like the paper's, but 32 × 512 beams so that a 1200 s mission
  /// simulates > 50× faster than real time on one core (effect on coverage measured in
  /// docs/benchmarks.md).
  sensors::LidarOptions lidar{.channels = 32, .columns = 512};
  uint64_t seed = 1;
  /// Start pose: the scene's start (seed − 1) mod (number of starts), moved by up to this
  /// distance in a seed-chosen direction and turned by a seed-chosen yaw — when Spot's
  /// footprint is free there (else the next of 16 draws, else the start itself). 0: exact.
  double start_jitter_m = 0.0;
  /// Panorama resolution; 0 × 0 disables the camera (and semantic mapping).
  int panorama_width = 1024, panorama_height = 512;
  /// Camera frames are rendered at every posture observation and, with semantic mapping,
  /// also with the first scan after each camera_period_s (a panorama costs ~10 scans).
  double camera_period_s = 3.0;
  /// Fuse each frame with its scan into object models; C_o then comes from the models
  /// (POSE Sec. IV-A). Off: C_o from the occupancy map.
  bool semantic_mapping = true;
  sensors::FusionOptions fusion;            ///< d_max etc.
  semantic::ObjectMapOptions object_map;    ///< δ_b, N_s; resolution follows resolution_m
  /// Go on past the paper's cutoff until the source has no command left (or the time
  /// limit); false: stop at the cutoff, as the paper's runs do (completion then is not
  /// reached unless the source ended first).
  bool run_to_completion = true;

  /// Throws InvalidArgument naming the first bad field. Bounded so that a mission's length
  /// is: at most kMaxScanRateHz scans per simulated second, at most kMaxTimeLimitS of them,
  /// and its time series at most one sample per kMinSamplePeriodS.
  void validate() const;
  static constexpr double kMaxScanRateHz = 100.0;   ///< 5× the fastest spinning LiDARs (20 Hz)
  static constexpr double kMaxTimeLimitS = 86400.0; ///< a day; the paper's missions are ≤ 20 min
  static constexpr double kMinSamplePeriodS = 0.01;  ///< the time series: at most 100 samples a second
};

struct TimeSample {
  double t_s = 0.0, c_o = 0.0, c_s = 0.0, dist_m = 0.0;
  int n_post = 0;
  double c_o_obs = 0.0;  ///< C_o over the observable surface S_o* \ S_o,res
};

struct ExecutedPosture {
  double t_s;
  robot::BodyState state;  ///< base pose and the held posture
};

/// The planner's own end of a mission (metrics.json "completion").
struct Completion {
  bool reached = false;     ///< the source completed ("exploration_complete") within the limit
  std::string end_reason;   ///< the source's endReason(), or "time_limit", or "cutoff" (stopped there)
  double t_s = 0.0, l_m = 0.0, c_o = 0.0, c_s = 0.0, c_o_observable = 0.0;
  int n_post = 0;
  std::vector<double> target_coverage;  ///< per target (truth.targets order)
};

/// A point of the driven track: the state at time t_s.
struct TrackPoint {
  double t_s;
  robot::BodyState state;
};

/// The metrics contract of a run (DESIGN.md §6): everything metrics.json holds outside its
/// compute block. A pure function of (scene, method, parameters, seed).
struct MissionMetrics {
  std::string scene, method;
  uint64_t seed = 0;
  bool finished = false;   ///< the termination rule fired
  /// "coverage", "time_limit", or the source's endReason() ("tour_end" for scripted tours;
  /// "exploration_complete" / "stuck" for planners)
  std::string end_reason;
  double t_end_s = 0.0;    ///< simulated time when the loop stopped
  double t_eff_s = 0.0, l_eff_m = 0.0, c_o = 0.0, c_s = 0.0, auc_o_own = 0.0;
  double c_o_observable = 0.0;      ///< C_o over S_o* \ S_o,res at t_eff
  size_t observed_outside_bound = 0;  ///< voxels of S_o,res counted observed (0 unless the bound is wrong)
  int n_post = 0;
  double tokens_k = 0.0;   ///< VLM tokens (thousands) of the calls answered by t_eff
  std::optional<robot::VlmReport> vlm;  ///< the source's VLM use (null: it uses none)
  std::vector<TimeSample> timeseries;   ///< the whole mission, to t_end
  /// Samples of the paper's run: timeseries[0, paper_samples) is what the mission held when
  /// the rule stopped it (metrics.json "timeseries"); the rest came after the cutoff.
  size_t paper_samples = 0;
  // At the paper's cutoff (what the mission had when the rule stopped it):
  std::vector<double> target_coverage;  ///< per target (truth.targets order)
  size_t collisions = 0;                ///< drives cut short (planners only)
  sensors::FusionStats fusion;          ///< summed over all frames
  size_t frames = 0;                    ///< camera frames rendered
  size_t objects = 0;                   ///< object models (semantic mapping)
  Completion completion;                ///< the planner's own end
};

/// Wall-clock figures of a run (metrics.json "compute"): not part of the determinism contract.
struct ComputeTimings {
  double wall_s = 0.0, lidar_s = 0.0, insert_s = 0.0, coverage_s = 0.0, camera_s = 0.0, semantic_s = 0.0;
  size_t scans = 0, points = 0;
  std::vector<double> planner_cycle_ms;  ///< wall clock per planning cycle
};

/// What a run leaves besides its metrics: the trajectory, the source's log and the maps.
struct MissionOutputs {
  std::vector<robot::BodyState> path;                  ///< state at every scan
  /// The motion as driven: the state at the start and at the end of every motion segment
  /// (turns, drives, posture changes, holds), in time order. Between two points the state
  /// changes linearly (yaw the shorter way round), so this is the exact trajectory; its
  /// length up to t equals the timeseries' dist_m.
  std::vector<TrackPoint> track;
  std::vector<ExecutedPosture> postures;
  std::vector<std::pair<double, std::string>> events;  ///< the source's log (events.log)
  std::unique_ptr<map::OccupancyMap> map;
  std::unique_ptr<semantic::ObjectMap> objects;        ///< null without semantic mapping
};

struct MissionResult {
  MissionMetrics metrics;
  ComputeTimings compute;
  MissionOutputs outputs;
};

/// Called after every metrics sample (progress display).
using ProgressFn = std::function<void(const TimeSample&, double wall_s)>;

/// Called after every scan is inserted, with the map as it now is.
using ScanFn = std::function<void(const map::OccupancyMap&, const robot::BodyState&)>;
/// Camera frames given to the hooks carry rgb and instance images; depth is not rendered.
/// Called with the panorama rendered at each posture observation (k = 0, 1, ...).
using ObservationFn = std::function<void(const sensors::CameraFrame&, int k)>;
/// Called after each camera frame was fused, with the object models as they now are.
using ObjectsFn = std::function<void(const semantic::ObjectMap&, const sensors::CameraFrame&)>;

/// One sensor frame as the robot produced it: the scan at `state`, and the camera frame
/// taken with it (null when none was) with the detector's masks (null without semantic
/// mapping). What a robot streams to the planning server.
struct SensorFrameView {
  double t_s;
  const robot::BodyState& state;
  const sensors::LidarScan& scan;
  const sensors::CameraFrame* camera = nullptr;
  const std::vector<robot::MaskInfo>* masks = nullptr;
};
/// Called after each frame was mapped, before the tour source is asked again.
using FrameFn = std::function<void(const SensorFrameView&)>;

/// Optional observers of a running mission.
struct MissionHooks {
  ProgressFn progress = {};
  ScanFn on_scan = {};
  ObservationFn on_observation = {};
  ObjectsFn on_objects = {};
  FrameFn on_frame = {};
};

/// The start pose of a mission with these options (see start_jitter_m).
robot::BodyState startState(const SimWorld& world, const SpotParams& spot, const MissionOptions& options);

/// Runs a mission: `source` decides each command, the simulated Spot executes it, and
/// scans, camera frames and metrics samples happen on simulated time. Throws
/// InvalidArgument for bad options (naming the field) and for a scripted step that drives
/// into the scene.
MissionResult runMission(const SimWorld& world, const GroundTruth& truth, const SpotParams& spot,
                         robot::CommandSource& source, const MissionOptions& options, const MissionHooks& hooks = {});

/// Effective terminal of a C_s series per the contract rule; sets *finished. The series
/// must be sampled every `period_s` from t = 0.
double effectiveTerminal(const std::vector<TimeSample>& series, double period_s, double goal,
                         double window_s, double growth, bool* finished);
/// (1/T)∫₀ᵀ C_o dt by the trapezoid rule over samples up to T (T > 0).
double areaUnderCoverage(const std::vector<TimeSample>& series, double t_end_s);

}  // namespace pose::sim
