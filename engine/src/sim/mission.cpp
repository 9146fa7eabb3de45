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

namespace pose::sim {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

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
    const SpotState s = seg.at(seg.duration_s * k / n);
    if (footprintCollides(world.scene, spot, s.x_m, s.y_m, s.yaw_rad)) return k;
  }
  return -1;
}

/// Refuses a drive leg along which Spot's footprint would touch scene geometry, naming the
/// tour step and the place.
void checkFootprint(const SimWorld& world, const SpotParams& spot, const MotionSegment& seg, size_t step_no) {
  const int k = firstCollidingSample(world, spot, seg);
  if (k < 0) return;
  const SpotState s = seg.at(seg.duration_s * k / footprintSamples(seg));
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

SpotState startState(const SimWorld& world, const SpotParams& spot, const MissionOptions& o) {
  const auto& starts = world.spec.starts;
  const PlanarPose& start = starts[static_cast<size_t>((o.seed == 0 ? 0 : o.seed - 1) % starts.size())];
  SpotState s{start.x_m, start.y_m, start.yaw_rad, 0.0, 0.0};
  if (o.start_jitter_m <= 0.0) return s;
  constexpr uint64_t kStream = 0x5741525453ULL;  // "START"
  for (uint64_t k = 0; k < 16; ++k) {
    const double r = o.start_jitter_m * std::sqrt(uniformFromCounter(o.seed, kStream, 3 * k));
    const double a = 2.0 * kPi * uniformFromCounter(o.seed, kStream, 3 * k + 1);
    SpotState c = s;
    c.x_m += r * std::cos(a);
    c.y_m += r * std::sin(a);
    c.yaw_rad = wrapAngle(2.0 * kPi * uniformFromCounter(o.seed, kStream, 3 * k + 2));
    const bool on_floor = c.x_m > 0.6 && c.y_m > 0.6 && c.x_m < world.spec.size_m.x() - 0.6 &&
                          c.y_m < world.spec.size_m.y() - 0.6;
    if (on_floor && !footprintCollides(world.scene, spot, c.x_m, c.y_m, c.yaw_rad)) return c;
  }
  return s;
}

MissionResult runMission(const SimWorld& world, const GroundTruth& truth, const SpotParams& spot,
                         TourSource& source, const MissionOptions& o, const MissionHooks& hooks) {
  requireArgument(o.scan_rate_hz > 0, "MissionOptions", "scan_rate_hz", o.scan_rate_hz, "must be > 0");
  requireArgument(o.sample_period_s > 0, "MissionOptions", "sample_period_s", o.sample_period_s, "must be > 0");
  requireArgument(o.time_limit_s > 0, "MissionOptions", "time_limit_s", o.time_limit_s, "must be > 0");
  requireArgument(std::abs(o.resolution_m - truth.resolution_m) < 1e-12, "MissionOptions", "resolution_m",
                  o.resolution_m, "must equal the ground truth's resolution");
  const auto wall0 = Clock::now();
  const SpotKinematics kin(spot);
  const sensors::LidarModel lidar(o.lidar);
  MissionResult r;
  r.scene = world.spec.name;
  r.method = source.method();
  r.seed = o.seed;
  mapping::FrameMapperOptions mo;
  mo.resolution_m = o.resolution_m;
  mo.ray_range_m = o.ray_range_m;
  mo.panorama_width = o.panorama_width;
  mo.panorama_height = o.panorama_height;
  mo.semantic_mapping = o.semantic_mapping;
  mo.fusion = o.fusion;
  mo.fusion.num_classes = static_cast<int>(world.class_names.size());
  mo.object_map = o.object_map;
  mapping::FrameMapper mapper(mo);
  const sensors::Panorama* camera = mapper.camera();
  const bool semantic = mapper.semantic();
  CoverageTracker coverage(truth, semantic ? CoverageTracker::ObjectSource::kObjectModels
                                           : CoverageTracker::ObjectSource::kMapOccupancy);
  // Class of each ground-truth instance: what a detector would report with its mask.
  std::unordered_map<int32_t, uint16_t> class_of_instance;
  for (const ObjectSpec& obj : world.spec.objects) {
    class_of_instance[static_cast<int32_t>(obj.instance_id)] = world.classId(obj.semantic_class);
  }
  double next_camera_t = 0.0;
  std::vector<sensors::MaskInfo> masks;
  // Renders a frame at state s and, with semantic mapping, fuses it with `scan`.
  auto cameraFrame = [&](const SpotState& s, const sensors::LidarScan& scan, double ts) {
    auto t0 = Clock::now();
    sensors::CameraFrame frame = camera->render(world.scene, s.cameraPose(spot));
    r.camera_s += since(t0);
    masks.clear();
    if (semantic) {
      t0 = Clock::now();
      masks = sensors::masksFromInstanceImage(frame.instance, [&](int32_t id) {
        const auto it = class_of_instance.find(id);
        return it == class_of_instance.end() ? uint16_t{0} : it->second;
      });
      const mapping::FusedFrame fused = mapper.fuseFrame(scan, frame.rgb, frame.instance, frame.T_W_C, masks, ts);
      for (const auto& a : fused.added) coverage.markReconstructed(a.voxels, a.class_id);
      if (hooks.on_objects) hooks.on_objects(*mapper.objects(), frame);
      r.semantic_s += since(t0);
    }
    next_camera_t = ts + o.camera_period_s;
    return frame;
  };

  SpotState state = startState(world, spot, o);
  double t = 0.0, dist = 0.0;
  const double scan_dt = 1.0 / o.scan_rate_hz;
  size_t next_scan = 0;    // scan k at k · scan_dt
  size_t next_sample = 0;  // sample k at k · sample_period
  bool stop = false;

  bool capture_only = false;  // the observation in progress is a level capture, not a posture
  sensors::CameraFrame last_frame;
  bool have_frame = false;
  size_t frames = 0;
  auto scanAt = [&](const SpotState& s, double ts, bool observation) {
    auto t0 = Clock::now();
    const sensors::LidarScan scan = lidar.simulate(world.scene, s.lidarPose(spot), o.seed, r.scans);
    r.lidar_s += since(t0);
    if (!scan.points_W.empty()) {
      t0 = Clock::now();
      const std::vector<uint64_t>& touched = mapper.insertScan(scan.origin_W, scan.points_W);
      r.insert_s += since(t0);
      t0 = Clock::now();
      coverage.update(mapper.map(), touched);
      r.coverage_s += since(t0);
    }
    if (hooks.on_scan) hooks.on_scan(mapper.map(), s);
    r.path.push_back(s);
    ++r.scans;
    r.points += scan.points_W.size();
    const bool with_camera = camera && (observation || (semantic && ts >= next_camera_t - 1e-9));
    if (with_camera) {
      const sensors::CameraFrame frame = cameraFrame(s, scan, ts);
      ++frames;
      last_frame = frame;  // shares the pixels
      have_frame = true;
      if (observation && hooks.on_observation && !capture_only) hooks.on_observation(frame, r.n_post - 1);
    }
    if (hooks.on_frame) {
      hooks.on_frame(SensorFrameView{ts, s, scan, with_camera ? &last_frame : nullptr,
                                     with_camera && semantic ? &masks : nullptr});
    }
  };
  auto sample = [&](double ts, double dist_now) {
    TimeSample smp{ts, coverage.objectCoverage(), coverage.sceneCoverage(), dist_now, r.n_post,
                   coverage.observableCoverage()};
    r.timeseries.push_back(smp);
    if (hooks.progress) hooks.progress(smp, since(wall0));
    bool fin = false;
    effectiveTerminal(r.timeseries, o.sample_period_s, o.coverage_goal, o.plateau_window_s, o.plateau_growth, &fin);
    if (fin) {
      stop = true;
      r.end_reason = "coverage";
    }
  };
  // Advances simulated time through one motion segment, scanning and sampling on schedule.
  auto run = [&](const MotionSegment& seg) {
    if (seg.kind == MotionSegment::Kind::kHold && !stop) scanAt(seg.from, t, true);  // the observation
    const double t_end = std::min(t + seg.duration_s, o.time_limit_s);
    const double dist0 = dist;
    while (!stop) {
      const double ts = static_cast<double>(next_scan) * scan_dt;
      const double tm = static_cast<double>(next_sample) * o.sample_period_s;
      const double tn = std::min(ts, tm);
      if (tn > t_end + 1e-12) break;
      const double local = tn - t;
      const double frac = seg.duration_s > 0 ? std::clamp(local / seg.duration_s, 0.0, 1.0) : 1.0;
      if (ts <= tm) {
        scanAt(seg.at(local), ts, false);
        ++next_scan;
      } else {
        sample(tm, dist0 + frac * seg.distance_m());
        ++next_sample;
      }
    }
    const double frac = seg.duration_s > 0 ? std::clamp((t_end - t) / seg.duration_s, 0.0, 1.0) : 1.0;
    state = seg.at(t_end - t);
    dist = dist0 + frac * seg.distance_m();
    t = t_end;
    if (t >= o.time_limit_s - 1e-12 && !stop) {
      stop = true;
      r.end_reason = "time_limit";
    }
  };

  size_t step_no = 0;
  bool blocked = false;
  const bool stop_at_collisions = source.reportsCollisions();
  while (!stop) {
    MissionView view{t, state, &mapper.map(), mapper.objects(), have_frame ? &last_frame : nullptr,
                     mapper.takeTouchedBlocks(), blocked, coverage.objectCoverage(), coverage.sceneCoverage()};
    blocked = false;
    const std::optional<TourStep> step = source.next(view);
    if (!step) {
      // Tour over. A settling source past the coverage goal stands still (a zero-length
      // drive) for one plateau window so that the termination rule decides; otherwise take
      // the last sample now and end.
      if (source.settlesAtEnd() && coverage.sceneCoverage() > o.coverage_goal) {
        run(MotionSegment{MotionSegment::Kind::kDrive, state, state, o.plateau_window_s + o.sample_period_s});
      } else if (static_cast<double>(next_sample) * o.sample_period_s <= t + 1e-12) {
        run(MotionSegment{MotionSegment::Kind::kHold, state, state, 0.0});
      }
      if (!stop) r.end_reason = source.endReason();
      break;
    }
    ++step_no;
    std::vector<MotionSegment> segs;
    switch (step->kind) {
      case TourStep::Kind::kMove: segs = kin.driveTo(state, step->x_m, step->y_m); break;
      case TourStep::Kind::kMoveBack: segs = kin.driveTo(state, step->x_m, step->y_m, true); break;
      case TourStep::Kind::kTurn: segs = kin.turnTo(state, step->yaw_rad); break;
      case TourStep::Kind::kObserve: segs = kin.observe(state, step->pitch_rad, step->roll_rad, step->hold_s); break;
      case TourStep::Kind::kWait:
        segs = {MotionSegment{MotionSegment::Kind::kDrive, state, state, std::max(0.0, step->hold_s)}};
        break;
      case TourStep::Kind::kCapture:
        capture_only = true;
        scanAt(state, t, true);
        capture_only = false;
        continue;
    }
    for (MotionSegment& seg : segs) {
      if (seg.kind != MotionSegment::Kind::kDrive) continue;
      if (!stop_at_collisions) {
        checkFootprint(world, spot, seg, step_no);
      } else if (truncateAtCollision(world, spot, &seg)) {
        blocked = true;
        ++r.collisions;
      }
    }
    for (const MotionSegment& seg : segs) {
      if (stop) break;
      if (seg.kind == MotionSegment::Kind::kHold) {
        ++r.n_post;
        r.postures.push_back({t, seg.from});
      }
      run(seg);
    }
  }
  r.events = source.events();
  r.planner_cycle_ms = source.cycleTimesMs();
  r.t_end_s = t;
  // Metrics up to the effective terminal.
  bool finished = false;
  r.t_eff_s = effectiveTerminal(r.timeseries, o.sample_period_s, o.coverage_goal, o.plateau_window_s,
                                o.plateau_growth, &finished);
  r.finished = finished;
  if (!finished) r.t_eff_s = std::min(t, o.time_limit_s);
  const size_t k = std::min(sampleIndex(r.t_eff_s, o.sample_period_s), r.timeseries.size() - 1);
  r.c_o = r.timeseries[k].c_o;
  r.c_s = r.timeseries[k].c_s;
  r.c_o_observable = r.timeseries[k].c_o_obs;
  r.observed_outside_bound = coverage.observedOutsideBound();
  r.l_eff_m = r.timeseries[k].dist_m;
  r.n_post = r.timeseries[k].n_post;
  r.auc_o_own = areaUnderCoverage(r.timeseries, r.t_eff_s);
  r.vlm = source.vlm();
  if (r.vlm) {  // tokens of the calls answered by t_eff
    for (const auto& [ts, k_tokens] : r.vlm->tokens_k_at) {
      if (ts <= r.t_eff_s + 1e-9) r.tokens_k = k_tokens;
    }
  }
  for (size_t i = 0; i < truth.targets.size(); ++i) r.target_coverage.push_back(coverage.objectCoverage(i));
  r.frames = frames;
  r.fusion = mapper.fusionStats();
  r.map = mapper.releaseMap();
  r.objects = mapper.releaseObjects();
  r.wall_s = since(wall0);
  return r;
}

}  // namespace pose::sim
