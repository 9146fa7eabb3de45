#include "pose/sim/mission.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <unordered_map>
#include <sstream>

#include "pose/core/error.hpp"
#include "pose/core/random.hpp"
#include "pose/mapping/frame_mapper.hpp"
#include "pose/sensors/omni_camera.hpp"

namespace pose::sim {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// What a mission's camera frames are rendered with: the instance image (masks, fusion) and
/// RGB (key frames of the object models, the VLM's panorama, the observation images, the
/// stream to a planning server), which nearly every frame may feed; nothing reads depth.
const sensors::RenderOptions kMissionCameraOptions{
    .channels = static_cast<uint8_t>(sensors::kRgbChannel | sensors::kInstanceChannel)};

/// Index of the sample at or just before time t.
size_t sampleIndex(double t_s, double period_s) {
  return static_cast<size_t>(std::floor(t_s / period_s + 1e-9));
}

/// Drive legs are checked for collisions at n + 1 samples, every 0.25 m.
int footprintSamples(const MotionSegment& seg) {
  return std::max(1, static_cast<int>(std::ceil(seg.distance_m() / 0.25)));
}

/// Index of the first sample at which Spot's footprint touches the scene, or -1.
int firstCollidingSample(const SimWorld& world, const SpotParams& spot, const MotionSegment& seg) {
  const int n = footprintSamples(seg);
  for (int k = 0; k <= n; ++k) {
    const robot::BodyState s = seg.at(seg.duration_s * k / n);
    if (footprintCollides(world.scene, spot, s.x_m, s.y_m, s.yaw_rad)) return k;
  }
  return -1;
}

/// Refuses a drive leg along which Spot's footprint would touch scene geometry, naming the
/// tour step and the place.
void checkFootprint(const SimWorld& world, const SpotParams& spot, const MotionSegment& seg, size_t step_no) {
  const int k = firstCollidingSample(world, spot, seg);
  if (k < 0) return;
  const robot::BodyState s = seg.at(seg.duration_s * k / footprintSamples(seg));
  std::ostringstream os;
  os << "tour step " << step_no << ": Spot's footprint hits the scene at (" << s.x_m << ", " << s.y_m
     << ") on the way from (" << seg.from.x_m << ", " << seg.from.y_m << ") to (" << seg.to.x_m << ", "
     << seg.to.y_m << ")";
  throw InvalidArgument(os.str());
}

/// Shortens a drive to the last collision-free sample before Spot's footprint would first
/// touch the scene. True if it was shortened.
bool truncateAtCollision(const SimWorld& world, const SpotParams& spot, MotionSegment* seg) {
  const int k = firstCollidingSample(world, spot, *seg);
  if (k < 0) return false;
  const double keep = k == 0 ? 0.0 : static_cast<double>(k - 1) / footprintSamples(*seg);
  seg->to = seg->at(seg->duration_s * keep);
  seg->duration_s *= keep;
  return true;
}

}  // namespace

double effectiveTerminal(const std::vector<TimeSample>& series, double period_s, double goal, double window_s,
                         double growth, bool* finished) {
  *finished = false;
  const size_t lag = static_cast<size_t>(std::llround(window_s / period_s));
  for (size_t k = lag; k < series.size(); ++k) {
    if (series[k].c_s > goal && series[k].c_s - series[k - lag].c_s < growth) {
      *finished = true;
      return series[k - lag].t_s;
    }
  }
  return series.empty() ? 0.0 : series.back().t_s;
}

double areaUnderCoverage(const std::vector<TimeSample>& series, double t_end_s) {
  if (series.empty() || t_end_s <= 0.0) return 0.0;
  double area = 0.0;
  for (size_t k = 1; k < series.size() && series[k - 1].t_s < t_end_s; ++k) {
    const double t0 = series[k - 1].t_s, t1 = std::min(series[k].t_s, t_end_s);
    const double c1 = series[k - 1].c_o +
                      (series[k].c_o - series[k - 1].c_o) * (t1 - t0) / (series[k].t_s - series[k - 1].t_s);
    area += 0.5 * (series[k - 1].c_o + c1) * (t1 - t0);
  }
  if (series.back().t_s < t_end_s) area += series.back().c_o * (t_end_s - series.back().t_s);
  return area / t_end_s;
}

