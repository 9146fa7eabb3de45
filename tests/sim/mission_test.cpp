#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "pose/core/error.hpp"
#include "pose/sim/mission.hpp"
#include "pose/sim/mission_output.hpp"
#include "pose/methods/profile.hpp"

#include "common/sim_worlds.hpp"
namespace pose::sim {
namespace {

using pose::test::oneTargetWorld;

constexpr double kTimeToleranceS = 1e-9;
constexpr double kLengthToleranceM = 1e-9;
constexpr double kAngleToleranceRad = 1e-12;  // from + 1 · (to − from) vs to

TEST(SpotKinematics, StraightLegTakesLengthOverSpeed) {
  const SpotParams p;
  const SpotKinematics kin(p);
  const robot::BodyState start{1.0, 2.0, 0.0, 0.0, 0.0};
  const std::vector<MotionSegment> segs = kin.driveTo(start, 7.0, 2.0);  // already facing +x
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(segs[0].duration_s, 6.0 / p.speed_mps, kTimeToleranceS);
  EXPECT_NEAR(segs[0].at(segs[0].duration_s / 2).x_m, 4.0, 1e-12);
}

TEST(SpotKinematics, InPlaceTurnTakesAngleOverTurnRate) {
  const SpotParams p = methods::builtinProfile("real").spot;
  const SpotKinematics kin(p);
  const std::vector<MotionSegment> segs = kin.turnTo({0, 0, 0.3, 0, 0}, 0.3 + 2.0);
  ASSERT_EQ(segs.size(), 1u);
  EXPECT_NEAR(segs[0].duration_s, 2.0 / 0.5, kTimeToleranceS);
  // The shorter way round: from 170° to -170° is a 20° turn.
  const auto wrap = kin.turnTo({0, 0, 170 * kDegToRad, 0, 0}, -170 * kDegToRad);
  EXPECT_NEAR(wrap[0].duration_s, 20 * kDegToRad / 0.5, 1e-9);
  // Driving sideways first turns, then drives.
  const auto leg = kin.driveTo({0, 0, 0, 0, 0}, 0.0, 3.0);
  ASSERT_EQ(leg.size(), 2u);
  EXPECT_NEAR(leg[0].duration_s, (kPi / 2) / 0.5, kTimeToleranceS);
  EXPECT_NEAR(leg[1].duration_s, 3.0 / 0.8, kTimeToleranceS);
}

TEST(SpotKinematics, PosturesBeyondTheBodyLimitsAreRefused) {
  const SpotKinematics kin{SpotParams{}};
  EXPECT_THROW(kin.observe({}, -31 * kDegToRad, 0, 1), InvalidArgument);
  EXPECT_THROW(kin.observe({}, 0, 21 * kDegToRad, 1), InvalidArgument);
  const auto segs = kin.observe({}, -30 * kDegToRad, 20 * kDegToRad, 1.5);
  ASSERT_EQ(segs.size(), 3u);  // tilt, hold, level
  EXPECT_NEAR(segs[0].duration_s, 1.0, kTimeToleranceS);  // 30° at 30°/s (roll 20° is faster)
  EXPECT_NEAR(segs[1].duration_s, 1.5, kTimeToleranceS);
  EXPECT_NEAR(segs[2].to.pitch_rad, 0.0, 1e-15);
}

TEST(Metrics, EffectiveTerminalAndAucOnHandComputedSeries) {
  // C_s: 0.5 at t=0, rising 0.1/s to 0.95 at t=4.5 ... sampled every 1 s, then flat.
  std::vector<TimeSample> s;
  for (int t = 0; t <= 40; ++t) s.push_back({double(t), t < 10 ? 0.1 * t : 1.0, std::min(0.5 + 0.1 * t, 0.95), 0, 0});
  bool finished = false;
  // Window 30 s: first k with C_s > 0.9 and growth < 0.001 over 30 s is k = 35 (k-30 = 5,
  // C_s(5) = 0.95 = C_s(35)); the effective terminal is the window's start, t = 5.
  EXPECT_DOUBLE_EQ(effectiveTerminal(s, 1.0, 0.9, 30.0, 0.001, &finished), 5.0);
  EXPECT_TRUE(finished);
  // Never above the goal: not finished, terminal = last sample.
  for (auto& x : s) x.c_s = 0.5;
  EXPECT_DOUBLE_EQ(effectiveTerminal(s, 1.0, 0.9, 30.0, 0.001, &finished), 40.0);
  EXPECT_FALSE(finished);
  // AUC over [0, 10] of C_o = 0.1 t is 0.5; over [0, 20] it is (5 + 10) / 20 = 0.75.
  EXPECT_NEAR(areaUnderCoverage(s, 10.0), 0.5, 1e-12);
  EXPECT_NEAR(areaUnderCoverage(s, 20.0), 0.75, 1e-12);
  EXPECT_NEAR(areaUnderCoverage(s, 4.5), 0.225, 1e-12);  // interpolated inside a step
}


/// Eight viewpoints on a circle of radius 3 m around (6, 6), facing the centre, each with a
/// posture observation.
std::vector<robot::Command> circleTour(double pitch_rad) {
  std::vector<robot::Command> steps;
  for (int k = 0; k < 8; ++k) {
    const double a = kPi + 2 * kPi * k / 8;
    steps.push_back({robot::Command::Kind::kMove, 6 + 3 * std::cos(a), 6 + 3 * std::sin(a)});
    steps.push_back({robot::Command::Kind::kTurn, 0, 0, a + kPi});
    steps.push_back({robot::Command::Kind::kObserve, 0, 0, 0, pitch_rad, 0.0, 1.0});
  }
  return steps;
}

TEST(Mission, CoverageRisesMonotonicallyAndMatchesAnIndependentRecount) {
  const SimWorld world = oneTargetWorld();
  const SpotParams spot;
  const GroundTruth truth = buildGroundTruth(world, spot, {});
  ASSERT_EQ(truth.targets.size(), 1u);
  std::vector<robot::Command> steps = circleTour(0.0);  // level circle ...
  for (const robot::Command& s : circleTour(-30 * kDegToRad)) steps.push_back(s);  // ... then pitched up
  // Independent reference: after every scan, test every surface voxel against the whole map
  // (no touched-block bookkeeping): seen if it, or a neighbour along one of its normal axes,
  // is occupied; once seen, it stays seen (S_o(t) accumulates).
  const std::vector<SurfaceVoxel>& surface = truth.targets[0].voxels;
  std::vector<uint8_t> seen(surface.size(), 0);
  auto recount = [&](const map::OccupancyMap& m, const robot::BodyState&) {
    for (size_t i = 0; i < surface.size(); ++i) {
      bool hit = m.state(surface[i].key) == map::VoxelState::kOccupied;
      for (int axis = 0; axis < 3; ++axis) {
        if (!(surface[i].normal_axes & (1 << axis))) continue;
        for (int sgn : {-1, 1}) {
          map::VoxelKey k = surface[i].key;
          k[axis] += sgn;
          hit = hit || m.state(k) == map::VoxelState::kOccupied;
        }
      }
      seen[i] |= hit;
    }
  };
  ScriptedTour tour(steps);
  MissionOptions occupancy_mode;  // C_o from the occupancy map (no semantic mapping)
  occupancy_mode.semantic_mapping = false;
  const MissionResult r = runMission(world, truth, spot, tour, occupancy_mode, {.on_scan = recount});
  ASSERT_GT(r.metrics.timeseries.size(), 10u);
  for (size_t k = 1; k < r.metrics.timeseries.size(); ++k) {
    EXPECT_GE(r.metrics.timeseries[k].c_o, r.metrics.timeseries[k - 1].c_o);
    EXPECT_GE(r.metrics.timeseries[k].c_s, r.metrics.timeseries[k - 1].c_s);
  }
  const double reference =
      static_cast<double>(std::count(seen.begin(), seen.end(), 1)) / static_cast<double>(surface.size());
  EXPECT_NEAR(r.metrics.target_coverage[0], reference, 1e-12);
  EXPECT_NEAR(r.metrics.timeseries.back().c_o, reference, 1e-12);
  EXPECT_EQ(r.metrics.n_post, 16);
  EXPECT_EQ(r.metrics.end_reason, "tour_end");

  // The pitched circle sees the column top that the level circle could not.
  size_t level_end = 0;
  for (size_t k = 0; k < r.metrics.timeseries.size(); ++k)
    if (r.metrics.timeseries[k].n_post <= 8) level_end = k;
  EXPECT_GT(r.metrics.timeseries.back().c_o, r.metrics.timeseries[level_end].c_o + 0.02);
}

TEST(Mission, SameSeedGivesIdenticalMetricsApartFromComputeFigures) {
  const SimWorld world = oneTargetWorld();
  const SpotParams spot;
  const GroundTruth truth = buildGroundTruth(world, spot, {});
  auto metrics = [&](uint64_t seed) {
    ScriptedTour tour(circleTour(-15 * kDegToRad));
    MissionOptions o;
    o.seed = seed;
    o.lidar.range_noise_std_m = 0.03;  // the seed matters
    nlohmann::json j = nlohmann::json::parse(metricsJson(runMission(world, truth, spot, tour, o), truth));
    j.erase("compute");
    return j.dump();
  };
  EXPECT_EQ(metrics(5), metrics(5));
  EXPECT_NE(metrics(5), metrics(6));
}

TEST(Mission, TrackIsThePathAsDrivenAndTheFiguresDrawIt) {
  const SimWorld world = oneTargetWorld();
  const SpotParams spot;
  const GroundTruth truth = buildGroundTruth(world, spot, {});
  const std::vector<robot::Command> steps = circleTour(-15 * kDegToRad);
  ScriptedTour tour(steps);
  const MissionResult r = runMission(world, truth, spot, tour, {});
  ASSERT_GT(r.outputs.track.size(), steps.size());
  // Reference: the track's length up to each sample's time (linear between its points) is the
  // distance the mission counted.
  for (const TimeSample& s : r.metrics.timeseries) {
    double length = 0.0;
    for (size_t k = 1; k < r.outputs.track.size() && r.outputs.track[k - 1].t_s < s.t_s; ++k) {
      const TrackPoint& a = r.outputs.track[k - 1];
      const TrackPoint& b = r.outputs.track[k];
      ASSERT_LE(a.t_s, b.t_s);
      const double f = b.t_s <= s.t_s || b.t_s == a.t_s ? 1.0 : (s.t_s - a.t_s) / (b.t_s - a.t_s);
      length += f * std::hypot(b.state.x_m - a.state.x_m, b.state.y_m - a.state.y_m);
    }
    ASSERT_NEAR(length, s.dist_m, kLengthToleranceM) << "t = " << s.t_s;
  }
  // Every corner of the tour is on the track and in trajectory.json's path; the scans alone
  // (1 Hz) miss corners where the turn takes less than a second.
  const nlohmann::json tj = nlohmann::json::parse(trajectoryJson(r, world));
  for (const robot::Command& step : steps) {
    if (step.kind != robot::Command::Kind::kMove) continue;
    auto near = [&](double x, double y) { return std::hypot(x - step.x_m, y - step.y_m) < kLengthToleranceM; };
    EXPECT_TRUE(std::any_of(r.outputs.track.begin(), r.outputs.track.end(), [&](const TrackPoint& p) { return near(p.state.x_m, p.state.y_m); }))
        << step.x_m << ", " << step.y_m;
    EXPECT_TRUE(std::any_of(tj["path"].begin(), tj["path"].end(), [&](const auto& p) { return near(p[0], p[1]); }))
        << step.x_m << ", " << step.y_m;
  }
  // Every posture is a point of the track at its time, with its pitch.
  ASSERT_EQ(r.outputs.postures.size(), 8u);
  for (const ExecutedPosture& p : r.outputs.postures) {
    EXPECT_TRUE(std::any_of(r.outputs.track.begin(), r.outputs.track.end(), [&](const TrackPoint& q) {
      return q.t_s == p.t_s && std::abs(q.state.pitch_rad - p.state.pitch_rad) < kAngleToleranceRad;
    })) << p.t_s;
  }
}

TEST(Mission, ATourThroughAnObstacleIsRefusedNamingTheStep) {
  const SimWorld world = oneTargetWorld();
  const SpotParams spot;
  const GroundTruth truth = buildGroundTruth(world, spot, {});
  ScriptedTour tour({{robot::Command::Kind::kMove, 3, 6}, {robot::Command::Kind::kMove, 10, 6}});
  try {
    runMission(world, truth, spot, tour, {});
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("tour step 2"), std::string::npos) << e.what();
  }
}

// A mission's length is bounded by its options: absurd ones are refused naming the field,
// before any ground truth or scan is computed (`pose sim --scan-rate 1e9` used to run on).
TEST(Mission, OptionsThatWouldNotEndOrMeanNothingAreRefusedNamingTheField) {
  // What validate() says of the default options with one field changed.
  auto verdict = [](void (*change)(MissionOptions&)) {
    MissionOptions o;
    change(o);
    try {
      o.validate();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const auto npos = std::string::npos;
  EXPECT_EQ(verdict([](MissionOptions&) {}), "no error");
  EXPECT_NE(verdict([](MissionOptions& o) { o.scan_rate_hz = 1e9; }).find("scan_rate_hz"), npos);
  EXPECT_NE(verdict([](MissionOptions& o) { o.scan_rate_hz = 0; }).find("(0, 100]"), npos);
  EXPECT_EQ(verdict([](MissionOptions& o) { o.scan_rate_hz = MissionOptions::kMaxScanRateHz; }),
            "no error");
  EXPECT_NE(verdict([](MissionOptions& o) { o.time_limit_s = 1e300; }).find("time_limit_s"), npos);
  EXPECT_NE(verdict([](MissionOptions& o) { o.time_limit_s = std::nan(""); }).find("time_limit_s"),
            npos);
  EXPECT_NE(verdict([](MissionOptions& o) { o.sample_period_s = INFINITY; }).find("sample_period"),
            npos);
  EXPECT_NE(verdict([](MissionOptions& o) { o.start_jitter_m = -1; }).find("start_jitter_m"), npos);
  EXPECT_NE(verdict([](MissionOptions& o) { o.camera_period_s = -3; }).find("camera_period_s"), npos);
  EXPECT_NE(verdict([](MissionOptions& o) { o.lidar.channels = 100000000; }).find("channels"), npos);
  // A 100000 x 100000 panorama asked OpenCV for 30 GB at the first frame.
  EXPECT_NE(verdict([](MissionOptions& o) { o.panorama_width = o.panorama_height = 100000; })
                .find("MissionOptions panorama: width = 100000 (must lie in [2, 16384])"),
            npos);
  EXPECT_EQ(verdict([](MissionOptions& o) { o.panorama_width = o.panorama_height = 0; }), "no error");
  // runMission checks the same before its first scan.
  const SimWorld world = oneTargetWorld();
  const SpotParams spot;
  const GroundTruth truth = buildGroundTruth(world, spot, {});
  ScriptedTour tour({{robot::Command::Kind::kMove, 3, 6}});
  MissionOptions fast;
  fast.scan_rate_hz = 1e9;
  EXPECT_THROW(runMission(world, truth, spot, tour, fast), InvalidArgument);
}

TEST(GroundTruth, ANegativeRangeNoiseIsRefusedNotCountedAsNothingObservable) {
  GroundTruthOptions g;
  g.range_noise_std_m = -1;
  try {
    buildGroundTruth(oneTargetWorld(), SpotParams{}, g);
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("range_noise_std_m"), std::string::npos) << e.what();
  }
}

TEST(TourFiles, ParseAndRejectBadSteps) {
  const std::vector<robot::Command> steps =
      parseTour("steps:\n  - move: [1, 2]\n  - turn_deg: 90\n  - observe: {pitch_deg: -30, hold_s: 2}\n", "t.yaml");
  ASSERT_EQ(steps.size(), 3u);
  EXPECT_EQ(steps[2].kind, robot::Command::Kind::kObserve);
  EXPECT_NEAR(steps[2].pitch_rad, -30 * kDegToRad, 1e-12);
  auto message = [](const std::string& yaml) {
    try {
      parseTour(yaml, "t.yaml");
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("steps:\n  - move: [1]\n").find("t.yaml:2: step 1: 'move' must be [x, y]"), std::string::npos);
  EXPECT_NE(message("steps:\n  - jump: 3\n").find("unknown step 'jump'"), std::string::npos);
  EXPECT_NE(message("steps:\n  - observe: {pitch: 3}\n").find("unknown key 'pitch'"), std::string::npos);
  EXPECT_NE(message("nothing: 1\n").find("needs a 'steps' list"), std::string::npos);
  // Fuzz finding (libFuzzer, tour_file harness): a mapping as a step's name, or as an
  // observe key, escaped as yaml-cpp's untyped bad conversion.
  EXPECT_NE(message("steps:\n  - {pitch: -30}: 1\n").find("step 1: a step's name is not a plain word"),
            std::string::npos);
  EXPECT_NE(message("steps:\n  - observe: {{a: 1}: 2}\n").find("observe: a key is not a plain name"), std::string::npos);
}

}  // namespace
}  // namespace pose::sim

namespace pose::sim {
namespace {

TEST(SemanticMission, ATourAroundAForkliftGivesOneForkliftObject) {
  // Half a circle south of forklift_1 in factory_a (centre (7, 6)), looking at it with
  // level and pitched postures: one forklift object, centroid and box close to the truth,
  // and the sectors north of it never seen.
  const SimWorld world = buildWorld(loadBuiltinScene("factory_a"));
  const SpotParams spot;
  const GroundTruth truth = buildGroundTruth(world, spot, {});
  std::vector<robot::Command> steps;
  for (const double deg : {190.0, 225.0, 270.0, 315.0, 350.0}) {
    const double a = deg * kDegToRad;
    steps.push_back({robot::Command::Kind::kMove, 7 + 3.6 * std::cos(a), 6 + 3.6 * std::sin(a)});
    steps.push_back({robot::Command::Kind::kTurn, 0, 0, a + kPi});
    steps.push_back({robot::Command::Kind::kObserve, 0, 0, 0, 0.0, 0.0, 0.5});
    steps.push_back({robot::Command::Kind::kObserve, 0, 0, 0, -30 * kDegToRad, 0.0, 0.5});
  }
  ScriptedTour tour(steps);
  const MissionResult r = runMission(world, truth, spot, tour, {});
  ASSERT_NE(r.outputs.objects, nullptr);
  std::vector<const semantic::ObjectModel*> forklifts;
  for (const auto& o : r.outputs.objects->objects())
    if (world.class_names[o->classId()] == "forklift" && o->voxelCount() >= 20) forklifts.push_back(o.get());
  ASSERT_EQ(forklifts.size(), 1u);
  const semantic::ObjectModel& f = *forklifts[0];
  // Ground truth: the forklift's mesh box and the centroid of its visible surface S_o*.
  const ObjectSpec* spec = nullptr;
  for (const ObjectSpec& o : world.spec.objects)
    if (o.name == "forklift_1") spec = &o;
  ASSERT_NE(spec, nullptr);
  const AlignedBox3f mesh_box = spec->worldMesh().bounds();
  Vector3d truth_centroid = Vector3d::Zero();
  const TargetTruth* target = nullptr;
  for (const TargetTruth& t : truth.targets)
    if (t.name == "forklift_1") target = &t;
  ASSERT_NE(target, nullptr);
  for (const SurfaceVoxel& v : target->voxels) truth_centroid += (v.key.cast<double>().array() + 0.5).matrix() * 0.1;
  truth_centroid /= static_cast<double>(target->voxels.size());
  EXPECT_LT((f.centroid() - truth_centroid).head<2>().norm(), 0.2) << f.centroid().transpose() << " vs "
                                                                   << truth_centroid.transpose();
  const Vector3d model_size = f.box().sizes(), truth_size = mesh_box.sizes().cast<double>();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(model_size[i], truth_size[i], 0.1 * truth_size[i]) << "axis " << i;
  // Sectors around the centroid: the robot stayed south (190°..350°), sectors 4..7.
  for (int s = 0; s < 8; ++s) EXPECT_EQ(f.sectors()[static_cast<size_t>(s)].seen, s >= 4) << "sector " << s;
  // C_o comes from the object models: recount it independently from the final models (they
  // only grow, so the incremental tracker must agree exactly).
  size_t covered = 0, total = 0;
  for (const TargetTruth& t : truth.targets) {
    for (const SurfaceVoxel& v : t.voxels) {
      ++total;
      bool hit = false;
      for (const auto& o : r.outputs.objects->objects()) {
        if (o->classId() != t.class_id) continue;
        hit = hit || o->hasVoxel(v.key);
        for (int axis = 0; axis < 3; ++axis) {
          if (!(v.normal_axes & (1 << axis))) continue;
          for (int sgn : {-1, 1}) {
            map::VoxelKey k = v.key;
            k[axis] += sgn;
            hit = hit || o->hasVoxel(k);
          }
        }
      }
      covered += hit;
    }
  }
  EXPECT_NEAR(r.metrics.timeseries.back().c_o, static_cast<double>(covered) / static_cast<double>(total), 1e-12);
}

}  // namespace
}  // namespace pose::sim
