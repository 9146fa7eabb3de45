// The session state machine of Algorithm 1 on scripted replies (simulated clock).
#include <functional>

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
    options.skip_unchanged = false;  // Algorithm 1 as the paper has it (SessionSkipping below)
    obs.voxels = 100;
    session = std::make_unique<ObjectSession>(7, options, runner, [this](const CallRecord& r) { calls.push_back(r); });
  }
  std::function<Request(CallKind)> build = [](CallKind k) { return test::requestWithCandidates(k, 12); };
  void tickAt(double t) {
    obs.t_s = t;
    session->tick(obs, build);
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

// ---- consults only when they can change the answer (#18) ----------------------------

/// Candidates 1..n and sector 0 seen with the given tint.
Request requestWith(CallKind kind, int n, double tint) {
  Request r = test::requestWithCandidates(kind, n);
  SectorFacts sf;
  sf.sector = 0;
  sf.seen = true;
  sf.tint_fraction = tint;
  r.facts.sectors.push_back(sf);
  return r;
}

struct SkippingFixture : Fixture {
  int n = 12;
  double tint = 0.5;
  SkippingFixture() {
    options.idle_periods = 100;  // keep it from closing
    options.skip_unchanged = true;
    session = std::make_unique<ObjectSession>(7, options, runner, [this](const CallRecord& r) { calls.push_back(r); });
    build = [this](CallKind k) { return requestWith(k, n, tint); };
    provider.push(kKeep37, 1.0);
    tickAt(0.0);
    tickAt(1.0);  // the first verdict
  }
};

TEST(SessionSkipping, UnchangedInputsSendNoConsultAndRenewTheVerdict) {
  SkippingFixture f;
  ASSERT_EQ(f.session->state(), SessionState::kMonitoring);
  f.tickAt(61.0);  // T_ttl passed: the verdict expired
  EXPECT_EQ(f.session->state(), SessionState::kObserving);
  f.tickAt(62.0);  // a consult is due, but nothing it depends on changed
  EXPECT_EQ(f.session->state(), SessionState::kMonitoring);
  EXPECT_EQ(f.provider.requests.size(), 1u);
  EXPECT_EQ(f.session->consults(), 1);
  EXPECT_EQ(f.session->skippedConsults(), 1);
  ASSERT_TRUE(f.keep());
  EXPECT_EQ(*f.keep(), (std::vector<int>{3, 7}));
  EXPECT_NE(f.session->transitions().back().find("consult skipped"), std::string::npos);
}

TEST(SessionSkipping, ANewCandidateTriggersAConsult) {
  SkippingFixture f;
  f.n = 13;
  f.provider.push(kKeep37, 1.0);
  f.tickAt(61.0);
  f.tickAt(62.0);
  EXPECT_EQ(f.session->state(), SessionState::kConsulting);
  EXPECT_EQ(f.session->consults(), 2);
  EXPECT_EQ(f.session->skippedConsults(), 0);
}

TEST(SessionSkipping, ANewlyTintedSectorTriggersAConsult) {
  SkippingFixture f;
  f.tint = 0.5 + 0.05;  // within the 0.1 tolerance: still the same inputs
  f.tickAt(61.0);
  f.tickAt(62.0);
  EXPECT_EQ(f.session->skippedConsults(), 1);
  f.tint = 0.75;  // the sector's tint moved: the verdict may change
  f.provider.push(kKeep37, 1.0);
  f.tickAt(123.0);
  f.tickAt(124.0);
  EXPECT_EQ(f.session->state(), SessionState::kConsulting);
  EXPECT_EQ(f.session->consults(), 2);
  f.tickAt(125.0);
  EXPECT_EQ(f.provider.requests.size(), 2u);
}

TEST(SessionSkipping, DriftStillForcesAConsult) {
  SkippingFixture f;
  f.obs.centroid_W = Vector3d(0.6, 0, 0);  // beyond the 0.5 m tolerance
  f.provider.push(kKeep37, 1.0);
  f.tickAt(12.0);
  EXPECT_EQ(f.session->state(), SessionState::kObserving);
  f.tickAt(13.0);
  EXPECT_EQ(f.session->state(), SessionState::kConsulting);
  EXPECT_EQ(f.session->skippedConsults(), 0);
}

TEST(SessionSkipping, HeartbeatsStillFire) {
  SkippingFixture f;
  f.provider.push(kOk, 0.5);
  f.obs.voxels = 110;  // changed since the verdict: worth a heartbeat
  f.tickAt(7.0);
  f.tickAt(7.5);  // the deferred call runs when polled
  ASSERT_EQ(f.provider.requests.size(), 2u);
  EXPECT_EQ(f.provider.requests.back().kind, CallKind::kHeartbeat);
  EXPECT_EQ(f.session->heartbeats(), 1);
}

TEST(SessionSkipping, ASkipRenewsTheGrowthBaselineAndTheConsultClock) {
  SkippingFixture f;
  f.obs.voxels = 130;  // grew by 30 %: a consult falls due, but its inputs are the same
  f.tickAt(11.0);
  EXPECT_EQ(f.session->state(), SessionState::kObserving);
  f.tickAt(12.0);
  ASSERT_EQ(f.session->skippedConsults(), 1);
  EXPECT_EQ(f.session->history().voxels_at_last_consult, 130u);  // no "grew" heartbeat loop
  f.tickAt(20.0);  // T_c after the real consult but not after the skip: nothing due
  EXPECT_EQ(f.session->state(), SessionState::kMonitoring);
}

TEST(SessionSkipping, AConsultAfterAStaleHeartbeatIsAlwaysSent) {
  SkippingFixture f;
  f.provider.push(kStale, 0.5);
  f.obs.voxels = 110;  // worth a heartbeat
  f.tickAt(7.0);
  f.tickAt(8.0);  // "stale"
  ASSERT_EQ(f.session->state(), SessionState::kObserving);
  f.provider.push(kKeep37, 1.0);
  f.tickAt(11.0);  // the same inputs, but the verdict was judged stale
  EXPECT_EQ(f.session->state(), SessionState::kConsulting);
  EXPECT_EQ(f.session->skippedConsults(), 0);
  EXPECT_EQ(f.session->consults(), 2);
}

TEST(SessionSkipping, OffMeansEveryDueConsultIsSent) {
  Fixture f;
  f.options.idle_periods = 100;
  f.options.skip_unchanged = false;
  f.session = std::make_unique<ObjectSession>(7, f.options, f.runner);
  f.provider.push(kKeep37, 1.0);
  f.provider.push(kKeep37, 1.0);
  f.tickAt(0.0);
  f.tickAt(1.0);
  f.tickAt(61.0);
  f.tickAt(62.0);
  EXPECT_EQ(f.session->state(), SessionState::kConsulting);
  EXPECT_EQ(f.session->consults(), 2);
}

}  // namespace
}  // namespace pose::vlm
