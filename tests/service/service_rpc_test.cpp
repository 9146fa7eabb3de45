// Every RPC of pose.v1 on loopback: the happy path, and bad input answered with the right
// code and a readable reason while the server keeps serving.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>

#include <grpcpp/generic/generic_stub.h>
#include <opencv2/core.hpp>

#include "pose/map/map_snapshot.hpp"
#include "service/test_server.hpp"

namespace pose::test {
namespace {

using client::RobotClient;
using client::RpcError;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

v1::CastRaysRequest raysAt(const std::string& session, const std::vector<wire::Ray>& rays) {
  v1::CastRaysRequest r;
  r.mutable_map()->set_session_id(session);
  r.set_rays(wire::encodeRays(rays));
  r.set_max_range_m(8.0);
  return r;
}

TEST(Sessions, OpenListCloseAndRefusals) {
  TestServer ts;
  RobotClient c(ts.clientOptions());
  const v1::Session s = c.open(openRequest("alpha"));
  EXPECT_EQ(s.robot_name(), "alpha");
  EXPECT_EQ(s.method(), "sedem");
  EXPECT_FALSE(s.resumed());

  RobotClient other(ts.clientOptions());
  expectRpcError([&] { other.open(openRequest("alpha")); }, grpc::StatusCode::ALREADY_EXISTS, "already has");
  expectRpcError([&] { other.open(openRequest("")); }, grpc::StatusCode::INVALID_ARGUMENT, "robot_name");
  expectRpcError([&] { other.open(openRequest("bad name!")); }, grpc::StatusCode::INVALID_ARGUMENT, "robot_name");
  expectRpcError([&] { other.open(openRequest("beta", "teleport")); }, grpc::StatusCode::INVALID_ARGUMENT,
                 "method 'teleport'");
  v1::OpenSessionRequest no_bounds = openRequest("beta");
  no_bounds.clear_exploration_bounds();
  expectRpcError([&] { other.open(no_bounds); }, grpc::StatusCode::INVALID_ARGUMENT, "exploration_bounds");
  v1::OpenSessionRequest nan_bounds = openRequest("beta");
  nan_bounds.mutable_exploration_bounds()->mutable_max()->set_x(kNaN);
  expectRpcError([&] { other.open(nan_bounds); }, grpc::StatusCode::INVALID_ARGUMENT, "exploration_bounds.max.x");
  v1::OpenSessionRequest stranger = openRequest("beta");
  stranger.add_target_classes("unicorn");
  expectRpcError([&] { other.open(stranger); }, grpc::StatusCode::INVALID_ARGUMENT, "'unicorn'");
  v1::OpenSessionRequest profile = openRequest("beta");
  profile.set_profile("moon");
  expectRpcError([&] { other.open(profile); }, grpc::StatusCode::INVALID_ARGUMENT, "profile 'moon'");

  // The server still serves, and the refused opens left nothing behind.
  const v1::Session b = other.open(openRequest("beta"));
  grpc::ClientContext ctx;
  v1::ListSessionsResponse list;
  ASSERT_TRUE(v1::Sessions::NewStub(c.channel())->ListSessions(&ctx, {}, &list).ok());
  EXPECT_EQ(list.sessions_size(), 2);
  other.close(false);
  c.close(false);
  expectRpcError([&] { c.close(false); }, grpc::StatusCode::NOT_FOUND, "no open session");
}

TEST(Sensors, BadFramesAreRejectedWithReasonsAndGoodOnesKept) {
  TestServer ts;
  RobotClient c(ts.clientOptions());
  c.open(openRequest("robot"));
  c.send(wallFrame(0.0));  // good
  v1::SensorFrame truncated = wallFrame(1.0);
  truncated.mutable_cloud()->mutable_data()->resize(100);
  c.send(truncated);
  v1::SensorFrame empty = wallFrame(1.0);
  empty.mutable_cloud()->clear_data();
  c.send(empty);
  v1::SensorFrame nan_pose = wallFrame(1.0);
  nan_pose.mutable_body_pose()->mutable_position()->set_x(kNaN);
  c.send(nan_pose);
  v1::SensorFrame wrong_type = wallFrame(1.0);
  wrong_type.mutable_cloud()->mutable_fields(0)->set_type(v1::PointField::INT8);
  c.send(wrong_type);
  v1::SensorFrame no_y = wallFrame(1.0);
  no_y.mutable_cloud()->mutable_fields(1)->set_name("intensity");
  c.send(no_y);
  v1::SensorFrame bad_png = wallFrame(1.0);
  v1::Image* im = bad_png.add_images();
  im->set_encoding(v1::Image::PNG);
  im->set_data("not a png");
  im->set_width(1024);
  im->set_height(512);
  c.send(bad_png);
  v1::SensorFrame size_lie = wallFrame(1.0);  // a small PNG that claims the panorama's size
  wire::encodePng(cv::Mat(16, 16, CV_8UC3, cv::Scalar(1, 2, 3)), size_lie.add_images());
  size_lie.mutable_images(0)->set_width(1024);
  size_lie.mutable_images(0)->set_height(512);
  c.send(size_lie);
  v1::SensorFrame nan_point = wallFrame(1.0);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan_point.mutable_cloud()->mutable_data()->data() + 12 * 7 + 4, &nan, 4);
  c.send(nan_point);
  c.send(wallFrame(2.0));  // good again
  const v1::StreamSummary s = c.finishStream();
  EXPECT_EQ(s.frames_accepted(), 2u);
  EXPECT_EQ(s.frames_rejected(), 8u);
  ASSERT_EQ(s.rejections_size(), 8);
  EXPECT_NE(s.rejections(0).find("frame 1: cloud.data has 100 bytes"), std::string::npos) << s.rejections(0);
  EXPECT_NE(s.rejections(1).find("cloud.data has 0 bytes"), std::string::npos) << s.rejections(1);
  EXPECT_NE(s.rejections(2).find("body_pose.position.x is not finite"), std::string::npos) << s.rejections(2);
  EXPECT_NE(s.rejections(3).find("must be FLOAT32 or FLOAT64"), std::string::npos) << s.rejections(3);
  EXPECT_NE(s.rejections(4).find("no 'y' field"), std::string::npos) << s.rejections(4);
  EXPECT_NE(s.rejections(5).find("images[0].data is not a PNG"), std::string::npos) << s.rejections(5);
  EXPECT_NE(s.rejections(6).find("the PNG is 16 x 16, not the declared 1024 x 512"), std::string::npos)
      << s.rejections(6);
  EXPECT_NE(s.rejections(7).find("point 7 has a non-finite y"), std::string::npos) << s.rejections(7);
  EXPECT_EQ(s.points_inserted(), 1600u);
  EXPECT_GT(c.exportMap(false, false, false).occupied_voxels(), 700u);  // the two good frames are mapped

