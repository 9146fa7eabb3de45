// Missions through the server: the same metrics.json as in-process, a server killed with
// SIGTERM mid-mission that resumes its session's map, and a recorded folder replayed.
#include <gtest/gtest.h>


#include <chrono>
#include <fstream>

#include <nlohmann/json.hpp>

#include "common/sim_worlds.hpp"
#include "common/test_tmp.hpp"
#include "pose/client/server_process.hpp"
#include "pose/client/sim_robot.hpp"
#include "pose/map/map_snapshot.hpp"
#include "pose/methods/methods.hpp"
#include "pose/sim/mission_output.hpp"
#include "service/test_server.hpp"

namespace pose::test {
namespace {

namespace fs = std::filesystem;

std::string metricsWithoutCompute(const sim::MissionResult& r, const sim::GroundTruth& truth) {
  nlohmann::json j = nlohmann::json::parse(sim::metricsJson(r, truth));
  j.erase("compute");
  return j.dump(1);
}

TEST(MissionThroughServer, SameMetricsAsInProcessForTheSameSeed) {
  const sim::SimWorld world = oneTargetWorld();
  const sim::SpotParams spot = methods::builtinProfile(world.spec.profile).spot;
  const sim::GroundTruth truth = sim::buildGroundTruth(world, spot, {});
  sim::MissionOptions o;
  o.seed = 2;
  o.time_limit_s = 300.0;
  o.start_jitter_m = 0.5;
  o.lidar.range_noise_std_m = 0.02;

  const methods::RunSettings run;  // the offline provider
  auto local = methods::makePlannerTour("pose", world, spot, o.seed, run, /*use_environment=*/false);
  const sim::MissionResult in_process = sim::runMission(world, truth, spot, *local, o);

  const fs::path state = freshTmpDir("service_equality_state");
  service::ServerOptions so;
  so.state_dir = state;
  TestServer ts(so);
  client::RobotClient rpc(ts.clientOptions());
  rpc.open(client::openRequestFor(world, "sim-robot", "pose", o.seed, o, "geometric"));
  client::RemoteTour remote(rpc, "pose", spot, world.class_names);
  sim::MissionHooks hooks;
  hooks.on_frame = remote.frameHook();
  const sim::MissionResult through = sim::runMission(world, truth, spot, remote, o, hooks);
  const v1::StreamSummary summary = rpc.finishStream();
  EXPECT_EQ(summary.frames_rejected(), 0u);
  EXPECT_EQ(summary.frames_accepted(), through.compute.scans);

  EXPECT_GT(in_process.metrics.n_post, 0);  // the run exercises postures and the VLM sessions
  ASSERT_TRUE(in_process.metrics.vlm.has_value());
  EXPECT_GT(in_process.metrics.vlm->consults, 0u);
  EXPECT_EQ(metricsWithoutCompute(through, truth), metricsWithoutCompute(in_process, truth));
  // The server's map is the robot's evaluator map, voxel for voxel.
  const v1::MapExport exported = rpc.exportMap(true, false, true);
  EXPECT_EQ(exported.snapshot(), map::encodeSnapshot(*through.outputs.map));

  // ReportArrival for the target the server modelled, from where the robot stopped: the
  // posture of eq. (4), aim-aligned for pose.
  const nlohmann::json objects = nlohmann::json::parse(exported.objects_json());
  uint32_t target = 0;
  size_t most = 0;
  for (const auto& obj : objects["objects"]) {
    if (obj["class"] == "machine" && obj["voxels"].get<size_t>() > most) {
      most = obj["voxels"].get<size_t>();
      target = obj["id"].get<uint32_t>();
    }
  }
  ASSERT_GT(most, 0u) << exported.objects_json().substr(0, 400);
  v1::ArrivalReport arrival;
  arrival.set_object_id(target);
  *arrival.mutable_body_pose() = wire::toWire(sim::bodyPose(through.outputs.path.back(), spot));
  const v1::PostureCommand posture = rpc.reportArrival(arrival);
  EXPECT_GT(posture.hold_s(), 0.0);
  EXPECT_FALSE(posture.reason().empty());
  if (posture.tilt()) {
    EXPECT_NE(posture.reason().find("aim-aligned"), std::string::npos) << posture.reason();
  }

  // Closed with a snapshot and reopened: the occupancy map and the object models are back.
  rpc.close(/*save_snapshot=*/true);
  {
    std::ifstream manifest(state / "robots" / "sim-robot" / "session.json");
    const nlohmann::json m = nlohmann::json::parse(manifest);
    ASSERT_TRUE(m.contains("objects_file")) << m.dump();
    EXPECT_TRUE(fs::exists(state / "robots" / "sim-robot" / m["objects_file"].get<std::string>()));
  }
  client::RobotClient again(ts.clientOptions());
  v1::OpenSessionRequest reopen = client::openRequestFor(world, "sim-robot", "pose", o.seed, o, "geometric");
  reopen.set_resume(true);
  EXPECT_TRUE(again.open(reopen).resumed());
  const v1::MapExport resumed = again.exportMap(true, false, true);
  EXPECT_EQ(resumed.snapshot(), exported.snapshot());
  EXPECT_EQ(resumed.objects_json(), exported.objects_json());
}

TEST(MissionThroughServer, SigtermSavesTheMapAndARestartedServerResumesIt) {
  const fs::path dir = freshTmpDir("service_restart");
  const fs::path state = dir / "state";
  fs::create_directories(state);
  std::string before;
  {
    client::ServerProcess server(POSE_BINARY, dir, state, /*grace_s=*/1.0);
    ASSERT_GT(server.port(), 0);
    client::RobotClient c(server.clientOptions());
    ASSERT_TRUE(c.waitForConnected(10));
    c.open(openRequest("survivor"));
    for (int k = 0; k < 3; ++k) {
      v1::SensorFrame f = wallFrame(k);
      f.mutable_cloud()->mutable_sensor_pose()->mutable_position()->set_y(4.0 + k);  // three viewpoints
      c.send(f);
    }
    v1::BodyState at;
    at.set_x(1.0);
    at.set_y(5.0);
    (void)c.next(3.0, at, false);  // mid-mission: all three frames are mapped
    before = c.exportMap(true, false, false).snapshot();
    EXPECT_EQ(server.stop(), 0);  // SIGTERM while the session (and its stream) is open
  }
  EXPECT_TRUE(fs::exists(state / "robots" / "survivor" / "session.json"));
  client::ServerProcess again(POSE_BINARY, dir, state, /*grace_s=*/1.0);
  ASSERT_GT(again.port(), 0);
  client::RobotClient c(again.clientOptions());
  ASSERT_TRUE(c.waitForConnected(10));
  v1::OpenSessionRequest r = openRequest("survivor");
  r.set_resume(true);
  const v1::Session s = c.open(r);
  EXPECT_TRUE(s.resumed());
  EXPECT_EQ(s.frames(), 3u);
  EXPECT_EQ(c.framesSent(), 3u);
  EXPECT_EQ(c.exportMap(true, false, false).snapshot(), before);
  // The resumed session goes on planning from the restored map.
  v1::BodyState at;
  at.set_x(1.0);
  at.set_y(5.0);
  EXPECT_NE(c.next(4.0, at, false).kind(), v1::RobotCommand::DONE);
  EXPECT_EQ(again.stop(), 0);
}

TEST(Replay, ARecordedFolderRebuildsTheSameMap) {
  const fs::path dir = freshTmpDir("service_replay");
  TestServer ts;
  client::RobotClient live(ts.clientOptions());
  const v1::OpenSessionRequest open = openRequest("recorder");
  live.open(open);
  {
    client::FrameRecorder rec(dir / "rec", open);
    for (int k = 0; k < 4; ++k) {
      v1::SensorFrame f = wallFrame(k);
      f.mutable_cloud()->mutable_sensor_pose()->mutable_position()->set_x(0.5 + 0.5 * k);
      rec.write(f);
      live.send(f);
    }
    EXPECT_EQ(rec.frames(), 4u);
  }
  live.finishStream();
  client::RobotClient replayer(ts.clientOptions());
  const client::ReplayResult r = client::replayRecording(replayer, dir / "rec", "replayer");
  EXPECT_EQ(r.frames_read, 4u);
  EXPECT_EQ(r.summary.frames_accepted(), 4u);
  EXPECT_EQ(replayer.exportMap(true, false, false).snapshot(), live.exportMap(true, false, false).snapshot());

  // A truncated recording is named, with the frame where it breaks.
  std::string bytes;
  {
    std::ifstream in(dir / "rec" / "frames.pb", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  std::ofstream(dir / "rec" / "frames.pb", std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() - 50);
  client::RobotClient third(ts.clientOptions());
  try {
    client::replayRecording(third, dir / "rec", "third");
    ADD_FAILURE() << "truncated recording replayed";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 3"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pose::test
