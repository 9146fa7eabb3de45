// Recordings through the server: a session opened with record_mcap is written to
// <state-dir>/recordings/<session>.mcap (every frame it maps, its objects, its planner's events
// when it closes), and the robot records its own side with the mission hooks; both files read
// back with one message per frame. A server without a state folder refuses the request.
#include <gtest/gtest.h>

#include "common/sim_worlds.hpp"
#include "common/test_tmp.hpp"
#include "pose/client/sim_robot.hpp"
#include "pose/methods/methods.hpp"
#include "pose/record/mcap_reader.hpp"
#include "pose/record/mission_recorder.hpp"
#include "service/test_server.hpp"

namespace pose::test {
namespace {

namespace fs = std::filesystem;

TEST(SessionRecording, ServerAndRobotRecordTheSameFrames) {
  const sim::SimWorld world = oneTargetWorld();
  const sim::SpotParams spot = methods::builtinProfile(world.spec.profile).spot;
  const sim::GroundTruth truth = sim::buildGroundTruth(world, spot, {});
  sim::MissionOptions o;
  o.seed = 2;
  o.time_limit_s = 100.0;
  const fs::path state = freshTmpDir("service_recording_state");
  service::ServerOptions so;
  so.state_dir = state;
  TestServer ts(so);
  client::RobotClient rpc(ts.clientOptions());
  v1::OpenSessionRequest open = client::openRequestFor(world, "rec-robot", "pose", o.seed, o, "geometric");
  open.set_record_mcap(true);
  const v1::Session session = rpc.open(open);
  const fs::path server_file = session.recording_path();
  EXPECT_EQ(server_file, state / "recordings" / (session.session_id() + ".mcap"));

  client::RemoteTour remote(rpc, "pose", spot, world.class_names);
  const fs::path robot_file = freshTmpDir("service_recording_robot") / "mission.mcap";
  record::MissionRecorder robot(robot_file, spot, world.class_names);
  sim::MissionHooks hooks;
  hooks.on_frame = remote.frameHook();
  const sim::MissionResult r = sim::runMission(world, truth, spot, remote, o, robot.hooks(hooks));
  robot.finish(r);
  EXPECT_EQ(rpc.finishStream().frames_accepted(), r.compute.scans);
  rpc.close(false);  // the server finishes its recording here

  const record::McapContents server_side = record::readMcap(server_file);
  const record::McapContents robot_side = record::readMcap(robot_file);
  for (const record::McapContents* c : {&server_side, &robot_side}) {
    EXPECT_EQ(c->messagesOn("/lidar/points").size(), r.compute.scans);
    EXPECT_EQ(c->messagesOn("/camera/panorama").size(), r.metrics.frames);
    EXPECT_EQ(c->messagesOn("/planner/events").size(), r.outputs.events.size());
    EXPECT_GT(c->messagesOn("/objects").size(), 0u);
  }
  // The server sees body poses and sensor frames as the robot sent them: one body pose and
  // one LiDAR frame per scan, one camera frame per panorama, like the robot's own file.
  EXPECT_EQ(server_side.messagesOn("/tf").size(), robot_side.messagesOn("/tf").size());
  EXPECT_EQ(robot_side.messagesOn("/robot/posture").size(), r.outputs.postures.size());
  EXPECT_TRUE(server_side.messagesOn("/robot/posture").empty());  // postures are the robot's to record
  // Same clouds, byte for byte (the wire carries float32 world-frame points).
  const auto a = server_side.messagesOn("/lidar/points"), b = robot_side.messagesOn("/lidar/points");
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k]->log_time_ns, b[k]->log_time_ns) << k;
    ASSERT_EQ(a[k]->data, b[k]->data) << k;
  }
}

TEST(SessionRecording, RefusedWithoutAStateFolder) {
  TestServer ts;  // no state_dir
  auto stub = v1::Sessions::NewStub(grpc::CreateChannel(ts.target, grpc::InsecureChannelCredentials()));
  v1::OpenSessionRequest open = openRequest("no-state");
  open.set_record_mcap(true);
  grpc::ClientContext ctx;
  v1::Session session;
  const grpc::Status status = stub->OpenSession(&ctx, open, &session);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(status.error_message().find("record_mcap"), std::string::npos) << status.error_message();
}

}  // namespace
}  // namespace pose::test