  // A stream naming an unknown session ends with NOT_FOUND.
  RobotClient stranger(ts.clientOptions());
  v1::SensorFrame f = wallFrame();
  f.set_session_id("nobody-7");
  try {
    stranger.send(f);
    stranger.finishStream();
    ADD_FAILURE() << "stream to an unknown session succeeded";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::NOT_FOUND) << e.what();
  }
}

TEST(Queries, CastRaysOnSessionAndSnapshotAndBadRays) {
  TestServer ts;
  RobotClient c(ts.clientOptions());
  c.open(openRequest("caster"));
  c.send(wallFrame());
  c.finishStream();
  const std::vector<wire::Ray> rays = {{Vector3d(1, 5, 1), Vector3d(1, 0, 0)}, {Vector3d(1, 5, 1), Vector3d(-1, 0, 0)}};
  const v1::CastRaysResponse r = c.castRays(raysAt(c.sessionId(), rays));
  ASSERT_EQ(r.outcomes_size(), 2);
  EXPECT_EQ(r.outcomes(0), v1::CastRaysResponse::OCCUPIED);
  EXPECT_NEAR(r.distances_m(0), 4.0, 1e-4);
  EXPECT_EQ(r.outcomes(1), v1::CastRaysResponse::NO_HIT);
  int32_t key[3];
  std::memcpy(key, r.keys().data(), 12);
  EXPECT_EQ(key[0], 50);

  // The same query on the exported snapshot, without a session.
  v1::CastRaysRequest snap = raysAt("", rays);
  snap.mutable_map()->set_snapshot(c.exportMap(true, false, false).snapshot());
  EXPECT_EQ(c.castRays(snap).SerializeAsString(), r.SerializeAsString());

  v1::CastRaysRequest odd = raysAt(c.sessionId(), rays);
  odd.mutable_rays()->resize(30);
  expectRpcError([&] { c.castRays(odd); }, grpc::StatusCode::INVALID_ARGUMENT, "not a multiple of 24");
  expectRpcError([&] { c.castRays(raysAt(c.sessionId(), {{Vector3d(kNaN, 0, 0), Vector3d(1, 0, 0)}})); },
                 grpc::StatusCode::INVALID_ARGUMENT, "ray 0 has a non-finite value");
  expectRpcError([&] { c.castRays(raysAt(c.sessionId(), {{Vector3d(1, 5, 1), Vector3d(0, 0, 0)}})); },
                 grpc::StatusCode::INVALID_ARGUMENT, "zero direction");
  expectRpcError([&] { c.castRays(raysAt("ghost-1", rays)); }, grpc::StatusCode::NOT_FOUND, "ghost-1");
  v1::CastRaysRequest no_map = raysAt("", rays);
  no_map.clear_map();
  expectRpcError([&] { c.castRays(no_map); }, grpc::StatusCode::INVALID_ARGUMENT, "set session_id or snapshot");
  v1::CastRaysRequest junk = raysAt("", rays);
  junk.mutable_map()->set_snapshot("POSEOMAPjunk");
  expectRpcError([&] { c.castRays(junk); }, grpc::StatusCode::INVALID_ARGUMENT, "map.snapshot");
  v1::CastRaysRequest neg = raysAt(c.sessionId(), rays);
  neg.set_max_range_m(-1);
  expectRpcError([&] { c.castRays(neg); }, grpc::StatusCode::INVALID_ARGUMENT, "max_range_m");
  neg.set_max_range_m(1e9);  // a small request must not buy unbounded work
  expectRpcError([&] { c.castRays(neg); }, grpc::StatusCode::INVALID_ARGUMENT, "must be in [0, 200");
  EXPECT_EQ(c.castRays(raysAt(c.sessionId(), rays)).outcomes(0), v1::CastRaysResponse::OCCUPIED);  // still serving
}

