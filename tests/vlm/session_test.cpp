// The session state machine of Algorithm 1 on scripted replies (simulated clock).
#include <gtest/gtest.h>

#include "pose/vlm/session.hpp"
#include "vlm/scripted_provider.hpp"

namespace pose::vlm {
namespace {

using test::ScriptedProvider;

const char* kKeep37 = R"({"keep": [3, 7], "confidence": 0.8, "reason": "r", "done": false})";
const char* kOk = R"({"status": "ok", "reason": "fine"})";
const char* kStale = R"({"status": "stale", "reason": "moved"})";

struct Fixture {
  ScriptedProvider provider;
  CallRunner runner{provider, Clock::kSimulated};
  SessionOptions options;
  std::vector<CallRecord> calls;
  std::unique_ptr<ObjectSession> session;
  SessionObservation obs;
  Fixture() {
    options.consult_period_s = 10;
    options.ttl_s = 60;
    options.heartbeat_period_s = 5;
    options.idle_periods = 3;
    options.retry_wait_s = 120;
    obs.voxels = 100;
    session = std::make_unique<ObjectSession>(7, options, runner, [this](const CallRecord& r) { calls.push_back(r); });
  }
  void tickAt(double t) {
    obs.t_s = t;
    session->tick(obs, [](CallKind k) { return test::requestWithCandidates(k, 12); });
  }
  std::optional<std::vector<int>> keep() const { return session->keep(obs.t_s, obs.centroid_W); }
};

TEST(Session, ConsultIsAsynchronousAndTheVerdictIsPublishedWhenReady) {
  Fixture f;
  f.provider.push(kKeep37, 3.0);
  EXPECT_EQ(f.session->state(), SessionState::kObserving);
  f.tickAt(0.0);
  EXPECT_EQ(f.session->state(), SessionState::kConsulting);
  EXPECT_FALSE(f.keep());  // no verdict yet: geometric default
  f.tickAt(2.0);           // the reply takes 3 s of simulated time
  EXPECT_EQ(f.session->state(), SessionState::kConsulting);
  f.tickAt(3.0);
  EXPECT_EQ(f.session->state(), SessionState::kMonitoring);
  ASSERT_TRUE(f.keep());
  EXPECT_EQ(*f.keep(), (std::vector<int>{3, 7}));
  ASSERT_EQ(f.calls.size(), 1u);
  EXPECT_EQ(f.calls[0].outcome, "accepted");
  EXPECT_EQ(f.session->history().records.size(), 1u);
}

TEST(Session, ApiFailureWaitsThenRetries) {
  Fixture f;
  f.provider.push("", 1.0, /*ok=*/false);
  f.provider.push(kKeep37, 1.0);
  f.tickAt(0.0);
  f.tickAt(1.0);  // failed
  EXPECT_EQ(f.session->state(), SessionState::kConsulting);
  EXPECT_EQ(f.session->failures(), 1);
  EXPECT_FALSE(f.session->callPending());
  f.tickAt(100.0);  // still waiting out the 120 s
  EXPECT_EQ(f.provider.requests.size(), 1u);
  f.tickAt(121.0);  // retried
  EXPECT_TRUE(f.session->callPending());
  EXPECT_EQ(f.session->consults(), 2);
  f.tickAt(122.0);
  EXPECT_EQ(f.session->state(), SessionState::kMonitoring);
  EXPECT_TRUE(f.keep());
  EXPECT_EQ(f.calls[0].outcome.rfind("failed", 0), 0u);
}

TEST(Session, UnparseableReplyIsAFailedCall) {
  Fixture f;
  f.provider.push("keep 3 please", 1.0);
  f.tickAt(0.0);
  f.tickAt(1.0);
  EXPECT_EQ(f.session->state(), SessionState::kConsulting);
  EXPECT_EQ(f.session->failures(), 1);
  EXPECT_FALSE(f.keep());
}

TEST(Session, HeartbeatOtherThanOkReturnsToObserving) {
  Fixture f;
  f.provider.push(kKeep37, 1.0);
  f.provider.push(kOk, 0.5);
  f.provider.push(kStale, 0.5);
  f.tickAt(0.0);
  f.tickAt(1.0);
  ASSERT_EQ(f.session->state(), SessionState::kMonitoring);
  f.obs.voxels = 105;  // something changed: a heartbeat is due after the period
  f.tickAt(4.0);
  EXPECT_EQ(f.session->heartbeats(), 0);  // period not yet passed
  f.tickAt(6.0);
  EXPECT_EQ(f.session->heartbeats(), 1);
  f.tickAt(6.5);
  ASSERT_EQ(f.provider.requests.size(), 2u);
  EXPECT_EQ(f.provider.requests[1].kind, CallKind::kHeartbeat);
  EXPECT_EQ(f.session->state(), SessionState::kMonitoring);  // "ok"
  f.obs.voxels = 110;
  f.tickAt(12.0);
  f.tickAt(12.5);  // "stale"
  EXPECT_EQ(f.session->state(), SessionState::kObserving);
  EXPECT_TRUE(f.keep());  // the previous verdict stays in force until the next one
  EXPECT_EQ(f.session->heartbeats(), 2);
}

TEST(Session, NoHeartbeatWhenNothingChanged) {
  Fixture f;
  f.provider.push(kKeep37, 1.0);
  f.tickAt(0.0);
  f.tickAt(1.0);
  for (double t = 2; t < 25; t += 1) f.tickAt(t);
  EXPECT_EQ(f.session->heartbeats(), 0);
}

TEST(Session, NewObjectNearbyReturnsToObserving) {
  Fixture f;
  f.provider.push(kKeep37, 1.0);
  f.tickAt(0.0);
  f.tickAt(1.0);
  f.obs.new_object_nearby = true;
  f.tickAt(2.0);
  EXPECT_EQ(f.session->state(), SessionState::kObserving);
}

TEST(Session, VerdictExpiresAfterTtl) {
  Fixture f;
  f.options.idle_periods = 100;  // keep it from closing first
  f.session = std::make_unique<ObjectSession>(7, f.options, f.runner);
  f.provider.push(kKeep37, 1.0);
  f.tickAt(0.0);
  f.tickAt(1.0);
  f.obs.t_s = 59.0;
  EXPECT_TRUE(f.keep());
  f.obs.t_s = 61.0;  // 60 s after the request it judged
  EXPECT_FALSE(f.keep());
  f.tickAt(61.0);
  EXPECT_EQ(f.session->state(), SessionState::kObserving);
}

TEST(Session, CentroidDriftInvalidatesTheVerdict) {
  Fixture f;
  f.provider.push(kKeep37, 1.0);
  f.tickAt(0.0);
  f.tickAt(1.0);
  f.obs.centroid_W = Vector3d(0.4, 0, 0);
  EXPECT_TRUE(f.keep());
  f.obs.centroid_W = Vector3d(0.6, 0, 0);  // beyond the 0.5 m tolerance
  EXPECT_FALSE(f.keep());
  f.tickAt(2.0);
  EXPECT_EQ(f.session->state(), SessionState::kObserving);
}

TEST(Session, ReplyMadeStaleByDriftIsDiscarded) {
  Fixture f;
  f.provider.push(kKeep37, 5.0);
  f.tickAt(0.0);
  f.obs.centroid_W = Vector3d(1.0, 0, 0);
  f.tickAt(5.0);
  EXPECT_EQ(f.session->state(), SessionState::kObserving);
  EXPECT_FALSE(f.session->verdict());
  EXPECT_EQ(f.calls.back().outcome, "drifted");
}

TEST(Session, LateReplyIsDiscarded) {
  Fixture f;
  f.provider.push(kKeep37, 90.0);  // slower than T_ttl
  f.tickAt(0.0);
  f.tickAt(90.0);
  EXPECT_EQ(f.session->state(), SessionState::kObserving);
  EXPECT_FALSE(f.keep());
  EXPECT_EQ(f.calls.back().outcome, "late");
}

TEST(Session, IdleSessionClosesKeepsItsVerdictAndReopensOnGrowth) {
  Fixture f;
  f.provider.push(kKeep37, 1.0);
  f.provider.push(R"({"keep": [], "confidence": 0.9, "reason": "done", "done": true})", 1.0);
  f.tickAt(0.0);
  f.tickAt(1.0);
  f.tickAt(29.0);
  EXPECT_EQ(f.session->state(), SessionState::kMonitoring);
  f.tickAt(30.0);  // 3 periods of 10 s without a consult
  EXPECT_EQ(f.session->state(), SessionState::kClosed);
  f.obs.t_s = 500.0;
  ASSERT_TRUE(f.keep());  // closed: the verdict does not expire
  f.obs.voxels = 200;     // the object grew by more than regrow_fraction
  f.tickAt(500.0);
  EXPECT_EQ(f.session->state(), SessionState::kObserving);
  f.tickAt(501.0);
  EXPECT_EQ(f.session->state(), SessionState::kConsulting);
  f.tickAt(502.0);
  ASSERT_TRUE(f.keep());
  EXPECT_TRUE(f.keep()->empty());
  EXPECT_TRUE(f.session->verdict()->done);
  EXPECT_EQ(f.session->consults(), 2);
}

TEST(Session, ConsultWaitsForTheConsultPeriod) {
  Fixture f;
  f.provider.push(kKeep37, 1.0);
  f.provider.push(kKeep37, 1.0);
  f.tickAt(0.0);
  f.tickAt(1.0);
  f.obs.new_object_nearby = true;
  f.tickAt(2.0);  // back to OBSERVING
  f.obs.new_object_nearby = false;
  f.tickAt(5.0);
  EXPECT_EQ(f.session->state(), SessionState::kObserving);  // T_c not yet passed
  f.tickAt(10.0);
  EXPECT_EQ(f.session->state(), SessionState::kConsulting);
}

TEST(Session, PromptCarriesTheConsultHistory) {
  Fixture f;
  f.provider.push(kKeep37, 1.0);
  f.tickAt(0.0);
  f.tickAt(1.0);
  EXPECT_EQ(f.session->history().consult_count, 1);
  ASSERT_EQ(f.session->history().records.size(), 1u);
  EXPECT_EQ(f.session->history().records[0].keep, (std::vector<int>{3, 7}));
}

}  // namespace
}  // namespace pose::vlm
