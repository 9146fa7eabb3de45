#pragma once
/// The providers behind vlm::Provider (DESIGN.md §9) and the token and latency estimates
/// used where a backend reports none.
///
/// Token estimate (reported as estimated): text ⌈bytes / 4⌉; an image as OpenAI's
/// high-detail rule counts it — scaled to fit 2048 × 2048, then its shorter side to at most
/// 768, cost 85 + 170 per 512 × 512 tile. Completion: ⌈bytes / 4⌉ of the content.
///
/// Latency model of the offline provider (simulated time, deterministic; chosen to be of
/// the order of a hosted multimodal model, not measured): consult and arrival calls
/// 2.0 s + 0.5 s per 1000 prompt tokens + 0.02 s per completion token; heartbeats
/// 0.5 s + 0.25 s per 1000 prompt tokens + 0.01 s per completion token.
#include <cstdint>
#include <memory>
#include <string>

#include "pose/vlm/call.hpp"

namespace pose::vlm {

int64_t estimateTextTokens(const std::string& text);
int64_t estimateImageTokens(int width, int height);
Usage estimateUsage(const Request& request, const std::string& content);
double modelLatencyS(CallKind kind, const Usage& usage);
/// An offline provider's answered call: `content`, usage estimated, latency modelled.
Reply offlineReply(const Request& request, std::string content, const std::string& provider);

/// Decides what the prompt asks for, by rules, from request.facts (deterministic):
/// consult — keep candidates of open sectors that reach an untinted region or an unseen
/// sector (best tilted S(v) first, at most one per sector, none in a sector adjacent to a
/// kept one), prune the rest; guardrail: an object mostly tinted (≥ mostly_tinted) is done
/// with at most one further candidate (the one reaching highest above the mapped top).
/// Heartbeat — "stale" when a kept candidate was visited or is gone from the table while
/// the verdict is not done, or the object grew by more than the growth tolerance.
/// Arrival — the grid posture of highest gain if it beats level, else none.
class OfflineProvider : public Provider {
 public:
  struct Rules {
    double mostly_tinted = 0.8;       ///< guardrail threshold on the tint fraction
    double sector_tinted = 0.7;       ///< a seen sector at least this tinted counts as covered
    double reach_margin_m = 0.3;      ///< a band must reach this far above the mapped top
    double growth_tolerance = 0.25;   ///< heartbeat: growth since the verdict that makes it stale
  };
  OfflineProvider() = default;
  explicit OfflineProvider(const Rules& rules) : rules_(rules) {}
  Reply complete(const Request& request) override;
  std::string name() const override { return "offline rules (not a model)"; }
  bool isModel() const override { return false; }

 private:
  Rules rules_;
};

/// Coverage-driven verdicts (`--vlm geometric`, not a model; #18): per object a weighted
/// set cover over the reach sets of its open candidates — the unknown voxels of the
/// inflated box that each candidate's adopted posture reaches (eq. 4's kernel,
/// CandidateRow::reach_keys). Greedily keeps the candidate with the most not yet covered
/// voxels per second of execution — travel from the robot or from the nearest kept
/// candidate at the robot's speed, tilting there and back at the body rates, the capture
/// dwell — until the kept set covers cover_fraction of what all open candidates together
/// reach, no candidate adds min_gain, or max_keep (Algorithm 1's n) are kept. "Complete"
/// (keep none, done) when all of them together reach less than the completion floor. The
/// paper's guardrail holds: a mostly tinted object seen from half its sectors gets at most
/// one more candidate. Reads only ConsultFacts — what a model is sent plus the reach sets,
/// no ground truth. Heartbeat: stale when the object grew past the tolerance, a kept
/// candidate was visited or is gone (unless the verdict was done: then the visits are
/// made), or the kept candidates still open reach less than a candidate must add to be
/// kept (min_gain). Arrival calls: the offline rules' choice.
class GeometricProvider : public Provider {
 public:
  struct Options {
    double cover_fraction = 0.85;    ///< of the union of the open candidates' reach sets
    /// A kept candidate adds at least this share of the object's mapped voxels (a visit
    /// must be worth a tenth of what is known of the object) ...
    double min_gain_fraction = 0.1;
    size_t min_gain_voxels = 20;     ///< ... and at least this many voxels
    double complete_fraction = 0.1;  ///< completion floor: this share of its mapped voxels
    size_t complete_min_voxels = 30; ///< ... and at least this many voxels
    double min_cost_s = 1.0;         ///< execution cost floor (no division by ~0)
    bool guardrail = true;
    double mostly_tinted = 0.8;      ///< as OfflineProvider::Rules
    double growth_tolerance = 0.25;  ///< heartbeat
  };
  /// One kept candidate: its row in ConsultFacts::table, id, new voxels, execution cost.
  struct Pick {
    size_t index = 0;
    int id = 0;
    size_t added = 0;
    double cost_s = 0.0;
  };
  struct Cover {
    std::vector<Pick> keep;        ///< in the order chosen
    size_t open = 0;               ///< candidates of open sectors
    size_t reachable = 0;          ///< |union of their reach sets|
    size_t covered = 0;            ///< |union of the kept ones'|
    size_t complete_below = 0;     ///< the completion floor
    bool complete = false;
    int budget = 0;                ///< max_keep, or 1 under the guardrail
  };
  GeometricProvider() = default;
  explicit GeometricProvider(const Options& options) : options_(options) {}
  Reply complete(const Request& request) override;
  std::string name() const override { return "geometric cover (not a model)"; }
  bool isModel() const override { return false; }
  /// The set cover of one consult (deterministic; ties: the lower table row).
  static Cover cover(const ConsultFacts& facts, const Options& options);
  /// Seconds to execute a candidate's posture there: tilt and back, then the dwell.
  static double executionS(const ConsultFacts& facts, const planning::CandidateRow& row);