TEST(Queries, PostureGridNeedsCandidatesAndAnswersTheGrid) {
  TestServer ts;
  RobotClient c(ts.clientOptions());
  c.open(openRequest("tilter"));
  c.send(wallFrame());
  c.finishStream();
  v1::PostureGridRequest r;
  r.mutable_map()->set_session_id(c.sessionId());
  expectRpcError([&] { c.evaluatePostureGrid(r); }, grpc::StatusCode::INVALID_ARGUMENT, "at least one candidate");
  v1::PostureQuery* q = r.add_queries();
  *q->mutable_sensor() = wire::toWire(Vector3d(3, 5, 0.7));
  q->set_yaw(0.0);
  *q->mutable_object_box() = wire::toWire(AlignedBox3d(Vector3d(5.5, 4, 0), Vector3d(6.5, 6, 2.5)));
  const v1::PostureGridResponse g = c.evaluatePostureGrid(r);
  ASSERT_EQ(g.results_size(), 1);
  EXPECT_EQ(g.results(0).gains_size(), 15);  // 5 pitches x 3 rolls
  r.mutable_queries(0)->mutable_sensor()->set_z(kNaN);
  expectRpcError([&] { c.evaluatePostureGrid(r); }, grpc::StatusCode::INVALID_ARGUMENT, "queries[0].sensor.z");
  r.mutable_queries(0)->mutable_sensor()->set_z(0.7);
  r.mutable_options()->add_pitches_deg(120);
  expectRpcError([&] { c.evaluatePostureGrid(r); }, grpc::StatusCode::INVALID_ARGUMENT, "pitches_deg");
  r.mutable_options()->clear_pitches_deg();
  r.mutable_options()->set_range_m(1e6);
  expectRpcError([&] { c.evaluatePostureGrid(r); }, grpc::StatusCode::INVALID_ARGUMENT, "range_m");
}

