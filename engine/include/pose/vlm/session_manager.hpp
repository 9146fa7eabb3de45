#pragma once
/// The VLM sessions of a run: one ObjectSession per target object, opened when the object
/// is first met, ticked in every planning cycle as the planner's ViewpointPruner; and the
/// vlm-at-arrival consultant. Every call is saved in the run folder (CallLog).
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pose/planning/executor.hpp"
#include "pose/planning/viewpoint_pruner.hpp"
#include "pose/vlm/providers.hpp"
#include "pose/vlm/session.hpp"

namespace pose::vlm {

struct VlmConfig {
  SessionOptions session;
  SensorGeometry geometry;
  InputOptions inputs;
  planning::PostureGridOptions posture;       ///< Θ, Φ, band, ρ_max
  planning::SemanticViewpointOptions view;    ///< camera pose and S(v) settings of the table
  std::vector<std::string> class_names;       ///< class id → name for the prompt
  std::string consult_model = "gpt-5.4", heartbeat_model = "gpt-5.4-mini";
  int max_completion_tokens = 400;
  std::string log_dir;                        ///< calls are saved under log_dir/vlm ("" = not saved)
};

/// Saves every call: log_dir/vlm/NNNN_<kind>_obj<id>/{prompt.txt, <image>.png, reply.json}
/// and one summary line per call in log_dir/vlm/calls.jsonl.
class CallLog {
 public:
  explicit CallLog(std::string log_dir);
  void write(const CallRecord& record);
  size_t calls() const { return calls_; }

 private:
  std::string dir_;
  size_t calls_ = 0;
};

/// Totals over a run, for metrics.json.
struct VlmSummary {
  std::string provider;
  bool provider_is_model = false;
  size_t sessions = 0, consults = 0, heartbeats = 0, arrivals = 0, failures = 0;
  size_t skipped_consults = 0;  ///< not sent: their inputs matched the verdict's
  Usage usage;
  double tokensK() const { return static_cast<double>(usage.total()) / 1000.0; }
};

class SessionManager : public planning::ViewpointPruner {
 public:
  SessionManager(const VlmConfig& config, Provider& provider);
  void beginCycle(const planning::PruningContext& ctx) override;
  std::optional<std::vector<int>> keep(const planning::PruningContext& ctx, const semantic::ObjectModel& object,
                                       const std::vector<planning::SemanticCandidate>& candidates) override;

  const ObjectSession* session(uint32_t object_id) const;
  VlmSummary summary() const;
  /// Session transitions and call outcomes, time-stamped, for events.log.
  const std::vector<std::pair<double, std::string>>& events() const { return events_; }
  /// (reply time, cumulative tokens in thousands) after every call.
  const std::vector<std::pair<double, double>>& tokenTimeline() const { return tokens_at_; }
  /// The consult request for an object as keep() would build it now (tests, inspection).
  Request buildRequest(CallKind kind, const planning::PruningContext& ctx, const semantic::ObjectModel& object,
                       const std::vector<planning::SemanticCandidate>& candidates) const;

 private:
  ConsultFacts facts(const planning::PruningContext& ctx, const semantic::ObjectModel& object,
                     const std::vector<planning::SemanticCandidate>& candidates, std::vector<SectorImage>* images) const;
  void onCall(const CallRecord& r);
  /// Logs "vlm object <id> verdict: keeps <id> (x, y), ...; prunes <id> (x, y), ..." (this
  /// cycle's surviving candidates, kept or not) when it differs from the object's last one;
  /// sim::viewpointMarks reads it back for the recordings and the 3D report.
  void logVerdict(double t_s, uint32_t object_id, const std::vector<int>& kept,
                  const std::vector<planning::SemanticCandidate>& candidates);

  VlmConfig config_;
  Provider& provider_;
  CallRunner runner_;
  CallLog log_;
  sensors::Panorama panorama_;
  std::map<uint32_t, std::unique_ptr<ObjectSession>> sessions_;
  std::vector<uint32_t> new_objects_;        ///< sessions opened in the previous cycle
  std::vector<uint32_t> opened_last_cycle_;  ///< sessions opened in this cycle
  std::vector<std::pair<double, std::string>> events_;
  std::map<uint32_t, std::string> last_verdict_;  ///< per object, the last verdict line logged
  std::vector<std::pair<double, double>> tokens_at_;
  int64_t tokens_ = 0;
};

/// vlm-at-arrival (the paper's naive baseline): at each semantic viewpoint, the panorama
/// and the posture gains go to the consult model, which picks the postures. The robot
/// waits for the reply (its latency in simulated time).
class ArrivalConsultant : public planning::ArrivalAdvisor {
 public:
  ArrivalConsultant(const VlmConfig& config, Provider& provider);
  planning::ArrivalAdvice advise(const planning::ArrivalQuery& query) override;
  VlmSummary summary() const;
  const std::vector<std::pair<double, std::string>>& events() const { return events_; }
  const std::vector<std::pair<double, double>>& tokenTimeline() const { return tokens_at_; }

 private:
  VlmConfig config_;
  Provider& provider_;
  CallLog log_;
  size_t arrivals_ = 0, failures_ = 0;
  Usage usage_;
  std::vector<std::pair<double, std::string>> events_;
  std::vector<std::pair<double, double>> tokens_at_;
};

}  // namespace pose::vlm
