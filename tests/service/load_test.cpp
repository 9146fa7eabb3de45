// pose_load's driver against a `pose serve` it starts: briefly, so that the soak tool itself
// is tested (its counts, its loss detection, its samples); the 10-minute figures are a
// benchmark in docs/benchmarks.md, not an assertion.
#include <gtest/gtest.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "common/test_tmp.hpp"
#include "load_run.hpp"
#include "pose/client/server_process.hpp"
#include "process_stat.hpp"

namespace pose::load {
namespace {

LoadOptions brief() {
  LoadOptions o;
  o.robots = 2;
  o.frame_rate_hz = 10.0;
  o.image_every = 5;
  o.duration_s = 3.0;
  o.warmup_s = 1.0;
  o.ack_every_s = 1.0;
  o.cast_rays_hz = 4.0;
  o.cast_rays = 2000;
  o.posture_hz = 2.0;
  o.posture_candidates = 3;
  o.sample_every_s = 0.5;
  o.loop_poses = 12;
  return o;
}

TEST(LoadTest, TwoRobotsStreamEveryFrameIntoTheirSessionsWhileQueriesRun) {
  const auto dir = test::freshTmpDir("load_lossless");
  client::ServerProcess server(POSE_BINARY, dir, dir / "state");
  const LoadOptions o = brief();
  const LoadReport r = runLoad(o, server.clientOptions(), server.pid());
  EXPECT_EQ(server.stop(), 0);
  ASSERT_EQ(r.robots.size(), 2u);
  for (const RobotTally& t : r.robots) {
    EXPECT_EQ(t.sent, 30u) << "one frame per slot of 0.1 s in 3 s, late or not";
    EXPECT_EQ(t.accepted, t.sent);
    EXPECT_EQ(t.rejected, 0u);
    EXPECT_TRUE(t.errors.empty()) << t.errors.front();
  }
  EXPECT_NE(r.robots[0].session_id, r.robots[1].session_id);
  ASSERT_EQ(r.queries.size(), 2u);
  for (const QueryTally& q : r.queries) {
    EXPECT_GE(q.calls, 1u) << q.rpc;
    EXPECT_EQ(q.failed, 0u) << q.rpc << ": " << (q.errors.empty() ? "" : q.errors.front());
    EXPECT_LE(q.p50_ms, q.p95_ms);
    EXPECT_LE(q.p95_ms, q.p99_ms);
    EXPECT_LE(q.p99_ms, q.max_ms);
  }
  EXPECT_TRUE(r.lossless());
  ASSERT_GE(r.samples.size(), 4u);
  for (const ProcessSample& s : r.samples) EXPECT_GT(s.server_rss_mb, 1.0);
  EXPECT_GT(r.rss_at_warmup_mb, 1.0);
  EXPECT_LE(r.samples.back().frames_sent, 60u);
  const nlohmann::json j = nlohmann::json::parse(reportJson(r));
  EXPECT_TRUE(j["lossless"].get<bool>());
  EXPECT_EQ(j["robots"][1]["accepted"].get<uint64_t>(), 30u);
  EXPECT_NE(samplesCsv(r).find("t_s,server_cpu_pct"), std::string::npos);
}

TEST(LoadTest, FramesTheServerRejectsAreCountedAsLosses) {
  const auto dir = test::freshTmpDir("load_rejected");
  client::ServerProcess server(POSE_BINARY, dir, dir / "state", 5.0,
                               {"--max-frame-points", "1000"});
  LoadOptions o = brief();
  o.robots = 1;
  o.duration_s = 1.0;
  o.cast_rays_hz = 0;
  o.posture_hz = 0;
  const LoadReport r = runLoad(o, server.clientOptions(), server.pid());
  ASSERT_EQ(r.robots.size(), 1u);
  EXPECT_EQ(r.robots[0].sent, 10u);
  EXPECT_EQ(r.robots[0].accepted, 0u);
  EXPECT_EQ(r.robots[0].rejected, 10u);
  ASSERT_FALSE(r.robots[0].errors.empty());
  EXPECT_NE(r.robots[0].errors.front().find("1000"), std::string::npos)
      << r.robots[0].errors.front();
  EXPECT_FALSE(r.lossless());
  EXPECT_NE(reportTable(r).find("LOSSES"), std::string::npos);
}

TEST(LoadTest, AServerThatIsNotThereFailsAtOpen) {
  client::ClientOptions c;
  c.target = "127.0.0.1:1";
  c.deadline_s = 2.0;
  LoadOptions o = brief();
  EXPECT_THROW(runLoad(o, c, 0), client::RpcError);
  o.robots = 0;
  EXPECT_THROW(runLoad(o, c, 0), InvalidArgument);
}

TEST(LoadTest, QuantilesAreNearestRank) {
  EXPECT_EQ(quantile({}, 0.5), 0.0);
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) v.push_back(i);
  EXPECT_EQ(quantile(v, 0.50), 50.0);
  EXPECT_EQ(quantile(v, 0.95), 95.0);
  EXPECT_EQ(quantile(v, 0.99), 99.0);
  EXPECT_EQ(quantile(v, 1.0), 100.0);
  EXPECT_EQ(quantile(v, 0.0), 1.0);
  EXPECT_EQ(quantile({7.0}, 0.99), 7.0);
}

TEST(LoadTest, ProcessStatReadsThisProcessAndNotAGoneOne) {
  const std::optional<ProcessStat> self = readProcessStat(getpid());
  ASSERT_TRUE(self.has_value());
  EXPECT_GT(self->rss_mb, 1.0);
  EXPECT_GE(self->cpu_s, 0.0);
  EXPECT_FALSE(readProcessStat(0x7ffffff0).has_value());
}

}  // namespace
}  // namespace pose::load
