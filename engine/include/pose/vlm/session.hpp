#pragma once
/// One object-centric VLM session (POSE Sec. IV-C, Algorithm 1): a persistent,
/// asynchronous dialog per object that returns keep-only verdicts on its candidates.
///
/// One tick (Algorithm 1, line numbers in brackets):
///   [1]  cache the observation (centroid, voxel count, candidate ids, nearby new objects)
///   [2]  OBSERVING and T_c passed since the last consult → submit a consult → CONSULTING
///   [4]  CONSULTING and the reply is ready → parse; valid, in time and not drifted →
///        publish ν → MONITORING; a late reply (after its request's T_ttl) or one made
///        stale by centroid drift is discarded → OBSERVING
///   [6]  CONSULTING and the call failed (API error or an unusable reply) → wait
///        retry_wait_s (120 s), then consult again, still CONSULTING
///   [8]  MONITORING → every heartbeat period, if the object or its sectors changed since
///        the last check, a heartbeat; any answer but "ok" → OBSERVING. A nearby new object
///        or growth by regrow_fraction since the verdict → OBSERVING; so does the verdict's
///        expiry (T_ttl after its request, or the centroid drifting beyond the tolerance)
///   [12] MONITORING with no consult for idle_periods × T_c → CLOSED (objectIdle). A closed
///        session keeps its last verdict in force (the object is finished) and reopens to
///        OBSERVING when the object grows by regrow_fraction.
///   [13] planner: keep(ν) if accept(ν, o) — a verdict exists, its object has not drifted
///        and it has not expired (closed sessions: it never expires) — else the geometric
///        default.
///
/// Time: with Clock::kSimulated a call is run when first polled (deterministic, blocking)
/// and its reply becomes ready at submission + the reply's latency, in the caller's
/// (simulated) time; with Clock::kWallClock calls run on a worker thread and are ready
/// when they return. The session keeps running on the previous verdict meanwhile.
#include <cstdint>
#include <functional>
#include <future>
#include <optional>
#include <string>
#include <vector>

#include "pose/core/types.hpp"
#include "pose/vlm/call.hpp"
#include "pose/vlm/inputs.hpp"
#include "pose/vlm/verdict.hpp"

namespace pose::vlm {

enum class SessionState : uint8_t { kObserving, kConsulting, kMonitoring, kClosed };
const char* toString(SessionState s);

enum class Clock : uint8_t { kSimulated, kWallClock };

/// Not given in the paper; chosen in docs/usage.md ("VLM sessions").
struct SessionOptions {
  double consult_period_s = 10.0;   ///< T_c
  double ttl_s = 60.0;              ///< T_ttl
  double heartbeat_period_s = 10.0;
  double drift_tolerance_m = 0.5;   ///< centroid drift that invalidates a verdict
  int idle_periods = 3;             ///< n
  double retry_wait_s = 120.0;      ///< after a failed call (Algorithm 1 line 7)
  int max_keep = 3;                 ///< 5 in the real profile
  double regrow_fraction = 0.25;    ///< object growth that reopens / re-consults
  /// Consults only when they can change the answer (#18): a consult whose inputs match
  /// those of the verdict in force (ConsultInputs::closeTo) is not sent; the verdict is
  /// renewed as if a consult had returned it (its time, the growth baselines, the consult
  /// clock). Never after a heartbeat said stale; heartbeats, T_ttl and drift still fire.
  bool skip_unchanged = true;
  double input_tolerance = 0.1;     ///< tint change and relative reach change that count
  Clock clock = Clock::kSimulated;
};

/// What a consult's verdict depends on, summarised to tell whether a new consult could
/// change it: the open candidates, the seen sectors and their tint, and how many unknown
/// voxels next to the object all open candidates together reach.
struct ConsultInputs {
  std::vector<int> open_ids;                        ///< ascending
  std::vector<std::pair<int, double>> seen_tints;   ///< (sector, tint fraction), seen sectors
  size_t reach = 0;
  static ConsultInputs of(const ConsultFacts& facts);
  /// Same candidates and seen sectors, every tint within `tolerance`, reach within
  /// `tolerance` of this one's (relative, and at least 20 voxels).
  bool closeTo(const ConsultInputs& other, double tolerance) const;
};

/// What the session sees of its object in one tick.
struct SessionObservation {
  double t_s = 0.0;
  Vector3d centroid_W = Vector3d::Zero();
  size_t voxels = 0;
  size_t retired_sectors = 0;       ///< of this object
  bool new_object_nearby = false;   ///< newObjectDetected()
};

/// A call and its outcome, reported to the session's observer (the run log).
struct CallRecord {
  uint32_t object_id = 0;
  CallKind kind = CallKind::kConsult;
  double t_submit_s = 0.0, t_ready_s = 0.0;
  Request request;
  Reply reply;
  std::string outcome;  ///< "accepted", "ok", "stale", "failed: …", "late", "drifted"
};

/// Runs calls for sessions (a provider and the clock policy).
class CallRunner {
 public:
  CallRunner(Provider& provider, Clock clock) : provider_(provider), clock_(clock) {}
  struct Pending {
    std::shared_future<Reply> reply;
    double t_submit_s = 0.0;
    Request request;
  };
  Pending submit(Request request, double t_s);
  /// The reply when ready at time t_s (see Clock), else nothing.
  std::optional<Reply> poll(const Pending& p, double t_s) const;
  Clock clock() const { return clock_; }
  Provider& provider() { return provider_; }

