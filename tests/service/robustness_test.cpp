// Regressions of the server's security review (issue #21): each request that crashed the
// server, took its memory or a core, and each message that did not help, now refused or
// answered well while the server goes on serving.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/test_tmp.hpp"
#include "pose/map/map_snapshot.hpp"
#include "service/test_server.hpp"

namespace pose::test {
namespace {

using client::RobotClient;
using client::RpcError;
namespace fs = std::filesystem;

/// The 72-byte snapshot of an empty map (what an empty session exports).
std::string emptySnapshot() { return map::encodeSnapshot(map::OccupancyMap(map::OccupancyMapOptions{})); }

v1::PostureGridRequest postureOn(const std::string& snapshot, const AlignedBox3d& box) {
  v1::PostureGridRequest r;
  r.mutable_map()->set_snapshot(snapshot);
  v1::PostureQuery* q = r.add_queries();
  *q->mutable_sensor() = wire::toWire(Vector3d(0, 0, 0.7));
  *q->mutable_object_box() = wire::toWire(box);
  return r;
}

AlignedBox3d cube(double half) { return AlignedBox3d(Vector3d::Constant(-half), Vector3d::Constant(half)); }

/// A server whose log goes to a file the test can read.
struct LoggedServer {
  explicit LoggedServer(service::ServerOptions o = {}, const std::string& name = "logged") {
    path = freshTmpDir("robustness_" + name) / "server.log";
    file = std::fopen(path.c_str(), "w");
    o.listen = "127.0.0.1:0";
    o.log = file;
    server = std::make_unique<service::PlanningServer>(o);
    server->start();
    target = "127.0.0.1:" + std::to_string(server->port());
  }
  ~LoggedServer() {
    server.reset();
    std::fclose(file);
  }
  client::ClientOptions clientOptions() const {
    client::ClientOptions c;
    c.target = target;
    c.deadline_s = 60.0;
    return c;
  }
  std::string logText() const {
    std::fflush(file);
    std::ifstream in(path);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  fs::path path;
  std::FILE* file = nullptr;
  std::unique_ptr<service::PlanningServer> server;
  std::string target;
};

TEST(Regression, PostureGridWithAHugeObjectBoxIsBoundedByTheSensorsReach) {
  TestServer ts;
  RobotClient c(ts.clientOptions());
  const std::string empty = emptySnapshot();
  ASSERT_EQ(empty.size(), 72u);
  // +-1e6 (was SIGSEGV) and +-1e300: outside any volume the server accepts.
  for (double half : {1e6, 1e300}) {
    expectRpcError([&] { c.evaluatePostureGrid(postureOn(empty, cube(half))); },
                   grpc::StatusCode::RESOURCE_EXHAUSTED, "max-coordinate-m = 100000");
  }
  // +-1e3 and +-1e4 (were INTERNAL bad_alloc): only the part within reach is indexed, so
  // they are answered; on an empty map every voxel the band reaches is unknown.
  for (double half : {1e3, 1e4}) {
    const v1::PostureGridResponse g = c.evaluatePostureGrid(postureOn(empty, cube(half)));
    ASSERT_EQ(g.results_size(), 1);
    EXPECT_GT(g.results(0).level_gain(), 0u);
  }
  // A box far along one axis (max.x = 4e154 allocated past 2 GiB).
  expectRpcError([&] {
    c.evaluatePostureGrid(postureOn(empty, AlignedBox3d(Vector3d(1, -1, 0), Vector3d(4e154, 1, 2))));
  }, grpc::StatusCode::RESOURCE_EXHAUSTED, "queries[0].object_box.max");
  // A normal box with an absurd inflation (was SIGSEGV).
  v1::PostureGridRequest inflated = postureOn(empty, AlignedBox3d(Vector3d(2, -1, 0), Vector3d(3, 1, 2)));
  inflated.mutable_options()->set_box_inflation_m(1e300);
  expectRpcError([&] { c.evaluatePostureGrid(inflated); }, grpc::StatusCode::INVALID_ARGUMENT,
                 "options.box_inflation_m 1e+300 exceeds 10");
  // Still serving.
  EXPECT_EQ(c.evaluatePostureGrid(postureOn(empty, AlignedBox3d(Vector3d(2, -1, 0), Vector3d(3, 1, 2))))
                .results_size(),
            1);
}

TEST(Regression, PostureGridAllowsAHalfFovOf90Degrees) {
  TestServer ts;
  RobotClient c(ts.clientOptions());
  v1::PostureGridRequest r = postureOn(emptySnapshot(), AlignedBox3d(Vector3d(2, -1, 0), Vector3d(3, 1, 2)));
  r.mutable_options()->set_half_fov_deg(90.0);  // the contract allows <= 90
  EXPECT_EQ(c.evaluatePostureGrid(r).results_size(), 1);
  r.mutable_options()->set_half_fov_deg(90.5);
  expectRpcError([&] { c.evaluatePostureGrid(r); }, grpc::StatusCode::INVALID_ARGUMENT, "half_fov_deg 90.5 exceeds 90");
}

TEST(Regression, OpenSessionBoundsAreLimitedAndSessionsCapped) {
  service::ServerOptions o;
  o.limits.max_sessions = 3;
  TestServer ts(o);
  RobotClient c(ts.clientOptions());
  auto sized = [](const std::string& robot, double side, double z) {
    v1::OpenSessionRequest r = openRequest(robot);
    *r.mutable_exploration_bounds() = wire::toWire(AlignedBox3d(Vector3d(-side, -side, 0), Vector3d(side, side, z)));
    return r;
  };
  // +-10 km took the server past 4 GiB; 2 km cost 475 MB; +-1e300 was accepted.
  expectRpcError([&] { c.open(sized("wide", 10000, 3)); }, grpc::StatusCode::RESOURCE_EXHAUSTED,
                 "exploration_bounds: footprint (m^2) 400000000 exceeds the limit max-session-area-m2 = 250000");
  expectRpcError([&] { c.open(sized("wide", 1000, 3)); }, grpc::StatusCode::RESOURCE_EXHAUSTED, "max-session-area-m2");
  expectRpcError([&] { c.open(sized("wide", 1e300, 3)); }, grpc::StatusCode::RESOURCE_EXHAUSTED,
                 "max-coordinate-m = 100000");
  expectRpcError([&] { c.open(sized("tall", 10, 1000)); }, grpc::StatusCode::RESOURCE_EXHAUSTED,
                 "height (m) 1000 exceeds the limit max-session-height-m = 100");
  // 500 sessions opened freely: now max-sessions.
  std::vector<std::unique_ptr<RobotClient>> robots;
  for (int i = 0; i < 3; ++i) {
    robots.push_back(std::make_unique<RobotClient>(ts.clientOptions()));
    std::string name = "r";
    name += std::to_string(i);  // not "r" + ...: GCC 12 warns falsely (-Wrestrict, PR 105651)
    robots.back()->open(openRequest(name));
  }
  expectRpcError([&] { c.open(openRequest("fourth")); }, grpc::StatusCode::RESOURCE_EXHAUSTED,
                 "3 sessions are open: the limit max-sessions = 3");
  robots.back()->close(false);
  EXPECT_EQ(c.open(openRequest("fourth")).robot_name(), "fourth");
}

// A client's parameters_yaml with a value past its domain (here a posture lattice of 10^9
// columns: `pose sim` with it ran out of a 6 GB allowance building the planner the server
// builds too) is INVALID_ARGUMENT naming the key; the server goes on serving.
TEST(Regression, OpenSessionParametersPastTheirDomainAreRefused) {
  TestServer ts;
  RobotClient c(ts.clientOptions());
  v1::OpenSessionRequest r = openRequest("bomb");
  r.set_parameters_yaml("posture:\n  lattice_columns: 1000000000\n");
  expectRpcError([&] { c.open(r); }, grpc::StatusCode::INVALID_ARGUMENT,
                 "parameter 'posture.lattice_columns' (parameters_yaml:2) = 1e+09 must lie in [8, 8192]");
  EXPECT_EQ(c.open(openRequest("fine")).robot_name(), "fine");
}

TEST(Regression, AbandonedTspSearchesStopAndTheServerStaysResponsive) {
  LoggedServer ls({}, "tsp");
  RobotClient c(ls.clientOptions());
  v1::SolveTspRequest r;
  r.set_n(50);
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 50; ++j) r.add_costs(i == j ? 0.0 : 1.0 + ((i * 7919 + j * 104729) % 1000));
  // The reported request: 2^62 rounds, no time limit, no deadline. Refused before it runs.
  r.set_max_iterations(int64_t{1} << 62);
  expectRpcError([&] { c.solveTsp(r); }, grpc::StatusCode::RESOURCE_EXHAUSTED,
                 "max_iterations 4.61169e+18 exceeds the limit max-tsp-iterations = 1000000");
  // Within the cap but long (10^6 rounds of n = 300): two such calls abandoned by their
  // clients stop when they are cancelled.
  v1::SolveTspRequest big;
  big.set_n(300);
  for (int i = 0; i < 300; ++i)
    for (int j = 0; j < 300; ++j) big.add_costs(i == j ? 0.0 : 1.0 + ((i * 7919 + j * 104729) % 1000));
  big.set_max_iterations(1000000);
  std::vector<std::thread> abandoned;
  for (int k = 0; k < 2; ++k) {
    abandoned.emplace_back([&] {
      auto stub = v1::Queries::NewStub(c.channel());
      grpc::ClientContext ctx;  // no deadline
      std::thread canceller([&ctx] {
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
        ctx.TryCancel();
      });
      v1::SolveTspResponse out;
      EXPECT_EQ(stub->SolveTsp(&ctx, big, &out).error_code(), grpc::StatusCode::CANCELLED);
      canceller.join();
    });
  }
  for (auto& t : abandoned) t.join();
  // Each search notices: the server logs both as cancelled (they would run for minutes).
  int cancelled = 0;
  for (int wait = 0; wait < 300 && cancelled < 2; ++wait) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const std::string log = ls.logText();
    cancelled = 0;
    for (size_t at = log.find("\"SolveTsp\""); at != std::string::npos; at = log.find("\"SolveTsp\"", at + 1)) {
      cancelled += log.find("cancelled", at) != std::string::npos ? 1 : 0;
    }
  }
  EXPECT_EQ(cancelled, 2) << ls.logText();
  r.set_max_iterations(10);
  EXPECT_EQ(c.solveTsp(r).order_size(), 50);
}

TEST(Limits, TspNodesIterationsAndTimeAreCapped) {
  service::ServerOptions o;
  o.limits.max_tsp_nodes = 100;
  o.limits.max_tsp_time_ms = 200.0;
  TestServer ts(o);
  RobotClient c(ts.clientOptions());
  v1::SolveTspRequest big;
  big.set_n(101);
  big.mutable_costs()->Resize(101 * 101, 1.0);
  expectRpcError([&] { c.solveTsp(big); }, grpc::StatusCode::RESOURCE_EXHAUSTED,
                 "n = 101 exceeds the limit max-tsp-nodes = 100");
  // The time cap holds whatever the request asks: 10^6 rounds of n = 100 take far longer.
  v1::SolveTspRequest r;
  r.set_n(100);
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j) r.add_costs(i == j ? 0.0 : 1.0 + ((i * 31 + j * 17) % 97));
  r.set_max_iterations(1000000);
  const v1::SolveTspResponse s = c.solveTsp(r);
  EXPECT_EQ(s.order_size(), 100);
  EXPECT_LT(s.iterations(), 1000000);
  // end = 2^32 - 1 was reported as "end = -1".
  v1::SolveTspRequest ends = r;
  ends.set_max_iterations(1);
  ends.set_ends(v1::SolveTspRequest::OPEN_BETWEEN);
  ends.set_end(std::numeric_limits<uint32_t>::max());
  expectRpcError([&] { c.solveTsp(ends); }, grpc::StatusCode::INVALID_ARGUMENT,
                 "end = 4294967295 is not a node (n = 100)");
}