void MissionOptions::validate() const {
  requireArgument(scan_rate_hz > 0 && scan_rate_hz <= kMaxScanRateHz, "MissionOptions", "scan_rate_hz",
                  scan_rate_hz, "must lie in (0, 100]");
  requireArgument(sample_period_s >= kMinSamplePeriodS && std::isfinite(sample_period_s), "MissionOptions",
                  "sample_period_s", sample_period_s, "must be finite and >= 0.01");
  requireArgument(time_limit_s > 0 && time_limit_s <= kMaxTimeLimitS, "MissionOptions", "time_limit_s",
                  time_limit_s, "must lie in (0, 86400]");
  requireArgument(camera_period_s >= 0 && std::isfinite(camera_period_s), "MissionOptions", "camera_period_s",
                  camera_period_s, "must be finite and >= 0");
  requireArgument(start_jitter_m >= 0 && std::isfinite(start_jitter_m), "MissionOptions", "start_jitter_m",
                  start_jitter_m, "must be finite and >= 0");
  lidar.validate();
  // 0 x 0 (either side <= 0) is no camera; otherwise the panorama must be one we can render.
  requireArgument(panorama_width >= 0 && panorama_height >= 0, "MissionOptions", "panorama_width",
                  std::min(panorama_width, panorama_height), "panorama sides must be >= 0 (0 x 0: no camera)");
  if (panorama_width > 0 && panorama_height > 0) {
    sensors::checkImageSize(panorama_width, panorama_height, "MissionOptions panorama");
  }
}

robot::BodyState startState(const SimWorld& world, const SpotParams& spot, const MissionOptions& o) {
  const auto& starts = world.spec.starts;
  const PlanarPose& start = starts[static_cast<size_t>((o.seed == 0 ? 0 : o.seed - 1) % starts.size())];
  robot::BodyState s{start.x_m, start.y_m, start.yaw_rad, 0.0, 0.0};
  if (o.start_jitter_m <= 0.0) return s;
  constexpr uint64_t kStream = 0x5741525453ULL;  // "START"
  for (uint64_t k = 0; k < 16; ++k) {
    const double r = o.start_jitter_m * std::sqrt(uniformFromCounter(o.seed, kStream, 3 * k));
    const double a = 2.0 * kPi * uniformFromCounter(o.seed, kStream, 3 * k + 1);
    robot::BodyState c = s;
    c.x_m += r * std::cos(a);
    c.y_m += r * std::sin(a);
    c.yaw_rad = wrapAngle(2.0 * kPi * uniformFromCounter(o.seed, kStream, 3 * k + 2));
    const bool on_floor = c.x_m > 0.6 && c.y_m > 0.6 && c.x_m < world.spec.size_m.x() - 0.6 &&
                          c.y_m < world.spec.size_m.y() - 0.6;
    if (on_floor && !footprintCollides(world.scene, spot, c.x_m, c.y_m, c.yaw_rad)) return c;
  }
  return s;
}

namespace {

/// The mission loop (DESIGN.md §5–6) with its state as members: simulated time, Spot's
/// state, the scan and sample schedules, the mapper and the coverage tracker. One object
/// per run; run() once.
class MissionRunner {
 public:
  MissionRunner(const SimWorld& world, const GroundTruth& truth, const SpotParams& spot, robot::CommandSource& source,
                const MissionOptions& options, const MissionHooks& hooks);
  MissionResult run();