 private:
  Options options_;
  OfflineProvider rules_;
};

/// Chat Completions over HTTP(S) with libcurl (OpenAI, llama.cpp server, vLLM, Ollama).
struct HttpOptions {
  std::string base_url = "http://127.0.0.1:8080/v1";  ///< POST {base_url}/chat/completions
  std::string api_key;                                 ///< sent as "Authorization: Bearer"; may be empty
  double connect_timeout_s = 10.0;
  double read_timeout_s = 120.0;     ///< whole-transfer limit
  std::string token_limit_field = "max_completion_tokens";  ///< or "max_tokens" for older servers
  double temperature = 0.0;
  /// Report the latency model's time for an answered call (modelLatencyS of its usage)
  /// instead of the wall clock (POSE_VLM_LATENCY=model): a simulated mission with a served
  /// model is then a function of the replies alone, not of how busy the server was.
  bool modeled_latency = false;
};

class OpenAiCompatibleProvider : public Provider {
 public:
  explicit OpenAiCompatibleProvider(const HttpOptions& options);
  Reply complete(const Request& request) override;
  std::string name() const override { return "openai-compatible " + options_.base_url; }
  bool isModel() const override { return true; }
  /// The request body this provider posts (for tests and the run log).
  static std::string requestBody(const Request& request, const HttpOptions& options);

 private:
  HttpOptions options_;
};

/// Record/replay over a JSONL cache keyed by Request::hash(): kRecord forwards to `inner`
/// and appends every successful reply; kReplay answers from the cache only (a miss is a
/// failed call naming the hash). Replayed replies keep their recorded latency and usage.
class CachedProvider : public Provider {
 public:
  enum class Mode { kRecord, kReplay };
  /// Throws IoError when the cache cannot be read (replay) or opened for appending (record),
  /// FormatError "<path>:<line>: …" for a bad cache line.
  CachedProvider(std::unique_ptr<Provider> inner, const std::string& cache_path, Mode mode);
  ~CachedProvider() override;
  Reply complete(const Request& request) override;
  std::string name() const override;
  bool isModel() const override;
  size_t cached() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Which provider a run uses, from config or the environment (POSE_VLM_PROVIDER = offline |
/// geometric | openai | record | replay, POSE_VLM_BASE_URL, POSE_VLM_API_KEY (else OPENAI_API_KEY),
/// POSE_VLM_CONSULT_MODEL, POSE_VLM_HEARTBEAT_MODEL, POSE_VLM_CACHE, POSE_VLM_TOKEN_FIELD,
/// POSE_VLM_TIMEOUT_S, POSE_VLM_LATENCY = measured | model).
struct ProviderConfig {
  std::string kind = "geometric";  ///< the default by measurement (docs/benchmarks.md, #18)
  HttpOptions http;
  std::string consult_model = "gpt-5.4";
  std::string heartbeat_model = "gpt-5.4-mini";
  std::string cache_path;  ///< record / replay
  int max_completion_tokens = 400;
  /// Overrides the fields set in the environment.
  static ProviderConfig fromEnvironment(ProviderConfig base);
};

/// Throws InvalidArgument for an unknown kind or a record/replay config without a cache.
std::unique_ptr<Provider> makeProvider(const ProviderConfig& config);

/// RFC 4648 base64 (images in data URLs).
std::string base64Encode(const std::vector<uint8_t>& bytes);

}  // namespace pose::vlm