TEST(Limits, CastRaysWorkIsCheckedBeforeCasting) {
  service::ServerOptions o;
  o.limits.max_ray_steps = 10000;
  TestServer ts(o);
  RobotClient c(ts.clientOptions());
  v1::CastRaysRequest r;
  r.mutable_map()->set_snapshot(emptySnapshot());
  r.set_rays(wire::encodeRays(std::vector<wire::Ray>(200, {Vector3d(0, 0, 1), Vector3d(1, 0, 0)})));
  r.set_max_range_m(8.0);  // 200 rays x 80 steps
  expectRpcError([&] { c.castRays(r); }, grpc::StatusCode::RESOURCE_EXHAUSTED,
                 "CastRays: 200 rays x 80 voxel steps = 16000 exceeds the limit max-ray-steps = 10000");
  r.set_max_range_m(4.0);
  EXPECT_EQ(c.castRays(r).outcomes_size(), 200);
  // An origin beyond any volume is named before anything is cast.
  r.set_rays(wire::encodeRays(std::vector<wire::Ray>{{Vector3d(0, 0, 1), Vector3d(1, 0, 0)},
                                                      {Vector3d(3e5, 0, 1), Vector3d(1, 0, 0)}}));
  expectRpcError([&] { c.castRays(r); }, grpc::StatusCode::RESOURCE_EXHAUSTED, "rays: ray 1's origin");
}

