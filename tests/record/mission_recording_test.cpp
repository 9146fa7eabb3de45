// A short pose mission recorded to MCAP through the mission hooks: one message per scan,
// panorama, posture, metrics sample and planner event, at the mission's simulated times, in
// time order, the summary's counts matching; recording changes nothing of the mission. Also
// the viewpoint marks the recordings draw.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "common/sim_worlds.hpp"
#include "common/test_tmp.hpp"
#include "pose/core/error.hpp"
#include "pose/methods/methods.hpp"
#include "pose/record/mcap_reader.hpp"
#include "pose/record/mission_recorder.hpp"
#include "pose/sim/mission_output.hpp"
#include "pose/sim/viewpoint_marks.hpp"

namespace pose::record {
namespace {

namespace fs = std::filesystem;

struct Recorded {
  sim::MissionResult result;
  std::unique_ptr<methods::PlannerTour> tour;
  std::string metrics;  ///< metrics.json without compute
  fs::path mcap;
  MissionRecordingStats stats;
};

Recorded runPose(bool record) {
  static const sim::SimWorld world = test::oneTargetWorld();
  const sim::SpotParams spot = methods::builtinProfile(world.spec.profile).spot;
  const sim::GroundTruth truth = sim::buildGroundTruth(world, spot, {});
  sim::MissionOptions o;
  o.seed = 3;
  o.time_limit_s = 150.0;
  Recorded run;
  const methods::RunSettings settings;  // the offline provider
  run.tour = methods::makePlannerTour("pose", world, spot, o.seed, settings, /*use_environment=*/false);
  std::unique_ptr<MissionRecorder> recorder;
  sim::MissionHooks hooks;
  size_t progress_calls = 0;
  hooks.progress = [&](const sim::TimeSample&, double) { ++progress_calls; };
  if (record) {
    // One folder per test: ctest runs each test of this file as its own process, in parallel.
    const std::string test_name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    run.mcap = test::freshTmpDir("record_mission_" + test_name) / "mission.mcap";
    recorder = std::make_unique<MissionRecorder>(run.mcap, spot, world.class_names);
    hooks = recorder->hooks(hooks);
  }
  run.result = sim::runMission(world, truth, spot, *run.tour, o, hooks);
  EXPECT_EQ(progress_calls, run.result.metrics.timeseries.size());  // the inner hook still runs
  if (recorder) {
    recorder->finish(run.result);
    run.stats = recorder->stats();
  }
  nlohmann::json j = nlohmann::json::parse(sim::metricsJson(run.result, truth));
  j.erase("compute");
  run.metrics = j.dump();
  return run;
}

const Recorded& recorded() {
  static const Recorded r = runPose(true);
  return r;
}

std::vector<uint64_t> times(const std::vector<const McapMessage*>& ms) {
  std::vector<uint64_t> t;
  for (const McapMessage* m : ms) t.push_back(m->log_time_ns);
  return t;
}

uint64_t ns(double t_s) { return static_cast<uint64_t>(std::llround(t_s * 1e9)); }

TEST(MissionRecording, RecordingChangesNothingOfTheMission) {
  EXPECT_EQ(recorded().metrics, runPose(false).metrics);
}

TEST(MissionRecording, OneMessagePerScanPanoramaPostureSampleAndEvent) {
  const sim::MissionResult& r = recorded().result;
  ASSERT_GT(r.metrics.n_post, 0);  // the run exercises postures
  const McapContents c = readMcap(recorded().mcap);
  EXPECT_EQ(c.messagesOn("/lidar/points").size(), r.compute.scans);
  EXPECT_EQ(c.messagesOn("/camera/panorama").size(), r.metrics.frames);
  EXPECT_EQ(c.messagesOn("/tf").size(), 2 * r.compute.scans + r.metrics.frames);  // body and LiDAR per scan, camera per frame
  EXPECT_EQ(c.messagesOn("/coverage").size(), r.metrics.timeseries.size());
  EXPECT_EQ(c.messagesOn("/planner/events").size(), r.outputs.events.size());
  EXPECT_GT(c.messagesOn("/objects").size(), 0u);
  EXPECT_GT(c.messagesOn("/planner/viewpoints").size(), 0u);
  // Postures at their simulated times, scans at the mission's scan times.
  std::vector<uint64_t> posture_times;
  for (const sim::ExecutedPosture& p : r.outputs.postures) posture_times.push_back(ns(p.t_s));
  EXPECT_EQ(times(c.messagesOn("/robot/posture")), posture_times);
  for (const char* topic : {"/lidar/points", "/camera/panorama", "/robot/posture", "/coverage", "/tf"}) {
    const std::vector<uint64_t> t = times(c.messagesOn(topic));
    EXPECT_TRUE(std::is_sorted(t.begin(), t.end())) << topic;
  }
  EXPECT_EQ(times(c.messagesOn("/coverage")).back(), ns(r.metrics.timeseries.back().t_s));
  // Every point of every scan is in the clouds.
  size_t points = 0;
  for (const McapMessage* m : c.messagesOn("/lidar/points")) {
    const nlohmann::json j = nlohmann::json::parse(m->data);
    const std::string b64 = j["data"];
    const size_t pad = b64.empty() ? 0 : (b64.back() == '=') + (b64.size() > 1 && b64[b64.size() - 2] == '=');
    const size_t n = b64.size() / 4 * 3 - pad;
    ASSERT_EQ(n % 12, 0u);
    points += n / 12;
    EXPECT_EQ(j["frame_id"], "world");
  }
  EXPECT_EQ(points, r.compute.points);
}

TEST(MissionRecording, SummaryCountsMatchTheMessages) {
  const McapContents c = readMcap(recorded().mcap);
  ASSERT_TRUE(c.statistics);
  EXPECT_EQ(c.statistics->message_count, c.messages.size());
  EXPECT_EQ(c.statistics->message_count, recorded().stats.file.messages);
  for (const auto& [id, ch] : c.channels) {
    const auto it = c.statistics->channel_message_counts.find(id);
    ASSERT_NE(it, c.statistics->channel_message_counts.end()) << ch.topic;
    EXPECT_EQ(it->second, c.messagesOn(ch.topic).size()) << ch.topic;
    EXPECT_EQ(it->second, recorded().stats.messages.at(ch.topic)) << ch.topic;
    EXPECT_EQ(ch.message_encoding, "json");
    EXPECT_EQ(c.schemas.at(ch.schema_id).encoding, "jsonschema");
  }
  EXPECT_EQ(c.schemas.at(c.channel("/lidar/points")->schema_id).name, "foxglove.PointCloud");
  EXPECT_EQ(c.schemas.at(c.channel("/camera/panorama")->schema_id).name, "foxglove.CompressedImage");
  EXPECT_EQ(c.schemas.at(c.channel("/tf")->schema_id).name, "foxglove.FrameTransform");
  EXPECT_EQ(c.schemas.at(c.channel("/objects")->schema_id).name, "foxglove.SceneUpdate");
  EXPECT_EQ(c.schemas.at(c.channel("/planner/events")->schema_id).name, "foxglove.Log");
  EXPECT_EQ(c.chunk_indexes.size(), c.chunks);
}

TEST(MissionRecording, TruncatedRecordingIsReported) {
  std::ifstream in(recorded().mcap, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string bytes = ss.str();
  for (const size_t n : {bytes.size() - 1, bytes.size() - 30, bytes.size() / 2, size_t{100}, size_t{5}}) {
    EXPECT_THROW(parseMcap(std::string_view(bytes).substr(0, n), "cut"), FormatError) << n;
  }
}

TEST(ViewpointMarks, VisitsAndVerdictsOfThePlanner) {
  const Recorded& run = recorded();
  const std::vector<sim::ViewpointMark> marks = sim::viewpointMarks(run.result.outputs.events);
  const size_t visits = static_cast<size_t>(std::count_if(marks.begin(), marks.end(), [](const sim::ViewpointMark& m) {
    return m.status == sim::ViewpointMark::Status::kVisited;
  }));
  EXPECT_EQ(visits, run.tour->executor().visitedSemanticViewpoints());
  const std::vector<sim::ViewpointMark> last = sim::finalViewpointMarks(marks);
  EXPECT_TRUE(std::any_of(last.begin(), last.end(),
                          [](const sim::ViewpointMark& m) { return m.status == sim::ViewpointMark::Status::kPruned; }));
  EXPECT_TRUE(std::any_of(last.begin(), last.end(),
                          [](const sim::ViewpointMark& m) { return m.status == sim::ViewpointMark::Status::kKept; }));
  EXPECT_LE(last.size(), marks.size());
}

TEST(ViewpointMarks, ParsesTheLogLines) {
  const std::vector<sim::ViewpointMark> m = sim::viewpointMarks(
      {{1.5, "vlm object 3 verdict: keeps 4 (8.3, -8.6); prunes 1 (9.9, 7.0), 22 (0.5, 1.0)"},
       {2.0, "plan (period): next semantic viewpoint (object 3, sector 2) at (1.0, 2.0), tour of 4 viewpoints"},
       {9.0, "observed from semantic viewpoint (object 3, sector 2) at (8.3, -8.6)"},
       {9.5, "vlm object 4 verdict: keeps none; prunes none"}});
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[0].candidate, 4);
  EXPECT_DOUBLE_EQ(m[0].y_m, -8.6);
  EXPECT_EQ(m[0].status, sim::ViewpointMark::Status::kKept);
  EXPECT_EQ(m[2].candidate, 22);
  EXPECT_EQ(m[2].status, sim::ViewpointMark::Status::kPruned);
  EXPECT_EQ(m[3].status, sim::ViewpointMark::Status::kVisited);
  EXPECT_EQ(m[3].sector, 2);
  EXPECT_DOUBLE_EQ(m[3].t_s, 9.0);
}

}  // namespace
}  // namespace pose::record
