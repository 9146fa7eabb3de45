#pragma once
/// The replies a session accepts (POSE Sec. IV-C "Output"), their JSON schemas, and their
/// validation. Anything that does not parse or breaks the contract is a failed call with
/// a reason; unknown candidate ids are dropped and counted, not fatal.
#include <optional>
#include <string>
#include <vector>

namespace pose::vlm {

/// A consult's keep-only verdict: {"keep": [ids], "confidence": c, "reason": "…", "done": b}.
struct Verdict {
  std::vector<int> keep;
  double confidence = 0.0;
  std::string reason;
  bool done = false;
  int dropped_unknown = 0;  ///< ids that are not candidates of this object
  int dropped_excess = 0;   ///< ids beyond max_keep (the first max_keep are kept)
};

/// A heartbeat's answer: {"status": "ok" | "stale", "reason": "…"}; only "ok" keeps the verdict.
struct HeartbeatAnswer {
  std::string status;
  std::string reason;
  bool ok() const { return status == "ok"; }
};

/// vlm-at-arrival: {"postures": [{"pitch_deg": p, "roll_deg": r}], "confidence": c, "reason": "…"}.
struct ArrivalChoice {
  std::vector<std::pair<double, double>> postures_rad;  ///< (pitch, roll), on the Θ × Φ grid
  double confidence = 0.0;
  std::string reason;
  int dropped_off_grid = 0;  ///< postures not on the grid (dropped)
};

std::string verdictSchema(int max_keep);
std::string heartbeatSchema();
std::string arrivalSchema(int max_postures);

/// Parses and validates a verdict. `candidate_ids`: the object's candidates in the request.
/// Nothing, with *error set ("reply is not JSON: …", "confidence 1.4 is outside [0, 1]", …)
/// when the reply is unusable.
std::optional<Verdict> parseVerdict(const std::string& content, const std::vector<int>& candidate_ids, int max_keep,
                                    std::string* error);
std::optional<HeartbeatAnswer> parseHeartbeat(const std::string& content, std::string* error);
/// Postures must lie on the grid (within 0.5°); level (0, 0) is allowed and means "no posture".
std::optional<ArrivalChoice> parseArrival(const std::string& content, const std::vector<double>& pitches_rad,
                                          const std::vector<double>& rolls_rad, int max_postures, std::string* error);

}  // namespace pose::vlm