TEST(Limits, PostureGridWorkAndBoxVoxelsAreCheckedBeforeTheKernel) {
  service::ServerOptions o;
  o.limits.max_posture_work = 1000000;
  TestServer ts(o);
  RobotClient c(ts.clientOptions());
  v1::PostureGridRequest r = postureOn(emptySnapshot(), AlignedBox3d(Vector3d(2, -1, 0), Vector3d(3, 1, 2)));
  expectRpcError([&] { c.evaluatePostureGrid(r); }, grpc::StatusCode::RESOURCE_EXHAUSTED,
                 "the limit max-posture-work = 1000000");
  service::ServerOptions v;
  v.limits.max_posture_box_voxels = 1000;
  TestServer tv(v);
  RobotClient cv(tv.clientOptions());
  expectRpcError([&] { cv.evaluatePostureGrid(r); }, grpc::StatusCode::RESOURCE_EXHAUSTED,
                 "exceeds the limit max-posture-box-voxels = 1000");
  // Candidates of one object share its box grid: ten sensors along 100 m of a +-1 km box,
  // each within the default limit alone (its reach cube), hold a grid past it together.
  TestServer td;
  RobotClient cd(td.clientOptions());
  v1::PostureGridRequest spread = postureOn(emptySnapshot(), cube(1e3));
  for (int k = 1; k < 10; ++k) {
    v1::PostureQuery* q = spread.add_queries();
    *q = spread.queries(0);
    *q->mutable_sensor() = wire::toWire(Vector3d(11.0 * k, 0, 0.7));
  }
  expectRpcError([&] { cd.evaluatePostureGrid(spread); }, grpc::StatusCode::RESOURCE_EXHAUSTED,
                 "queries[0] (and 9 more with its object box): the inflated object box within the sensors' reach");
}

