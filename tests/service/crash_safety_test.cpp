// Crash-safe sessions: the frame log and atomic snapshots. A server killed with SIGKILL at
// any moment resumes exactly the map of a prefix of the frames it was sent, at least the
// acknowledged ones; torn log tails are dropped with a log line; corrupt saved state is
// refused naming the file while other sessions are served; SIGTERM exits promptly.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "common/test_tmp.hpp"
#include "pose/client/server_process.hpp"
#include "server/frame_log.hpp"
#include "server/robot_store.hpp"
#include "service/test_server.hpp"

namespace pose::test {
namespace {

namespace fs = std::filesystem;
using client::RobotClient;
using client::ServerProcess;

/// Frame k: the wall seen from a viewpoint that moves along y (each frame changes the map).
v1::SensorFrame frameK(int k) {
  v1::SensorFrame f = wallFrame(0.1 * k);
  f.mutable_cloud()->mutable_sensor_pose()->mutable_position()->set_y(3.5 + 0.05 * k);
  f.mutable_cloud()->mutable_sensor_pose()->mutable_position()->set_x(0.5 + 0.02 * (k % 7));
  return f;
}

/// The map snapshot of frames 0..n-1 mapped by a fresh in-process server.
std::string referenceMap(int n) {
  TestServer ts;
  RobotClient c(ts.clientOptions());
  c.open(openRequest("reference"));
  for (int k = 0; k < n; ++k) c.send(frameK(k));
  EXPECT_EQ(c.finishStream().frames_accepted(), static_cast<uint64_t>(n));
  return c.exportMap(true, false, false).snapshot();
}

std::string readText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

v1::OpenSessionRequest resumeRequest(const std::string& robot) {
  v1::OpenSessionRequest r = openRequest(robot);
  r.set_resume(true);
  return r;
}

/// Waits until the robot's store holds a snapshot of more than `frames` frames.
bool waitForSnapshotPast(const fs::path& robot_dir, uint64_t frames) {
  for (int i = 0; i < 200; ++i) {
    for (const auto& e : fs::directory_iterator(robot_dir)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("map-", 0) == 0 && std::stoull(name.substr(4, 20)) > frames) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

TEST(CrashSafety, SigkillMidStreamResumesExactlyAPrefixOfAtLeastTheAcknowledgedFrames) {
  const fs::path dir = freshTmpDir("crash_sigkill");
  const fs::path state = dir / "state";
  constexpr int kBatch = 12;
  uint64_t acknowledged = 0;
  int sent = 0;
  {
    ServerProcess server(POSE_BINARY, dir, state, 1.0, {"--snapshot-every", "0.5"});
    RobotClient c(server.clientOptions());
    ASSERT_TRUE(c.waitForConnected(10));
    c.open(openRequest("victim"));
    for (; sent < kBatch; ++sent) c.send(frameK(sent));
    acknowledged = c.finishStream().frames_accepted();  // a StreamSummary acknowledges them
    ASSERT_EQ(acknowledged, static_cast<uint64_t>(kBatch));
    // A periodic snapshot takes these; what follows goes to the log after it.
    ASSERT_TRUE(waitForSnapshotPast(state / "robots" / "victim", 0));
    for (; sent < 2 * kBatch; ++sent) c.send(frameK(sent));
    v1::BodyState at;
    at.set_x(1.0);
    at.set_y(5.0);
    (void)c.next(1.0, at, false);  // NextCommand answers once all sent frames are mapped
    acknowledged = 2 * kBatch;
    // And a third batch, cut off by the kill while it is being streamed.
    for (; sent <= 2 * kBatch + kBatch / 2; ++sent) c.send(frameK(sent));
    EXPECT_EQ(server.kill(), 128 + 9);
  }
  ServerProcess again(POSE_BINARY, dir, state, 1.0);
  RobotClient c(again.clientOptions());
  ASSERT_TRUE(c.waitForConnected(10));
  const v1::Session s = c.open(resumeRequest("victim"));
  EXPECT_TRUE(s.resumed());
  EXPECT_GE(s.frames(), acknowledged);
  EXPECT_LE(s.frames(), static_cast<uint64_t>(sent));
  EXPECT_EQ(c.exportMap(true, false, false).snapshot(), referenceMap(static_cast<int>(s.frames())))
      << "resumed after " << s.frames() << " frames";
  const std::string log = readText(dir / "server.log");
  EXPECT_NE(log.find("session_restored"), std::string::npos) << log;
  // The resumed session goes on: frames, planning.
  c.send(frameK(100));
  EXPECT_EQ(c.finishStream().frames_accepted(), 1u);
  EXPECT_EQ(again.stop(), 0);
}

TEST(CrashSafety, ATornLastLogRecordIsDroppedWithALogLine) {
  const fs::path dir = freshTmpDir("crash_torn");
  const fs::path state = dir / "state";
  {
    ServerProcess server(POSE_BINARY, dir, state, 1.0, {"--wal-sync", "always"});
    RobotClient c(server.clientOptions());
    ASSERT_TRUE(c.waitForConnected(10));
    c.open(openRequest("torn"));
    for (int k = 0; k < 5; ++k) c.send(frameK(k));
    ASSERT_EQ(c.finishStream().frames_accepted(), 5u);
    EXPECT_EQ(server.kill(), 128 + 9);
  }
  // Cut the last record short, as a write the process did not finish leaves it.
  const auto logs = service::listFrameLogs(state / "robots" / "torn");
  ASSERT_EQ(logs.size(), 1u);
  fs::resize_file(logs.back().second, fs::file_size(logs.back().second) - 100);
  ServerProcess again(POSE_BINARY, dir, state, 1.0);
  RobotClient c(again.clientOptions());
  ASSERT_TRUE(c.waitForConnected(10));
  const v1::Session s = c.open(resumeRequest("torn"));
  EXPECT_EQ(s.frames(), 4u);
  EXPECT_EQ(c.exportMap(true, false, false).snapshot(), referenceMap(4));
  const std::string log = readText(dir / "server.log");
  EXPECT_NE(log.find("frame_log_tail_dropped"), std::string::npos) << log;
  EXPECT_NE(log.find("record 5"), std::string::npos) << log;
}

TEST(CrashSafety, ACorruptSnapshotIsRefusedNamingTheFileWhileOtherSessionsAreServed) {
  const fs::path dir = freshTmpDir("crash_corrupt");
  const fs::path state = dir / "state";
  service::ServerOptions o;
  o.state_dir = state;
  TestServer ts(o);
  for (const std::string robot : {"broken", "healthy"}) {
    RobotClient c(ts.clientOptions());
    c.open(openRequest(robot));
    for (int k = 0; k < 3; ++k) c.send(frameK(k));
    c.finishStream();
    c.close(/*save_snapshot=*/true);
  }
  fs::path map_file;
  for (const auto& e : fs::directory_iterator(state / "robots" / "broken")) {
    if (e.path().filename().string().rfind("map-", 0) == 0) map_file = e.path();
  }
  ASSERT_FALSE(map_file.empty());
  {
    std::fstream f(map_file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(40);
    f.put('\x5a');
  }
  RobotClient broken(ts.clientOptions());
  expectRpcError([&] { broken.open(resumeRequest("broken")); }, grpc::StatusCode::INVALID_ARGUMENT,
                 map_file.string());
  RobotClient healthy(ts.clientOptions());
  const v1::Session h = healthy.open(resumeRequest("healthy"));
  EXPECT_EQ(h.frames(), 3u);
  EXPECT_EQ(healthy.exportMap(true, false, false).snapshot(), referenceMap(3));
  RobotClient fresh(ts.clientOptions());
  EXPECT_FALSE(fresh.open(openRequest("fresh")).resumed());
  // The broken robot can still start afresh (its saved state is then discarded).
  EXPECT_FALSE(broken.open(openRequest("broken")).resumed());
}

TEST(CrashSafety, AnEditedFrameCountIsRefused) {
  const fs::path dir = freshTmpDir("crash_frames");
  service::ServerOptions o;
  o.state_dir = dir / "state";
  TestServer ts(o);
  {
    RobotClient c(ts.clientOptions());
    c.open(openRequest("edited"));
    c.send(frameK(0));
    c.finishStream();
    c.close(true);
  }
  const fs::path manifest = dir / "state" / "robots" / "edited" / "session.json";
  nlohmann::json j = nlohmann::json::parse(readText(manifest));
  j["frames"] = -1;  // resumed as 2^64 - 1 before
  std::ofstream(manifest) << j.dump();
  RobotClient c(ts.clientOptions());
  expectRpcError([&] { c.open(resumeRequest("edited")); }, grpc::StatusCode::INVALID_ARGUMENT,
                 manifest.string() + "': frames must be a non-negative integer (got -1)");
  j["frames"] = 1;
  j["map_file"] = "../../elsewhere.posemap";
  std::ofstream(manifest) << j.dump();
  expectRpcError([&] { c.open(resumeRequest("edited")); }, grpc::StatusCode::INVALID_ARGUMENT,
                 "map_file is not a file name of this store");
}

TEST(CrashSafety, SigtermEndsOpenStreamsAtOnceAndLosesNothing) {
  const fs::path dir = freshTmpDir("crash_sigterm");
  const fs::path state = dir / "state";
  {
    ServerProcess server(POSE_BINARY, dir, state, /*grace_s=*/60.0);
    RobotClient c(server.clientOptions());
    ASSERT_TRUE(c.waitForConnected(10));
    c.open(openRequest("stopper"));
    for (int k = 0; k < 4; ++k) c.send(frameK(k));  // the stream stays open
    v1::BodyState at;
    at.set_x(1.0);
    at.set_y(5.0);
    (void)c.next(0.0, at, false);
    // A watcher and a NextCommand parked for a frame that never comes.
    grpc::ClientContext watch_ctx;
    v1::WatchTourRequest w;
    w.set_session_id(c.sessionId());
    auto watcher = v1::Planner::NewStub(c.channel())->WatchTour(&watch_ctx, w);
    v1::Tour first;
    ASSERT_TRUE(watcher->Read(&first));
    std::thread parked([&] {
      grpc::ClientContext ctx;
      v1::NextCommandRequest r;
      r.set_session_id(c.sessionId());
      r.set_frames_sent(99);
      *r.mutable_state() = at;
      v1::RobotCommand out;
      const grpc::Status st = v1::Planner::NewStub(c.channel())->NextCommand(&ctx, r, &out);
      EXPECT_EQ(st.error_code(), grpc::StatusCode::UNAVAILABLE) << st.error_message();
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(server.stop(), 0);
    // Without ending the streams the server would wait out its 60 s grace period.
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0);
    parked.join();
    v1::Tour more;
    while (watcher->Read(&more)) {
    }
    EXPECT_EQ(watcher->Finish().error_code(), grpc::StatusCode::CANCELLED);  // streams are cancelled
  }
  ServerProcess again(POSE_BINARY, dir, state, 1.0);
  RobotClient c(again.clientOptions());
  ASSERT_TRUE(c.waitForConnected(10));
  const v1::Session s = c.open(resumeRequest("stopper"));
  EXPECT_EQ(s.frames(), 4u);
  EXPECT_EQ(c.exportMap(true, false, false).snapshot(), referenceMap(4));
}

// --- the pieces: frame log and store ----------------------------------------------------

TEST(FrameLog, RoundTripAndEveryCutOfTheLastRecordIsATornTail) {
  const fs::path dir = freshTmpDir("frame_log");
  {
    service::FrameLogWriter w(dir, 7);
    for (uint64_t k = 7; k < 10; ++k) w.append(k, std::string(100 + k, static_cast<char>('a' + k)));
    w.sync();
  }
  const fs::path path = dir / service::frameLogName(7);
  const std::string bytes = readText(path);
  auto readAll = [](const std::string& b, std::vector<service::FrameLogRecord>* out) {
    std::istringstream in(b);
    service::FrameLogReader r(in, "log");
    service::FrameLogRecord rec;
    while (r.next(&rec)) out->push_back(rec);
    return r.torn();
  };
  std::vector<service::FrameLogRecord> all;
  EXPECT_FALSE(readAll(bytes, &all));
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[2].seq, 9u);
  EXPECT_EQ(all[2].payload, std::string(109, 'j'));
  const size_t last = bytes.size() - (16 + 109 + 4);
  for (size_t cut = last + 1; cut < bytes.size(); ++cut) {
    std::vector<service::FrameLogRecord> got;
    EXPECT_TRUE(readAll(bytes.substr(0, cut), &got)) << cut;
    EXPECT_EQ(got.size(), 2u) << cut;
  }
  // A zero-filled tail (a file system that extended the file) is torn too.
  std::vector<service::FrameLogRecord> zeros;
  EXPECT_TRUE(readAll(bytes + std::string(4096, '\0'), &zeros));
  EXPECT_EQ(zeros.size(), 3u);
  // Damage followed by more records is corruption, named with its offset.
  std::string damaged = bytes;
  damaged[24 + 16 + 3] ^= 0x10;  // inside the first payload
  std::vector<service::FrameLogRecord> none;
  try {
    readAll(damaged, &none);
    ADD_FAILURE() << "corruption read as data";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("log is corrupt at byte 24: record 7 fails its payload CRC"), std::string::npos)
        << e.what();
  }
  std::istringstream foreign("not a frame log at all, certainly");
  EXPECT_THROW(service::FrameLogReader(foreign, "x"), FormatError);
}

TEST(FrameLog, StrayNamesInTheFolderAreNotLogsAndThrowNothing) {
  // A 20-digit name past uint64_t's range once threw std::out_of_range out of the listing
  // (and so out of a resume or a snapshot commit).
  const fs::path dir = freshTmpDir("frame_log_names");
  { service::FrameLogWriter w(dir, 18446744073709551615ull); }
  for (const char* stray : {"frames-99999999999999999999.wal", "frames-1844674407370955161x.wal",
                            "frames-+0000000000000000001.wal", "frames-00000000000000000001.txt"}) {
    std::ofstream(dir / stray) << "x";
  }
  std::vector<std::pair<uint64_t, fs::path>> logs;
  ASSERT_NO_THROW(logs = service::listFrameLogs(dir));
  ASSERT_EQ(logs.size(), 1u);
  EXPECT_EQ(logs[0].first, 18446744073709551615ull);
  EXPECT_EQ(logs[0].second.filename(), service::frameLogName(18446744073709551615ull));
}

TEST(RobotStore, AKillDuringACommitLeavesTheOlderSnapshotAndItsLog) {
  const fs::path dir = freshTmpDir("robot_store");
  service::ServerOptions o;
  o.state_dir = dir / "state";
  TestServer ts(o);
  RobotClient c(ts.clientOptions());
  c.open(openRequest("store"));
  for (int k = 0; k < 6; ++k) c.send(frameK(k));
  c.finishStream();
  const std::string six = c.exportMap(true, false, false).snapshot();
  c.close(true);  // committed at 6 frames
  const fs::path robot = dir / "state" / "robots" / "store";
  // A later commit that wrote its new map but died before the manifest: the store still
  // resumes the manifest's 6 frames, ignoring the orphan.
  fs::copy_file(robot / "map-00000000000000000006.posemap", robot / "map-00000000000000000009.posemap");
  const auto saved = service::RobotStore(robot).load(false);
  ASSERT_TRUE(saved.has_value());
  EXPECT_EQ(saved->frames, 6u);
  RobotClient again(ts.clientOptions());
  EXPECT_EQ(again.open(resumeRequest("store")).frames(), 6u);
  EXPECT_EQ(again.exportMap(true, false, false).snapshot(), six);
  EXPECT_FALSE(fs::exists(robot / "map-00000000000000000009.posemap"));  // the resume's commit cleaned up
}

}  // namespace
}  // namespace pose::test