 private:
  Provider& provider_;
  Clock clock_;
};

class ObjectSession {
 public:
  using RequestBuilder = std::function<Request(CallKind)>;
  using Observer = std::function<void(const CallRecord&)>;

  ObjectSession(uint32_t object_id, const SessionOptions& options, CallRunner& runner, Observer observer = {});

  /// One tick of Algorithm 1. `build` makes the consult or heartbeat request from the
  /// current maps; it is called only when a call is submitted.
  void tick(const SessionObservation& obs, const RequestBuilder& build);

  /// Algorithm 1 line 13: the kept ids when accept(ν, o), else nothing (fallback).
  std::optional<std::vector<int>> keep(double t_s, const Vector3d& centroid_W) const;

  SessionState state() const { return state_; }
  const std::optional<Verdict>& verdict() const { return verdict_; }
  double verdictTime() const { return verdict_t_; }
  const ObjectHistory& history() const { return history_; }
  int consults() const { return consults_; }
  int heartbeats() const { return heartbeats_; }
  int failures() const { return failures_; }
  /// Consults not sent because their inputs matched the verdict's (skip_unchanged).
  int skippedConsults() const { return skipped_; }
  const Usage& usage() const { return usage_; }
  bool callPending() const { return pending_.has_value(); }
  /// State changes "t: FROM -> TO (why)" for the run log.
  const std::vector<std::string>& transitions() const { return transitions_; }

 private:
  void to(SessionState s, double t_s, const std::string& why);
  void submit(CallKind kind, const SessionObservation& obs, Request request);
  /// [2]: a consult, or — when its inputs match the verdict's — the verdict renewed.
  void consultOrRenew(const SessionObservation& obs, const RequestBuilder& build);
  void finishConsult(const Reply& reply, const SessionObservation& obs);
  void record(const CallRecord& r);

  uint32_t id_;
  SessionOptions options_;
  CallRunner& runner_;
  Observer observer_;
  SessionState state_ = SessionState::kObserving;
  std::optional<CallRunner::Pending> pending_;
  CallKind pending_kind_ = CallKind::kConsult;
  Vector3d pending_centroid_ = Vector3d::Zero();
  size_t pending_voxels_ = 0;
  std::optional<Verdict> verdict_;
  double verdict_t_ = 0.0;
  Vector3d verdict_centroid_ = Vector3d::Zero();
  size_t verdict_voxels_ = 0;
  double last_consult_t_ = -1e18;
  double last_heartbeat_t_ = -1e18;
  size_t heartbeat_voxels_ = 0, heartbeat_retired_ = 0;
  double retry_at_ = -1e18;
  bool waiting_retry_ = false;
  ObjectHistory history_;
  bool seen_ = false;
  std::optional<ConsultInputs> verdict_inputs_;
  bool heartbeat_stale_ = false;  ///< a heartbeat said stale since the last consult
  int consults_ = 0, heartbeats_ = 0, failures_ = 0, skipped_ = 0;
  Usage usage_;
  std::vector<std::string> transitions_;
};

}  // namespace pose::vlm