TEST(Regression, ImagesPastThePixelBudgetAreRefusedBeforeDecoding) {
  // A 16384 x 8192 panorama session (the decompression bomb's precondition) is refused.
  TestServer ts;
  RobotClient c(ts.clientOptions());
  v1::OpenSessionRequest huge = openRequest("bomb");
  huge.set_panorama_width(16384);
  huge.set_panorama_height(8192);
  expectRpcError([&] { c.open(huge); }, grpc::StatusCode::RESOURCE_EXHAUSTED,
                 "panorama_width x panorama_height (pixels) 134217728 exceeds the limit max-image-pixels = 8388608");
  // The decoder itself: a PNG declaring more pixels than the budget is not inflated.
  const cv::Mat small(8, 8, CV_8UC3, cv::Scalar(0, 0, 0));
  v1::Image im;
  wire::encodePng(small, &im);
  try {
    (void)wire::decodeImage(im, CV_8UC3, "images[0]", 63);
    ADD_FAILURE() << "decoded past the budget";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("64 pixels exceeds the limit max-image-pixels = 63"), std::string::npos)
        << e.what();
  }
  // Data of another format (which OpenCV would also decode) under the PNG label.
  std::vector<uchar> bmp;
  ASSERT_TRUE(cv::imencode(".bmp", small, bmp));
  im.set_data(bmp.data(), bmp.size());
  try {
    (void)wire::decodeImage(im, CV_8UC3, "images[0]");
    ADD_FAILURE() << "a BMP decoded as a PNG";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("images[0].data is not a PNG"), std::string::npos) << e.what();
  }
  // A JPEG states its size in its frame header, checked the same way.
  std::vector<uchar> jpg;
  ASSERT_TRUE(cv::imencode(".jpg", small, jpg));
  v1::Image j;
  j.set_encoding(v1::Image::JPEG);
  j.set_data(jpg.data(), jpg.size());
  j.set_width(16);
  j.set_height(8);
  try {
    (void)wire::decodeImage(j, CV_8UC3, "images[0]");
    ADD_FAILURE() << "a JPEG of the wrong size decoded";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("the JPEG is 8 x 8, not the declared 16 x 8"), std::string::npos) << e.what();
  }
  j.set_width(8);
  EXPECT_EQ(wire::decodeImage(j, CV_8UC3, "images[0]").cols, 8);
}