 private:
  /// Asks the source for commands and executes them until the rule, the limit or the
  /// source ends the mission.
  void commandLoop();
  /// The source has nothing left: settle for one plateau window past the goal (planners),
  /// else take the last sample and end.
  void endOfCommands();
  /// Spot's motion segments for a command; drives are checked (scripted) or cut short
  /// (planners) where the footprint would touch the scene.
  std::vector<MotionSegment> segmentsFor(const robot::Command& command, size_t step_no, bool* blocked);
  /// Advances simulated time through one motion segment, scanning and sampling on schedule.
  void advance(const MotionSegment& seg);
  /// One LiDAR scan at s (time ts) into the map and the coverage, with a camera frame when
  /// due (always at an observation).
  void scanAt(const robot::BodyState& s, double ts, bool observation);
  /// Renders a camera frame at s and, with semantic mapping, fuses it with `scan`.
  sensors::CameraFrame cameraFrame(const robot::BodyState& s, const sensors::LidarScan& scan, double ts);
  /// One metrics sample; marks the paper's cutoff when the termination rule fires (and
  /// stops the mission there unless it runs to the source's completion).
  void sample(double ts, double dist_now);
  /// What the mission holds at the paper's cutoff (as if it had stopped there); `refresh`:
  /// the source's reports are read mid-mission.
  void snapshotCutoff(bool refresh);
  /// The source's own end (or the limit): time, distance, postures and coverage now.
  void recordCompletion(bool by_source);
  /// Metrics up to the effective terminal, the source's reports and the maps.
  MissionResult finish();

  const SimWorld& world_;
  const GroundTruth& truth_;
  const SpotParams& spot_;
  robot::CommandSource& source_;
  const MissionOptions& options_;
  const MissionHooks& hooks_;
  const Clock::time_point wall0_;
  const SpotKinematics kin_;
  const sensors::LidarModel lidar_;
  mapping::FrameMapper mapper_;
  CoverageTracker coverage_;
  /// Class of each ground-truth instance: what a detector would report with its mask.
  std::unordered_map<int32_t, uint16_t> class_of_instance_;
  MissionResult r_;

