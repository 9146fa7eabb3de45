// The OpenAI-compatible client against a loopback Chat Completions server: good replies,
// unknown ids, malformed bodies, server errors, timeouts and replies that come too late.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include <nlohmann/json.hpp>

#include "pose/core/error.hpp"
#include "pose/vlm/providers.hpp"
#include "pose/vlm/session.hpp"
#include "vlm/loopback_server.hpp"
#include "vlm/scripted_provider.hpp"

namespace pose::vlm {
namespace {

using test::chatReply;
using test::LoopbackServer;
using test::Response;

Request consultRequest() {
  Request r = test::requestWithCandidates(CallKind::kConsult, 6);
  r.model = "test-model";
  r.system = "system text";
  r.schema_name = "verdict";
  r.json_schema = verdictSchema(3);
  r.max_completion_tokens = 321;
  Image im;
  im.name = "map_crop";
  im.png = {0x89, 'P', 'N', 'G'};
  im.width = 4;
  im.height = 4;
  r.images.push_back(im);
  return r;
}

HttpOptions optionsFor(const LoopbackServer& s) {
  HttpOptions o;
  o.base_url = s.baseUrl();
  o.api_key = "sk-test";
  o.connect_timeout_s = 2.0;
  o.read_timeout_s = 5.0;
  return o;
}

TEST(OpenAiProvider, GoodReplyWithUsage) {
  LoopbackServer server([](const httplib::Request&) {
    return Response{200, chatReply(R"({"keep": [2], "confidence": 0.7, "reason": "r", "done": false})")};
  });
  OpenAiCompatibleProvider p(optionsFor(server));
  const Reply r = p.complete(consultRequest());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.usage.prompt_tokens, 1234);
  EXPECT_EQ(r.usage.completion_tokens, 56);
  EXPECT_FALSE(r.usage.estimated);
  EXPECT_GE(r.latency_s, 0.0);
  // What went over the wire: the Chat Completions shape every compatible server accepts.
  const nlohmann::json body = nlohmann::json::parse(server.lastBody());
  EXPECT_EQ(body["model"], "test-model");
  EXPECT_EQ(body["max_completion_tokens"], 321);
  EXPECT_EQ(body["response_format"]["type"], "json_schema");
  EXPECT_EQ(body["response_format"]["json_schema"]["name"], "verdict");
  EXPECT_EQ(body["messages"][0]["role"], "system");
  const auto& content = body["messages"][1]["content"];
  ASSERT_EQ(content.size(), 2u);
  EXPECT_EQ(content[1]["type"], "image_url");
  EXPECT_EQ(content[1]["image_url"]["url"], "data:image/png;base64," + base64Encode({0x89, 'P', 'N', 'G'}));
  EXPECT_EQ(server.lastAuthorization(), "Bearer sk-test");
}

TEST(OpenAiProvider, MissingUsageIsEstimated) {
  LoopbackServer server([](const httplib::Request&) { return Response{200, chatReply("{}", false)}; });
  OpenAiCompatibleProvider p(optionsFor(server));
  const Reply r = p.complete(consultRequest());
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_TRUE(r.usage.estimated);
  EXPECT_GT(r.usage.prompt_tokens, 0);
}

TEST(OpenAiProvider, TokenLimitFieldIsConfigurable) {
  LoopbackServer server([](const httplib::Request&) { return Response{200, chatReply("{}")}; });
  HttpOptions o = optionsFor(server);
  o.token_limit_field = "max_tokens";
  OpenAiCompatibleProvider p(o);
  ASSERT_TRUE(p.complete(consultRequest()).ok);
  const nlohmann::json body = nlohmann::json::parse(server.lastBody());
  EXPECT_EQ(body["max_tokens"], 321);
  EXPECT_FALSE(body.contains("max_completion_tokens"));
}

TEST(OpenAiProvider, ServerErrorIsAFailedCall) {
  LoopbackServer server([](const httplib::Request&) { return Response{500, R"({"error": "overloaded"})"}; });
  OpenAiCompatibleProvider p(optionsFor(server));
  const Reply r = p.complete(consultRequest());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("HTTP 500"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("overloaded"), std::string::npos) << r.error;
}

TEST(OpenAiProvider, MalformedBodyIsAFailedCall) {
  LoopbackServer server([](const httplib::Request&) { return Response{200, "{\"choices\": [}"}; });
  OpenAiCompatibleProvider p(optionsFor(server));
  const Reply r = p.complete(consultRequest());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("not a Chat Completions reply"), std::string::npos) << r.error;
}

TEST(OpenAiProvider, AReplyPastSixteenMiBIsCutOffAndAFailedCall) {
  LoopbackServer server([](const httplib::Request&) { return Response{200, std::string(size_t{20} << 20, ' ')}; });
  OpenAiCompatibleProvider p(optionsFor(server));
  const Reply r = p.complete(consultRequest());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("passed 16 MiB"), std::string::npos) << r.error;
}

TEST(OpenAiProvider, TimeoutIsAFailedCall) {
  LoopbackServer server([](const httplib::Request&) { return Response{200, chatReply("{}"), 2.0}; });
  HttpOptions o = optionsFor(server);
  o.read_timeout_s = 0.3;
  OpenAiCompatibleProvider p(o);
  const Reply r = p.complete(consultRequest());
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("imeout"), std::string::npos) << r.error;
  EXPECT_LT(r.latency_s, 1.9);
}