TEST(Limits, FramePointsAndStreamsPerTokenAreCapped) {
  service::ServerOptions o;
  o.limits.max_frame_points = 100;
  o.limits.max_streams_per_token = 1;
  TestServer ts(o);
  RobotClient c(ts.clientOptions());
  c.open(openRequest("points"));
  c.send(wallFrame());  // 800 points
  // A second stream with the same (absent) token while the first is open.
  RobotClient other(ts.clientOptions());
  other.open(openRequest("other"));
  try {
    other.send(wallFrame());
    other.finishStream();
    ADD_FAILURE() << "a second stream was accepted";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << e.what();
    EXPECT_NE(std::string(e.what()).find("the limit max-streams-per-token = 1"), std::string::npos) << e.what();
  }
  const v1::StreamSummary s = c.finishStream();
  ASSERT_EQ(s.rejections_size(), 1);
  EXPECT_NE(s.rejections(0).find("cloud.point_count 800 exceeds the limit max-frame-points = 100"), std::string::npos)
      << s.rejections(0);
  // The slot is free again.
  RobotClient third(ts.clientOptions());
  third.open(openRequest("third"));
  third.send(wallFrame());
  EXPECT_EQ(third.finishStream().frames_rejected(), 1u);
}

TEST(Regression, UnparseableRequestsAreInvalidArgumentNamingTheType) {
  TestServer ts;
  RobotClient c(ts.clientOptions());
  const std::string junk("\xff\xff\xff\xff\x0f", 5);
  for (const auto& [method, type] : std::vector<std::pair<std::string, std::string>>{
           {"/pose.v1.Queries/CastRays", "pose.v1.CastRaysRequest"},
           {"/pose.v1.Sessions/OpenSession", "pose.v1.OpenSessionRequest"},
           {"/pose.v1.Planner/NextCommand", "pose.v1.NextCommandRequest"},
           {"/pose.v1.Planner/GetTour", "pose.v1.GetTourRequest"}}) {
    const grpc::Status s = rawUnaryCall(c.channel(), method, junk);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << method << ": " << s.error_message();
    EXPECT_NE(s.error_message().find("5 bytes are not a valid " + type + " message"), std::string::npos)
        << s.error_message();
  }
}

TEST(Regression, AnUnparseableFrameInAStreamIsRejectedAndTheStreamGoesOn) {
  TestServer ts;
  RobotClient c(ts.clientOptions());
  c.open(openRequest("streamer"));
  v1::SensorFrame first = wallFrame(0.0);
  first.set_session_id(c.sessionId());
  const std::vector<std::string> messages = {first.SerializeAsString(), std::string("\x0a\xff\xff\xff", 4),
                                             wallFrame(1.0).SerializeAsString(), wallFrame(2.0).SerializeAsString()};
  v1::StreamSummary summary;
  const grpc::Status s = rawFrameStream(c.channel(), messages, &summary);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(summary.frames_accepted(), 3u);
  EXPECT_EQ(summary.frames_rejected(), 1u);
  ASSERT_EQ(summary.rejections_size(), 1);
  EXPECT_NE(summary.rejections(0).find("frame 1: 4 bytes are not a valid pose.v1.SensorFrame message"),
            std::string::npos)
      << summary.rejections(0);
}