TEST(Queries, SolveTspExactAndBadCosts) {
  TestServer ts;
  RobotClient c(ts.clientOptions());
  // Square 0-1-2-3 with a centre 4: the optimum visits the centre between two corners.
  const std::vector<Eigen::Vector2d> p = {{0, 0}, {3, 0}, {3, 4}, {0, 4}, {1.5, 2}};
  v1::SolveTspRequest r;
  r.set_n(5);
  for (const auto& a : p)
    for (const auto& b : p) r.add_costs((a - b).norm());
  const v1::SolveTspResponse s = c.solveTsp(r);
  EXPECT_TRUE(s.proven_optimal());
  EXPECT_NEAR(s.cost(), 15.0, 1e-9) << s.DebugString();
  EXPECT_EQ(s.order_size(), 5);

  v1::SolveTspRequest nan = r;
  nan.set_costs(7, kNaN);
  expectRpcError([&] { c.solveTsp(nan); }, grpc::StatusCode::INVALID_ARGUMENT, "cost(1, 2) = nan");
  v1::SolveTspRequest short_costs = r;
  short_costs.mutable_costs()->RemoveLast();
  expectRpcError([&] { c.solveTsp(short_costs); }, grpc::StatusCode::INVALID_ARGUMENT, "costs has 24 values");
  v1::SolveTspRequest bad_start = r;
  bad_start.set_start(9);
  expectRpcError([&] { c.solveTsp(bad_start); }, grpc::StatusCode::INVALID_ARGUMENT, "9");
  EXPECT_TRUE(c.solveTsp(r).proven_optimal());

  // An unbounded search under a call deadline: the server stops the search in time and
  // answers with its best tour (not DEADLINE_EXCEEDED).
  v1::SolveTspRequest big;
  big.set_n(300);
  for (int i = 0; i < 300; ++i)
    for (int j = 0; j < 300; ++j) big.add_costs(i == j ? 0.0 : 1.0 + ((i * 7919 + j * 104729) % 1000));
  big.set_max_iterations(1000000);  // the server's cap (max-tsp-iterations); far beyond 3 s
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(3));
  v1::SolveTspResponse out;
  const grpc::Status st = v1::Queries::NewStub(c.channel())->SolveTsp(&ctx, big, &out);
  EXPECT_TRUE(st.ok()) << st.error_code() << " " << st.error_message();
  EXPECT_EQ(out.order_size(), 300);
}

TEST(Planner, CommandsToursArrivalsAndExports) {
  service::ServerOptions o;
  o.frame_wait_s = 0.3;
  TestServer ts(o);
  RobotClient c(ts.clientOptions());
  c.open(openRequest("planner"));
  c.send(wallFrame());
  v1::BodyState at;
  at.set_x(1.0);
  at.set_y(5.0);
  // The first commands look around (capture, turn); a tour follows from the mapped frame.
  v1::RobotCommand cmd;
  for (int k = 0; k < 6 && cmd.tour_version() == 0; ++k) {
    cmd = c.next(static_cast<double>(k), at, false);  // waits for the frame, then plans
    ASSERT_NE(cmd.kind(), v1::RobotCommand::DONE) << cmd.DebugString();
  }
  EXPECT_GE(cmd.tour_version(), 1u);
  const v1::Tour tour = c.tour();
  EXPECT_EQ(tour.version(), cmd.tour_version());
  EXPECT_GT(tour.viewpoints_size(), 0);
  EXPECT_GT(c.report().cycle_ms_size(), 0);

  // WatchTour: the current tour comes first.
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
    v1::WatchTourRequest w;
    w.set_session_id(c.sessionId());
    auto reader = v1::Planner::NewStub(c.channel())->WatchTour(&ctx, w);
    v1::Tour first;
    ASSERT_TRUE(reader->Read(&first));
    EXPECT_EQ(first.version(), tour.version());
    // A later planning cycle is pushed to the watcher.
    for (int k = 0; k < 20 && c.tour().version() == first.version(); ++k) {
      (void)c.next(10.0 + k, at, false);
    }
    ASSERT_GT(c.tour().version(), first.version());
    v1::Tour later;
    ASSERT_TRUE(reader->Read(&later));
    EXPECT_GT(later.version(), first.version());
    ctx.TryCancel();
    (void)reader->Finish();
  }

  v1::BodyState nan_state = at;
  nan_state.set_yaw(kNaN);
  expectRpcError([&] { c.next(1.0, nan_state, false); }, grpc::StatusCode::INVALID_ARGUMENT, "state.yaw");
  expectRpcError([&] { c.next(kNaN, at, false); }, grpc::StatusCode::INVALID_ARGUMENT, "mission_time_s");

  v1::ArrivalReport arrival;
  arrival.set_object_id(42);
  *arrival.mutable_body_pose() = wire::toWire(Isometry3d::Identity());
  expectRpcError([&] { c.reportArrival(arrival); }, grpc::StatusCode::NOT_FOUND, "object 42");
  arrival.mutable_body_pose()->mutable_orientation()->set_w(3.0);
  expectRpcError([&] { c.reportArrival(arrival); }, grpc::StatusCode::INVALID_ARGUMENT, "unit quaternion");

  const v1::MapExport m = c.exportMap(true, true, true);
  EXPECT_GT(m.occupied_voxels(), 700u);
  EXPECT_EQ(map::decodeSnapshot(m.snapshot(), "export").countAll().occupied, m.occupied_voxels());
  EXPECT_EQ(m.occupied_ply().rfind("ply\n", 0), 0u);
  c.finishStream();
}