  robot::BodyState state_;
  double t_ = 0.0, dist_ = 0.0;
  const double scan_dt_;
  size_t next_scan_ = 0;    // scan k at k · scan_dt
  size_t next_sample_ = 0;  // sample k at k · sample_period
  bool stop_ = false;
  bool cutoff_ = false;       // the paper's rule has fired (snapshotCutoff taken)
  bool source_done_ = false;  // the source has no command left (recordCompletion taken)
  size_t frames_at_cutoff_ = 0, collisions_at_cutoff_ = 0;
  double next_camera_t_ = 0.0;
  std::vector<robot::MaskInfo> masks_;      // of the latest camera frame
  bool capture_only_ = false;               // the observation in progress is a level capture, not a posture
  sensors::CameraFrame last_frame_;
  bool have_frame_ = false;
};

mapping::FrameMapperOptions mapperOptions(const SimWorld& world, const MissionOptions& o) {
  mapping::FrameMapperOptions mo;
  mo.resolution_m = o.resolution_m;
  mo.ray_range_m = o.ray_range_m;
  mo.panorama_width = o.panorama_width;
  mo.panorama_height = o.panorama_height;
  mo.semantic_mapping = o.semantic_mapping;
  mo.fusion = o.fusion;
  mo.fusion.num_classes = static_cast<int>(world.class_names.size());
  mo.object_map = o.object_map;
  return mo;
}

const MissionOptions& validated(const MissionOptions& o, const GroundTruth& truth) {
  o.validate();
  requireArgument(std::abs(o.resolution_m - truth.resolution_m) < 1e-12, "MissionOptions", "resolution_m",
                  o.resolution_m, "must equal the ground truth's resolution");
  return o;
}

MissionRunner::MissionRunner(const SimWorld& world, const GroundTruth& truth, const SpotParams& spot,
                             robot::CommandSource& source, const MissionOptions& options, const MissionHooks& hooks)
    : world_(world),
      truth_(truth),
      spot_(spot),
      source_(source),
      options_(validated(options, truth)),
      hooks_(hooks),
      wall0_(Clock::now()),
      kin_(spot),
      lidar_(options.lidar),
      mapper_(mapperOptions(world, options)),
      coverage_(truth, mapper_.semantic() ? CoverageTracker::ObjectSource::kObjectModels
                                          : CoverageTracker::ObjectSource::kMapOccupancy),
      scan_dt_(1.0 / options.scan_rate_hz) {
  r_.metrics.scene = world.spec.name;
  r_.metrics.method = source.method();
  r_.metrics.seed = options.seed;
  for (const ObjectSpec& obj : world.spec.objects) {
    class_of_instance_[static_cast<int32_t>(obj.instance_id)] = world.classId(obj.semantic_class);
  }
  state_ = startState(world, spot, options);
}

sensors::CameraFrame MissionRunner::cameraFrame(const robot::BodyState& s, const sensors::LidarScan& scan, double ts) {
  auto t0 = Clock::now();
  sensors::CameraFrame frame = mapper_.camera()->render(world_.scene, cameraPose(s, spot_), kMissionCameraOptions);
  r_.compute.camera_s += since(t0);
  masks_.clear();
  if (mapper_.semantic()) {
    t0 = Clock::now();
    masks_ = sensors::masksFromInstanceImage(frame.instance, [&](int32_t id) {
      const auto it = class_of_instance_.find(id);
      return it == class_of_instance_.end() ? uint16_t{0} : it->second;
    });
    const mapping::FusedFrame fused = mapper_.fuseFrame(scan.points_W, frame.rgb, frame.instance, frame.T_W_C, masks_, ts);
    for (const auto& a : fused.added) coverage_.markReconstructed(a.voxels, a.class_id);
    if (hooks_.on_objects) hooks_.on_objects(*mapper_.objects(), frame);
    r_.compute.semantic_s += since(t0);
  }
  next_camera_t_ = ts + options_.camera_period_s;
  return frame;
}

void MissionRunner::scanAt(const robot::BodyState& s, double ts, bool observation) {
  auto t0 = Clock::now();
  const sensors::LidarScan scan = lidar_.simulate(world_.scene, lidarPose(s, spot_), options_.seed, r_.compute.scans);
  r_.compute.lidar_s += since(t0);
  if (!scan.points_W.empty()) {
    t0 = Clock::now();
    const std::vector<uint64_t>& touched = mapper_.insertScan(scan.origin_W, scan.points_W);
    r_.compute.insert_s += since(t0);
    t0 = Clock::now();
    coverage_.update(mapper_.map(), touched);
    r_.compute.coverage_s += since(t0);
  }
  if (hooks_.on_scan) hooks_.on_scan(mapper_.map(), s);
  r_.outputs.path.push_back(s);
  ++r_.compute.scans;
  r_.compute.points += scan.points_W.size();
  const bool with_camera =
      mapper_.camera() != nullptr && (observation || (mapper_.semantic() && ts >= next_camera_t_ - 1e-9));
  if (with_camera) {
    const sensors::CameraFrame frame = cameraFrame(s, scan, ts);
    ++r_.metrics.frames;
    last_frame_ = frame;  // shares the pixels
    have_frame_ = true;
    if (observation && hooks_.on_observation && !capture_only_) hooks_.on_observation(frame, r_.metrics.n_post - 1);
  }
  if (hooks_.on_frame) {
    hooks_.on_frame(SensorFrameView{ts, s, scan, with_camera ? &last_frame_ : nullptr,
                                    with_camera && mapper_.semantic() ? &masks_ : nullptr});
  }
}

void MissionRunner::sample(double ts, double dist_now) {
  TimeSample smp{ts, coverage_.objectCoverage(), coverage_.sceneCoverage(), dist_now, r_.metrics.n_post,
                 coverage_.observableCoverage()};
  r_.metrics.timeseries.push_back(smp);
  if (hooks_.progress) hooks_.progress(smp, since(wall0_));
  if (cutoff_) return;
  bool fin = false;
  effectiveTerminal(r_.metrics.timeseries, options_.sample_period_s, options_.coverage_goal, options_.plateau_window_s,
                    options_.plateau_growth, &fin);
  if (fin) {
    r_.metrics.end_reason = "coverage";
    snapshotCutoff(/*refresh=*/true);
    // Past the source's own end (the settling window) or when the paper's run is all that
    // is wanted, the mission ends here; else it goes on to the source's completion.
    if (source_done_ || !options_.run_to_completion) stop_ = true;
  }
}

void MissionRunner::snapshotCutoff(bool refresh) {
  MissionMetrics& m = r_.metrics;
  cutoff_ = true;
  m.paper_samples = m.timeseries.size();
  frames_at_cutoff_ = m.frames;
  collisions_at_cutoff_ = m.collisions;
  m.target_coverage.clear();
  for (size_t i = 0; i < truth_.targets.size(); ++i) m.target_coverage.push_back(coverage_.objectCoverage(i));
  m.fusion = mapper_.fusionStats();
  m.objects = mapper_.objects() != nullptr ? mapper_.objects()->objects().size() : 0;
  if (refresh) source_.refreshReports();
  m.vlm = source_.vlm();
}

void MissionRunner::recordCompletion(bool by_source) {
  Completion& c = r_.metrics.completion;
  c.end_reason = by_source ? source_.endReason() : "time_limit";
  c.reached = by_source && c.end_reason == "exploration_complete";
  c.t_s = t_;
  c.l_m = dist_;
  c.n_post = r_.metrics.n_post;
  c.c_o = coverage_.objectCoverage();
  c.c_s = coverage_.sceneCoverage();
  c.c_o_observable = coverage_.observableCoverage();
  c.target_coverage.clear();
  for (size_t i = 0; i < truth_.targets.size(); ++i) c.target_coverage.push_back(coverage_.objectCoverage(i));
}

void MissionRunner::advance(const MotionSegment& seg) {
  if (seg.kind == MotionSegment::Kind::kHold && !stop_) scanAt(seg.from, t_, true);  // the observation
  const double t_end = std::min(t_ + seg.duration_s, options_.time_limit_s);
  const double dist0 = dist_;
  while (!stop_) {
    const double ts = static_cast<double>(next_scan_) * scan_dt_;
    const double tm = static_cast<double>(next_sample_) * options_.sample_period_s;
    const double tn = std::min(ts, tm);
    if (tn > t_end + 1e-12) break;
    const double local = tn - t_;
    const double frac = seg.duration_s > 0 ? std::clamp(local / seg.duration_s, 0.0, 1.0) : 1.0;
    if (ts <= tm) {
      scanAt(seg.at(local), ts, false);
      ++next_scan_;
    } else {
      sample(tm, dist0 + frac * seg.distance_m());
      ++next_sample_;
    }
  }
  const double frac = seg.duration_s > 0 ? std::clamp((t_end - t_) / seg.duration_s, 0.0, 1.0) : 1.0;
  std::vector<TrackPoint>& track = r_.outputs.track;
  if (track.empty() || track.back().t_s < t_) track.push_back({t_, seg.from});
  state_ = seg.at(t_end - t_);
  track.push_back({t_end, state_});
  dist_ = dist0 + frac * seg.distance_m();
  t_ = t_end;
  if (t_ >= options_.time_limit_s - 1e-12 && !stop_) {
    stop_ = true;
    if (!cutoff_) r_.metrics.end_reason = "time_limit";
  }
}

std::vector<MotionSegment> MissionRunner::segmentsFor(const robot::Command& c, size_t step_no, bool* blocked) {
  std::vector<MotionSegment> segs;
  switch (c.kind) {
    case robot::Command::Kind::kMove: segs = kin_.driveTo(state_, c.x_m, c.y_m); break;
    case robot::Command::Kind::kMoveBack: segs = kin_.driveTo(state_, c.x_m, c.y_m, true); break;
    case robot::Command::Kind::kTurn: segs = kin_.turnTo(state_, c.yaw_rad); break;
    case robot::Command::Kind::kObserve: segs = kin_.observe(state_, c.pitch_rad, c.roll_rad, c.hold_s); break;
    case robot::Command::Kind::kWait:
      segs = {MotionSegment{MotionSegment::Kind::kDrive, state_, state_, std::max(0.0, c.hold_s)}};
      break;
    case robot::Command::Kind::kCapture: return {};  // no motion (commandLoop takes the capture)
  }
  for (MotionSegment& seg : segs) {
    if (seg.kind != MotionSegment::Kind::kDrive) continue;
    if (!source_.reportsCollisions()) {
      checkFootprint(world_, spot_, seg, step_no);
    } else if (truncateAtCollision(world_, spot_, &seg)) {
      *blocked = true;
      ++r_.metrics.collisions;
    }
  }
  return segs;
}

void MissionRunner::endOfCommands() {
  recordCompletion(/*by_source=*/true);
  source_done_ = true;
  if (cutoff_) return;  // the paper's run ended earlier; this is the planner's own end
  // A settling source past the coverage goal stands still (a zero-length drive) for one
  // plateau window so that the termination rule decides; otherwise take the last sample
  // now and end.
  if (source_.settlesAtEnd() && coverage_.sceneCoverage() > options_.coverage_goal) {
    advance(MotionSegment{MotionSegment::Kind::kDrive, state_, state_,
                          options_.plateau_window_s + options_.sample_period_s});
  } else if (static_cast<double>(next_sample_) * options_.sample_period_s <= t_ + 1e-12) {
    advance(MotionSegment{MotionSegment::Kind::kHold, state_, state_, 0.0});
  }
  if (!stop_) r_.metrics.end_reason = source_.endReason();
}

void MissionRunner::commandLoop() {
  size_t step_no = 0;
  bool blocked = false;
  while (!stop_) {
    const robot::MissionView view{t_,          state_, &mapper_.map(), mapper_.objects(),
                                  have_frame_ ? &last_frame_ : nullptr, mapper_.takeTouchedBlocks(), blocked};
    blocked = false;
    const std::optional<robot::Command> command = source_.next(view);
    if (!command) {
      endOfCommands();
      return;
    }
    ++step_no;
    if (command->kind == robot::Command::Kind::kCapture) {
      capture_only_ = true;
      scanAt(state_, t_, true);
      capture_only_ = false;
      continue;
    }
    for (const MotionSegment& seg : segmentsFor(*command, step_no, &blocked)) {
      if (stop_) break;
      if (seg.kind == MotionSegment::Kind::kHold) {
        ++r_.metrics.n_post;
        r_.outputs.postures.push_back({t_, seg.from});
      }
      advance(seg);
    }
  }
}

MissionResult MissionRunner::finish() {
  MissionMetrics& m = r_.metrics;
  if (!source_done_) {  // the time limit, or the cutoff of a run that stops there
    recordCompletion(/*by_source=*/false);
    if (cutoff_ && !options_.run_to_completion && t_ < options_.time_limit_s - 1e-12) m.completion.end_reason = "cutoff";
  }
  source_.missionEnded();
  if (!cutoff_) snapshotCutoff(/*refresh=*/false);  // the paper's run is the whole mission
  m.frames = frames_at_cutoff_;
  m.collisions = collisions_at_cutoff_;
  r_.outputs.events = source_.events();
  r_.compute.planner_cycle_ms = source_.cycleTimesMs();
  m.t_end_s = t_;
  // Metrics up to the effective terminal.
  bool finished = false;
  m.t_eff_s = effectiveTerminal(m.timeseries, options_.sample_period_s, options_.coverage_goal,
                                options_.plateau_window_s, options_.plateau_growth, &finished);
  m.finished = finished;
  if (!finished) m.t_eff_s = std::min(t_, options_.time_limit_s);
  const size_t k = std::min(sampleIndex(m.t_eff_s, options_.sample_period_s), m.timeseries.size() - 1);
  m.c_o = m.timeseries[k].c_o;
  m.c_s = m.timeseries[k].c_s;
  m.c_o_observable = m.timeseries[k].c_o_obs;
  m.l_eff_m = m.timeseries[k].dist_m;
  m.n_post = m.timeseries[k].n_post;
  m.auc_o_own = areaUnderCoverage(m.timeseries, m.t_eff_s);
  if (m.vlm) {  // tokens of the calls answered by t_eff
    for (const auto& [ts, k_tokens] : m.vlm->tokens_k_at) {
      if (ts <= m.t_eff_s + 1e-9) m.tokens_k = k_tokens;
    }
  }
  m.observed_outside_bound = coverage_.observedOutsideBound();  // over the whole mission
  r_.outputs.map = mapper_.releaseMap();
  r_.outputs.objects = mapper_.releaseObjects();
  r_.compute.wall_s = since(wall0_);
  return std::move(r_);
}

MissionResult MissionRunner::run() {
  commandLoop();
  return finish();
}

}  // namespace

MissionResult runMission(const SimWorld& world, const GroundTruth& truth, const SpotParams& spot,
                         robot::CommandSource& source, const MissionOptions& options, const MissionHooks& hooks) {
  return MissionRunner(world, truth, spot, source, options, hooks).run();
}

}  // namespace pose::sim