TEST(Regression, EchoedInputIsCutAndRobotNamesAreSafe) {
  LoggedServer ls({}, "echo");
  RobotClient c(ls.clientOptions());
  const std::string mib(1 << 20, 'a');
  try {
    c.open(openRequest(mib));
    ADD_FAILURE() << "a 1 MiB robot name was accepted";
  } catch (const RpcError& e) {
    EXPECT_EQ(e.code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_LT(std::string(e.what()).size(), 400u) << e.what();
    EXPECT_NE(std::string(e.what()).find("(1048576 bytes)"), std::string::npos);
  }
  for (const std::string& bad : std::vector<std::string>{".", "..", ".hidden", "a/b", std::string("nul\0", 4), "caf\xc3\xa9"}) {
    expectRpcError([&] { c.open(openRequest(bad)); }, grpc::StatusCode::INVALID_ARGUMENT, "robot_name");
  }
  // An unknown session id of 1 MiB: a short reply, a short log; one that is not UTF-8 does
  // not even parse (proto3 strings are UTF-8).
  v1::CastRaysRequest r;
  r.mutable_map()->set_session_id(std::string(1 << 20, 'b'));
  r.set_rays(wire::encodeRays(std::vector<wire::Ray>{{Vector3d(0, 0, 1), Vector3d(1, 0, 0)}}));
  for (char fill : {'b', '\xff'}) {
    r.mutable_map()->set_session_id(std::string(1 << 20, fill));
    try {
      c.castRays(r);
      ADD_FAILURE() << "no error";
    } catch (const RpcError& e) {
      EXPECT_EQ(e.code(), fill == 'b' ? grpc::StatusCode::NOT_FOUND : grpc::StatusCode::INVALID_ARGUMENT) << e.what();
      EXPECT_LT(std::string(e.what()).size(), 400u);
    }
  }
  const std::string log = ls.logText();
  EXPECT_LT(log.size(), 8000u) << "log of " << log.size() << " bytes";
  size_t longest = 0, start = 0;
  for (size_t at = log.find('\n'); at != std::string::npos; start = at + 1, at = log.find('\n', start)) {
    longest = std::max(longest, at - start);
  }
  EXPECT_LT(longest, 1500u);
  EXPECT_EQ(c.open(openRequest("fine-name_1.2")).robot_name(), "fine-name_1.2");
}

TEST(Regression, TheTokenIsNeverLogged) {
  service::ServerOptions o;
  o.token = "t0ps3cret-token";
  LoggedServer ls(o, "token");
  client::ClientOptions right = ls.clientOptions();
  right.token = o.token;
  client::ClientOptions wrong = ls.clientOptions();
  wrong.token = o.token + "x";
  RobotClient good(right), bad(wrong);
  expectRpcError([&] { bad.open(openRequest("intruder")); }, grpc::StatusCode::UNAUTHENTICATED, "wrong token");
  good.open(openRequest("friend"));
  good.send(wallFrame());
  good.finishStream();
  expectRpcError([&] { good.open(openRequest("friend")); }, grpc::StatusCode::ALREADY_EXISTS, "friend");
  const std::string log = ls.logText();
  EXPECT_NE(log.find("session_opened"), std::string::npos);
  EXPECT_EQ(log.find("t0ps3cret"), std::string::npos) << log;
}

TEST(Regression, ATlsKeyThatIsACertificateIsNamedAsSuch) {
  service::ServerOptions o;
  o.listen = "127.0.0.1:0";
  o.log = nullptr;
  o.tls_cert_path = POSE_TEST_DATA "/server.crt";
  o.tls_key_path = POSE_TEST_DATA "/server.crt";  // the certificate given twice
  service::PlanningServer s(o);
  try {
    s.start();
    ADD_FAILURE() << "started with a certificate as its key";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("holds a certificate, not a private key"), std::string::npos) << e.what();
  }
}

// Options the operator got wrong are refused at start, naming the flag: "host:99999" used to
// bind some other port, a NaN passed CLI11's range checks (a NaN area limit let any session
// bounds through), and an unwritable --state-dir was found only when a session was saved.
TEST(Regression, BadServerOptionsAreRefusedAtStartNamingTheFlag) {
  auto refusal = [](void (*change)(service::ServerOptions&)) {
    service::ServerOptions o;
    o.listen = "127.0.0.1:0";
    o.log = nullptr;
    change(o);
    service::PlanningServer s(o);
    try {
      s.start();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("started on port " + std::to_string(s.port()));
  };
  const auto npos = std::string::npos;
  EXPECT_NE(refusal([](service::ServerOptions&) {}).find("started"), npos);
  EXPECT_NE(refusal([](service::ServerOptions& o) { o.listen = "127.0.0.1:99999"; }).find("port 99999 is not in"),
            npos);
  EXPECT_NE(refusal([](service::ServerOptions& o) { o.listen = "127.0.0.1:123456789012"; }).find("is not in"), npos);
  EXPECT_NE(refusal([](service::ServerOptions& o) { o.frame_wait_s = std::nan(""); }).find("--frame-wait"), npos);
  EXPECT_NE(refusal([](service::ServerOptions& o) { o.frame_wait_s = -1; }).find("--frame-wait"), npos);
  EXPECT_NE(refusal([](service::ServerOptions& o) { o.limits.max_session_area_m2 = std::nan(""); })
                .find("max_session_area_m2"),
            npos);
  EXPECT_NE(refusal([](service::ServerOptions& o) { o.limits.max_tsp_time_ms = INFINITY; }).find("max_tsp_time_ms"),
            npos);
  EXPECT_NE(refusal([](service::ServerOptions& o) { o.state_dir = "/proc/pose_state"; }).find("--state-dir"), npos);
  // A grace past the cap (or a NaN) is clamped, not overflowed into a wait without end.
  service::ServerOptions o;
  o.listen = "127.0.0.1:0";
  o.log = nullptr;
  service::PlanningServer s(o);
  s.start();
  s.shutdown(std::nan(""));
}

}  // namespace
}  // namespace pose::test