TEST(Planner, NextCommandWaitsForTheFramesItNamesThenGivesUp) {
  service::ServerOptions o;
  o.frame_wait_s = 0.3;
  TestServer ts(o);
  RobotClient c(ts.clientOptions());
  c.open(openRequest("waiter"));
  // Claim a frame that never comes: the server waits frame_wait_s, then says so.
  grpc::ClientContext ctx;
  v1::NextCommandRequest r;
  r.set_session_id(c.sessionId());
  r.set_frames_sent(1);
  r.mutable_state();
  v1::RobotCommand out;
  const grpc::Status st = v1::Planner::NewStub(c.channel())->NextCommand(&ctx, r, &out);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << st.error_message();
  EXPECT_NE(st.error_message().find("frames_sent 1 but only 0 frames arrived"), std::string::npos);
  // Unknown session: NOT_FOUND at once.
  grpc::ClientContext ctx2;
  r.set_session_id("nobody-1");
  EXPECT_EQ(v1::Planner::NewStub(c.channel())->NextCommand(&ctx2, r, &out).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST(Limits, OversizedMessagesAreRefusedAndTheServerGoesOn) {
  service::ServerOptions o;
  o.max_message_bytes = 1 << 20;
  TestServer ts(o);
  RobotClient c(ts.clientOptions());
  c.open(openRequest("big"));
  std::vector<wire::Ray> rays(60000, {Vector3d(1, 5, 1), Vector3d(1, 0, 0)});  // 1.4 MB
  expectRpcError([&] { c.castRays(raysAt(c.sessionId(), rays)); }, grpc::StatusCode::RESOURCE_EXHAUSTED, "");
  rays.resize(1000);
  EXPECT_EQ(c.castRays(raysAt(c.sessionId(), rays)).outcomes_size(), 1000);
}

/// grpc.health.v1.Health/Check with an empty request, through the generic stub (the
/// health proto is not part of pose.v1). Returns the status and the response bytes.
grpc::Status healthCheck(const std::shared_ptr<grpc::Channel>& channel, std::string* response) {
  grpc::GenericStub stub(channel);
  grpc::CompletionQueue cq;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::Slice empty("", 0);
  grpc::ByteBuffer request(&empty, 1), reply;
  auto call = stub.PrepareUnaryCall(&ctx, "/grpc.health.v1.Health/Check", request, &cq);
  call->StartCall();
  grpc::Status status;
  call->Finish(&reply, &status, reinterpret_cast<void*>(1));
  void* tag = nullptr;
  bool ok = false;
  cq.Next(&tag, &ok);
  std::vector<grpc::Slice> slices;
  if (status.ok()) (void)reply.Dump(&slices);
  response->clear();
  for (const auto& s : slices) response->append(reinterpret_cast<const char*>(s.begin()), s.size());
  return status;
}

/// One round of grpc.reflection.v1alpha.ServerReflectionInfo: list_services (field 7, "").
std::string reflectionListServices(const std::shared_ptr<grpc::Channel>& channel) {
  grpc::GenericStub stub(channel);
  grpc::CompletionQueue cq;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  auto await = [&cq] {
    void* tag = nullptr;
    bool ok = false;
    cq.Next(&tag, &ok);
    return ok;
  };
  auto call = stub.PrepareCall(&ctx, "/grpc.reflection.v1alpha.ServerReflection/ServerReflectionInfo", &cq);
  call->StartCall(reinterpret_cast<void*>(1));
  if (!await()) return "";
  grpc::Slice list("\x3a\x00", 2);
  grpc::ByteBuffer request(&list, 1), reply;
  call->Write(request, reinterpret_cast<void*>(2));
  await();
  call->WritesDone(reinterpret_cast<void*>(3));
  await();
  call->Read(&reply, reinterpret_cast<void*>(4));
  std::string out;
  if (await()) {
    std::vector<grpc::Slice> slices;
    (void)reply.Dump(&slices);
    for (const auto& s : slices) out.append(reinterpret_cast<const char*>(s.begin()), s.size());
  }
  grpc::Status status;
  call->Finish(&status, reinterpret_cast<void*>(5));
  await();
  return out;
}

TEST(Reflection, ListsThePoseServices) {
  TestServer ts;
  RobotClient c(ts.clientOptions());
  const std::string services = reflectionListServices(c.channel());
  for (const char* name : {"pose.v1.Sessions", "pose.v1.Sensors", "pose.v1.Queries", "pose.v1.Planner",
                           "grpc.health.v1.Health"}) {
    EXPECT_NE(services.find(name), std::string::npos) << name << " not listed";
  }
}

TEST(Auth, TokenIsRequiredButHealthStaysOpen) {
  service::ServerOptions o;
  o.token = "s3cret";
  TestServer ts(o);
  {
    RobotClient none(ts.clientOptions());
    expectRpcError([&] { none.open(openRequest("intruder")); }, grpc::StatusCode::UNAUTHENTICATED, "missing");
    std::string health;
    ASSERT_TRUE(healthCheck(none.channel(), &health).ok());
    EXPECT_EQ(health, std::string("\x08\x01", 2));  // SERVING
  }
  {
    client::ClientOptions wrong = ts.clientOptions();
    wrong.token = "guess";
    RobotClient c(wrong);
    expectRpcError([&] { c.open(openRequest("intruder")); }, grpc::StatusCode::UNAUTHENTICATED, "wrong token");
    expectRpcError([&] { c.solveTsp(v1::SolveTspRequest{}); }, grpc::StatusCode::UNAUTHENTICATED, "wrong token");
  }
  client::ClientOptions right = ts.clientOptions();
  right.token = "s3cret";
  RobotClient c(right);
  c.open(openRequest("friend"));
  c.send(wallFrame());
  EXPECT_EQ(c.finishStream().frames_accepted(), 1u);
  // A stream without the token is refused as a whole.
  RobotClient none(ts.clientOptions());
  v1::SensorFrame f = wallFrame();
  f.set_session_id(c.sessionId());
  try {
    none.send(f);
    none.finishStream();
    ADD_FAILURE() << "unauthenticated stream accepted";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::UNAUTHENTICATED);
  }
}

TEST(Tls, EncryptedClientsConnectAndPlaintextOnesCannot) {
  service::ServerOptions o;
  o.tls_cert_path = POSE_TEST_DATA "/server.crt";
  o.tls_key_path = POSE_TEST_DATA "/server.key";
  TestServer ts(o);
  client::ClientOptions tls = ts.clientOptions();
  tls.tls_root_cert_path = POSE_TEST_DATA "/server.crt";
  RobotClient secure(tls);
  EXPECT_EQ(secure.open(openRequest("secure")).robot_name(), "secure");

  client::ClientOptions plain = ts.clientOptions();
  plain.deadline_s = 3.0;
  RobotClient insecure(plain);
  expectRpcError([&] { insecure.open(openRequest("plain")); }, grpc::StatusCode::UNAVAILABLE, "");
  EXPECT_FALSE(insecure.waitForConnected(1.0));
}

TEST(Tls, MissingFilesAreNamed) {
  service::ServerOptions o;
  o.listen = "127.0.0.1:0";
  o.log = nullptr;
  o.tls_cert_path = "/nonexistent/server.crt";
  o.tls_key_path = "/nonexistent/server.key";
  service::PlanningServer s(o);
  try {
    s.start();
    ADD_FAILURE() << "started without its TLS files";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/server."), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace pose::test
