// The methods with VLM use (pose, vlm-at-arrival) in simulated missions: with the offline
// provider by default, through a loopback Chat Completions server, and deterministically.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <mutex>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pose/methods/methods.hpp"
#include "pose/sim/mission_output.hpp"
#include "vlm/loopback_server.hpp"

#include "common/sim_worlds.hpp"
#include "common/test_tmp.hpp"
namespace pose::methods {
namespace {

using pose::test::oneTargetWorld;

namespace fs = std::filesystem;


fs::path tmpDir(const std::string& name) { return test::freshTmpDir(name); }

struct MethodRun {
  sim::MissionResult result;
  std::unique_ptr<PlannerTour> tour;
  std::string metrics;  ///< metrics.json without compute
};

MethodRun runWith(const std::string& method, const sim::SimWorld& world, const RunSettings& settings, uint64_t seed = 1,
            double time_limit_s = 1200.0) {
  const sim::SpotParams spot = methods::builtinProfile(world.spec.profile).spot;
  const sim::GroundTruth truth = sim::buildGroundTruth(world, spot, {});
  sim::MissionOptions o;
  o.seed = seed;
  o.time_limit_s = time_limit_s;
  MethodRun run;
  run.tour = makePlannerTour(method, world, spot, seed, settings, /*use_environment=*/false);
  run.result = sim::runMission(world, truth, spot, *run.tour, o);
  nlohmann::json j = nlohmann::json::parse(sim::metricsJson(run.result, truth));
  j.erase("compute");
  run.metrics = j.dump();
  return run;
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(PoseMethod, OfflineVerdictsPruneVisitsAndEveryCallIsSaved) {
  const sim::SimWorld world = oneTargetWorld();
  RunSettings settings;
  settings.out_dir = tmpDir("pose_offline").string();
  const MethodRun pose = runWith("pose", world, settings);
  const MethodRun no_pruning = runWith("pose-wo-vp", world, {});
  const sim::MissionResult& r = pose.result;
  EXPECT_TRUE(r.metrics.finished) << r.metrics.end_reason;
  EXPECT_GE(r.metrics.c_s, 0.90);
  ASSERT_TRUE(r.metrics.vlm);
  EXPECT_FALSE(r.metrics.vlm->provider_is_model);
  EXPECT_NE(r.metrics.vlm->provider.find("not a model"), std::string::npos);
  EXPECT_GE(r.metrics.vlm->consults, 1u);
  EXPECT_EQ(r.metrics.vlm->failures, 0u);
  EXPECT_GT(r.metrics.tokens_k, 0.0);
  EXPECT_TRUE(r.metrics.vlm->tokens_estimated);
  EXPECT_LT(pose.tour->executor().visitedSemanticViewpoints(), no_pruning.tour->executor().visitedSemanticViewpoints());
  const nlohmann::json m = nlohmann::json::parse(pose.metrics);
  EXPECT_NE(m["vlm"]["note"].get<std::string>().find("verdicts from geometric cover (not a model)"), std::string::npos);

  // The run folder holds every call: prompt, images, reply.
  const fs::path vlm_dir = fs::path(settings.out_dir) / "vlm";
  std::ifstream index(vlm_dir / "calls.jsonl");
  std::string line;
  size_t calls = 0;
  bool saw_consult = false;
  while (std::getline(index, line)) {
    ++calls;
    const nlohmann::json c = nlohmann::json::parse(line);
    const fs::path dir = vlm_dir / c["call"].get<std::string>();
    ASSERT_TRUE(fs::exists(dir / "prompt.txt")) << dir;
    ASSERT_TRUE(fs::exists(dir / "reply.json")) << dir;
    for (const auto& im : c["images"]) {
      const cv::Mat img = cv::imread((dir / im["file"].get<std::string>()).string(), cv::IMREAD_COLOR);
      ASSERT_FALSE(img.empty()) << im;
      EXPECT_EQ(img.cols, im["width"].get<int>());
      EXPECT_EQ(img.rows, im["height"].get<int>());
      const std::string file = im["file"];
      if (file == "map_crop.png") {
        EXPECT_LE(std::max(img.cols, img.rows), 512);
      } else if (file.rfind("sector_", 0) == 0) {
        EXPECT_EQ(std::max(img.cols, img.rows), 256);
      }
    }
    if (c["kind"] == "consult") {
      saw_consult = true;
      EXPECT_LE(c["images"].size(), 4u);  // the map crop and up to three sector images
      const std::string prompt = readFile(dir / "prompt.txt");
      for (const char* field : {"## Sensor geometry", "class 'machine'", "Mapped history", "## Sector observation states",
                                "## Previous consults", "## Candidate table", "reach at pitch -30", "Guardrail",
                                "\"keep\""}) {
        EXPECT_NE(prompt.find(field), std::string::npos) << field << " missing from " << dir;
      }
    }
  }
  EXPECT_TRUE(saw_consult);
  // Every answered call is saved; a session may have one call still out when the run ends.
  EXPECT_LE(calls, r.metrics.vlm->consults + r.metrics.vlm->heartbeats);
  EXPECT_GE(calls + r.metrics.vlm->sessions, r.metrics.vlm->consults + r.metrics.vlm->heartbeats);
}

TEST(PoseMethod, SameSeedSameMission) {
  const sim::SimWorld world = oneTargetWorld();
  EXPECT_EQ(runWith("pose", world, {}, 3, 150.0).metrics, runWith("pose", world, {}, 3, 150.0).metrics);
}

TEST(VlmAtArrival, AsksOnEveryArrivalAndWaitsForTheReply) {
  const sim::SimWorld world = oneTargetWorld();
  const MethodRun run = runWith("vlm-at-arrival", world, {});
  const sim::MissionResult& r = run.result;
  EXPECT_GE(r.metrics.c_s, 0.90);
  ASSERT_TRUE(r.metrics.vlm);
  EXPECT_EQ(r.metrics.vlm->arrivals, run.tour->executor().visitedSemanticViewpoints());
  EXPECT_GT(r.metrics.vlm->arrivals, 0u);
  EXPECT_GT(r.metrics.tokens_k, 0.0);
  EXPECT_GT(r.metrics.n_post, 0);  // the offline rules pick the posture of highest gain
  bool waited = false;
  for (const auto& e : r.outputs.events) waited |= e.second.find("arrival advice") != std::string::npos;
  EXPECT_TRUE(waited);
}

TEST(PoseMethod, KeepsExploringWhenTheEndpointFails) {
  vlm::test::LoopbackServer server(
      [](const httplib::Request&) { return vlm::test::Response{500, R"({"error": "down"})"}; });
  const sim::SimWorld world = oneTargetWorld();
  RunSettings settings;
  settings.provider.kind = "openai";
  settings.provider.http.base_url = server.baseUrl();
  const MethodRun run = runWith("pose", world, settings);
  EXPECT_GE(run.result.metrics.c_s, 0.90);  // fallback: the geometric default, every sector
  ASSERT_TRUE(run.result.metrics.vlm);
  EXPECT_GT(run.result.metrics.vlm->failures, 0u);
  EXPECT_GT(server.requests(), 0);
  const MethodRun geometric = runWith("pose-wo-vp", world, {});
  EXPECT_EQ(run.tour->executor().visitedSemanticViewpoints(), geometric.tour->executor().visitedSemanticViewpoints());
}

TEST(PoseMethod, ModelVerdictsThroughTheEndpointAreFollowed) {
  // A "model" that declares every object done at once: no semantic viewpoint is visited.
  vlm::test::LoopbackServer server([](const httplib::Request& req) {
    const bool heartbeat = req.body.find("\"heartbeat\"") != std::string::npos;
    return vlm::test::Response{200, vlm::test::chatReply(heartbeat ? R"({"status": "ok", "reason": "fine"})"
                                                                   : R"({"keep": [], "confidence": 0.9, "reason": "seen enough", "done": true})")};
  });
  const sim::SimWorld world = oneTargetWorld();
  RunSettings settings;
  settings.provider.kind = "openai";
  settings.provider.http.base_url = server.baseUrl();
  const MethodRun run = runWith("pose", world, settings, 1, 300.0);
  ASSERT_TRUE(run.result.metrics.vlm);
  EXPECT_TRUE(run.result.metrics.vlm->provider_is_model);
  EXPECT_FALSE(run.result.metrics.vlm->tokens_estimated);  // the server reported usage
  EXPECT_EQ(run.result.metrics.vlm->failures, 0u);
  EXPECT_LE(run.tour->executor().visitedSemanticViewpoints(), 1u);  // before the first reply at most
}

/// The wire path's client: posts every call over HTTP, and leaves the request's structured
/// facts (which never go over the wire) where the loopback "model" can find them.
class TappedHttpProvider : public vlm::Provider {
 public:
  struct Tap {
    std::mutex mutex;
    std::map<std::string, vlm::Request> by_text;  ///< user text -> the request
  };
  TappedHttpProvider(const vlm::HttpOptions& http, Tap& tap) : http_(http), tap_(tap) {}
  vlm::Reply complete(const vlm::Request& request) override {
    {
      std::lock_guard<std::mutex> lock(tap_.mutex);
      tap_.by_text[request.text] = request;
    }
    return http_.complete(request);
  }
  std::string name() const override { return http_.name(); }
  bool isModel() const override { return http_.isModel(); }

 private:
  vlm::OpenAiCompatibleProvider http_;
  Tap& tap_;
};

/// A pose mission whose planner tour asks `provider`, built as makePlannerTour does.
MethodRun runPoseWith(std::unique_ptr<vlm::Provider> provider, const sim::SimWorld& world, uint64_t seed) {
  const sim::SpotParams spot = methods::builtinProfile(world.spec.profile).spot;
  const sim::GroundTruth truth = sim::buildGroundTruth(world, spot, {});
  const planning::PlannerConfig config = plannerConfig("pose", world, seed);
  const planning::RobotModel robot = robotModel(spot);
  const vlm::VlmConfig v = vlmConfig(config, MissionBrief::fromWorld(world), robot);
  sim::MissionOptions o;
  o.seed = seed;
  o.time_limit_s = 400.0;
  MethodRun run;
  run.tour = std::make_unique<PlannerTour>(config, robot, planning::ExecutorOptions{}, v, std::move(provider),
                                           /*pruning=*/true, /*arrival=*/false);
  run.result = sim::runMission(world, truth, spot, *run.tour, o);
  nlohmann::json j = nlohmann::json::parse(sim::metricsJson(run.result, truth));
  j.erase("compute");
  j["vlm"].erase("provider");  // who answered differs, nothing else may
  j["vlm"].erase("provider_is_model");
  j["vlm"].erase("note");
  j["vlm"].erase("tokens_estimated");
  run.metrics = j.dump();
  return run;
}

TEST(PoseMethod, GeometricVerdictsThroughTheWireGiveTheOfflineMission) {
  // The loopback "model" answers each call with the geometric provider's verdict on the
  // facts of that very request and reports the usage the estimator gives; the client
  // reports modeled latency. Same decisions through JSON over HTTP, the reply's
  // validation and the session's parsing: the same mission.
  TappedHttpProvider::Tap tap;
  vlm::GeometricProvider geometric;
  size_t served = 0, kept_some = 0;  // under tap.mutex
  vlm::test::LoopbackServer server([&](const httplib::Request& req) {
    const nlohmann::json body = nlohmann::json::parse(req.body);
    const std::string text = body.at("messages").at(1).at("content").at(0).at("text").get<std::string>();
    vlm::Request original;
    {
      std::lock_guard<std::mutex> lock(tap.mutex);
      const auto it = tap.by_text.find(text);
      if (it == tap.by_text.end()) return vlm::test::Response{500, R"({"error": "unknown request"})"};
      original = it->second;
      ++served;
    }
    const vlm::Reply r = geometric.complete(original);
    {
      std::lock_guard<std::mutex> lock(tap.mutex);
      if (original.kind == vlm::CallKind::kConsult && !nlohmann::json::parse(r.content)["keep"].empty()) ++kept_some;
    }
    nlohmann::json reply = nlohmann::json::parse(vlm::test::chatReply(r.content));
    reply["usage"] = {{"prompt_tokens", r.usage.prompt_tokens},
                      {"completion_tokens", r.usage.completion_tokens},
                      {"total_tokens", r.usage.total()}};
    return vlm::test::Response{200, reply.dump()};
  });
  vlm::HttpOptions http;
  http.base_url = server.baseUrl();
  http.modeled_latency = true;
  const sim::SimWorld world = oneTargetWorld();
  const MethodRun wire = runPoseWith(std::make_unique<TappedHttpProvider>(http, tap), world, 2);
  const MethodRun offline = runPoseWith(std::make_unique<vlm::GeometricProvider>(), world, 2);
  ASSERT_TRUE(wire.result.metrics.vlm);
  EXPECT_TRUE(wire.result.metrics.vlm->provider_is_model);
  EXPECT_FALSE(wire.result.metrics.vlm->tokens_estimated);  // the server reported usage
  EXPECT_EQ(wire.result.metrics.vlm->failures, 0u);
  EXPECT_GE(wire.result.metrics.vlm->consults, 1u);
  // Every answered call went over the wire (one submitted as the mission ended may not have run).
  std::lock_guard<std::mutex> lock(tap.mutex);
  EXPECT_GE(served + wire.result.metrics.vlm->sessions, wire.result.metrics.vlm->consults);
  EXPECT_GT(served, 0u);
  EXPECT_GT(kept_some, 0u) << "some verdict must keep a candidate, or the test shows little";
  EXPECT_EQ(wire.metrics, offline.metrics);
  EXPECT_EQ(wire.tour->executor().visitedSemanticViewpoints(), offline.tour->executor().visitedSemanticViewpoints());
}

}  // namespace
}  // namespace pose::methods