TEST(OpenAiProvider, NothingListeningIsAFailedCall) {
  HttpOptions o;
  o.base_url = "http://127.0.0.1:9/v1";  // discard port: refused
  o.connect_timeout_s = 1.0;
  const Reply r = OpenAiCompatibleProvider(o).complete(consultRequest());
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.error.empty());
}

double wallNow() {
  static const auto t0 = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Ticks a wall-clock session until `done` or the deadline; returns whether `done` held.
template <typename Done>
bool tickUntil(ObjectSession& s, SessionObservation& obs, Done done, double timeout_s) {
  const double end = wallNow() + timeout_s;
  while (wallNow() < end) {
    obs.t_s = wallNow();
    s.tick(obs, [](CallKind) { return consultRequest(); });
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

TEST(OpenAiSession, UnknownIdsAreDroppedAndTheRestKept) {
  LoopbackServer server([](const httplib::Request&) {
    return Response{200, chatReply(R"({"keep": [2, 99, 5], "confidence": 0.6, "reason": "r", "done": false})")};
  });
  OpenAiCompatibleProvider p(optionsFor(server));
  CallRunner runner(p, Clock::kWallClock);
  SessionOptions so;
  so.clock = Clock::kWallClock;
  std::vector<CallRecord> calls;
  ObjectSession s(1, so, runner, [&](const CallRecord& r) { calls.push_back(r); });
  SessionObservation obs;
  obs.voxels = 100;
  ASSERT_TRUE(tickUntil(s, obs, [&] { return s.state() == SessionState::kMonitoring; }, 10.0));
  ASSERT_TRUE(s.verdict());
  EXPECT_EQ(s.verdict()->keep, (std::vector<int>{2, 5}));
  EXPECT_EQ(s.verdict()->dropped_unknown, 1);
  EXPECT_FALSE(s.usage().estimated);
}

TEST(OpenAiSession, SlowReplyAfterTheVerdictExpiredIsDiscardedWhileThePlannerFallsBack) {
  std::atomic<int> call{0};
  LoopbackServer server([&](const httplib::Request&) {
    const bool slow = call++ > 0;  // the first reply is quick, the second one too slow
    return Response{200, chatReply(R"({"keep": [1], "confidence": 0.6, "reason": "r", "done": false})"), slow ? 1.2 : 0.0};
  });
  OpenAiCompatibleProvider p(optionsFor(server));
  CallRunner runner(p, Clock::kWallClock);
  SessionOptions so;
  so.clock = Clock::kWallClock;
  so.ttl_s = 0.6;
  so.consult_period_s = 0.1;
  so.idle_periods = 1000;
  so.skip_unchanged = false;  // the same inputs every time: each due consult must go out
  std::vector<CallRecord> calls;
  ObjectSession s(1, so, runner, [&](const CallRecord& r) { calls.push_back(r); });
  SessionObservation obs;
  obs.voxels = 100;
  ASSERT_TRUE(tickUntil(s, obs, [&] { return s.state() == SessionState::kMonitoring; }, 10.0));
  // The verdict expires; the session consults again and the reply takes longer than T_ttl.
  bool fell_back_while_pending = false;
  ASSERT_TRUE(tickUntil(
      s, obs,
      [&] {
        if (s.callPending() && !s.keep(obs.t_s, obs.centroid_W)) fell_back_while_pending = true;
        return calls.size() >= 2;
      },
      10.0));
  EXPECT_TRUE(fell_back_while_pending);  // the planner ran on the geometric default meanwhile
  EXPECT_EQ(calls[1].outcome, "late");
  EXPECT_EQ(s.state(), SessionState::kObserving);
  EXPECT_FALSE(s.keep(obs.t_s, obs.centroid_W));
}

TEST(CachedProvider, RecordThenReplayGivesTheSameReplies) {
  const std::string path = std::string(std::getenv("POSE_TEST_TMP") ? std::getenv("POSE_TEST_TMP") : "/tmp") + "/vlm_cache.jsonl";
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::filesystem::remove(path);
  LoopbackServer server([](const httplib::Request&) {
    return Response{200, chatReply(R"({"keep": [3], "confidence": 0.5, "reason": "r", "done": true})")};
  });
  const Request req = consultRequest();
  Reply recorded;
  {
    CachedProvider rec(std::make_unique<OpenAiCompatibleProvider>(optionsFor(server)), path, CachedProvider::Mode::kRecord);
    recorded = rec.complete(req);
    ASSERT_TRUE(recorded.ok) << recorded.error;
  }
  CachedProvider replay(nullptr, path, CachedProvider::Mode::kReplay);
  EXPECT_EQ(replay.cached(), 1u);
  const Reply again = replay.complete(req);
  ASSERT_TRUE(again.ok) << again.error;
  EXPECT_EQ(again.content, recorded.content);
  EXPECT_EQ(again.usage.total(), recorded.usage.total());
  EXPECT_DOUBLE_EQ(again.latency_s, recorded.latency_s);
  EXPECT_EQ(server.requests(), 1);
  Request other = req;
  other.text += " changed";
  const Reply miss = replay.complete(other);
  EXPECT_FALSE(miss.ok);
  EXPECT_NE(miss.error.find("not in the replay cache"), std::string::npos);
  EXPECT_THROW(CachedProvider(nullptr, path + ".missing", CachedProvider::Mode::kReplay), IoError);
}

TEST(ProviderConfig, UnknownKindIsRefused) {
  ProviderConfig c;
  c.kind = "gpt";
  EXPECT_THROW(makeProvider(c), InvalidArgument);
  c.kind = "replay";
  EXPECT_THROW(makeProvider(c), InvalidArgument);  // no cache file
}

}  // namespace
}  // namespace pose::vlm
