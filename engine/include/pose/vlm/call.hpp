#pragma once
/// One VLM call and its reply, and the provider interface behind which every backend sits
/// (POSE Sec. IV-C; DESIGN.md §9): an OpenAI-compatible HTTP client, the offline rule-based
/// provider (not a model), and record/replay.
///
/// A request carries what a model is sent (system and user text, PNG images, the reply's
/// JSON schema) and, beside it, the same facts as structured data (`facts`), which only the
/// offline provider reads; they never go over the wire and are not part of the request hash.
#include <cstdint>
#include <string>
#include <vector>

#include "pose/planning/candidate_table.hpp"

namespace pose::vlm {

enum class CallKind : uint8_t {
  kConsult,    ///< a verdict: which candidates of one object to keep
  kHeartbeat,  ///< the light model: does the current verdict still hold?
  kArrival,    ///< vlm-at-arrival: which postures to take at this viewpoint
};
const char* toString(CallKind kind);

struct Image {
  std::string name;          ///< e.g. "map_crop", "sector_3"
  std::vector<uint8_t> png;  ///< encoded PNG
  int width = 0, height = 0;
};

/// What one sector of an object looks like to the session.
struct SectorFacts {
  int sector = 0;
  bool seen = false;         ///< some detection came from this sector
  bool retired = false;      ///< a viewpoint of this sector was visited
  size_t observations = 0;
  /// Share of the key frame's mask pixels covered by the mapped-voxel tint; < 0: no key frame.
  double tint_fraction = -1.0;
};

/// The structured twin of the prompt, for the offline provider and the logs.
struct ConsultFacts {
  uint32_t object_id = 0;
  std::string class_name;
  size_t voxels = 0;
  double mapped_bottom_z = 0.0, mapped_top_z = 0.0;  ///< z extent of the mapped voxels
  /// Top of the object as the key frames show it: the highest mask row's elevation at the
  /// key frame's range to the centroid (what the camera saw, mapped or not).
  double visible_top_z = 0.0;
  double sensor_height_m = 0.7;  ///< LiDAR centre above the floor, level body
  double half_fov_rad = 0.0;     ///< LiDAR band half width
  double tint_fraction = -1.0;   ///< over all key frames' mask pixels; < 0: no key frame
  std::vector<SectorFacts> sectors;
  std::vector<planning::CandidateRow> table;
  std::vector<double> pitches_rad;  ///< Θ, the order of CandidateRow::reach_height_m
  int max_keep = 3;
  /// What a visit costs (the robot's rates; the geometric provider's execution cost).
  double speed_mps = 1.2, pitch_rate_radps = 0.5, roll_rate_radps = 0.5, posture_hold_s = 1.0;
  // Heartbeat: the verdict being checked.
  std::vector<int> kept_ids;
  bool verdict_done = false;
  double growth_since_verdict = 0.0;  ///< voxels now / voxels at the verdict − 1
  // Arrival (vlm-at-arrival): the posture gain grid at the viewpoint, pitch-major.
  std::vector<double> rolls_rad;
  std::vector<size_t> posture_gains;
  size_t level_gain = 0;
};

struct Request {
  CallKind kind = CallKind::kConsult;
  std::string model;
  std::string system;
  std::string text;
  std::vector<Image> images;
  std::string schema_name;
  std::string json_schema;  ///< the reply's JSON schema (serialized)
  int max_completion_tokens = 400;
  ConsultFacts facts;       ///< not sent, not hashed
  /// Stable 64-bit FNV-1a (hex) over kind, model, system, text, images and schema: the
  /// record/replay key.
  std::string hash() const;
};

struct Usage {
  int64_t prompt_tokens = 0, completion_tokens = 0;
  bool estimated = true;  ///< false: the API reported it
  int64_t total() const { return prompt_tokens + completion_tokens; }
  /// Sums another call's usage in; the sum is estimated until some call reported its own.
  void add(const Usage& u) {
    prompt_tokens += u.prompt_tokens;
    completion_tokens += u.completion_tokens;
    if (!u.estimated) estimated = false;
  }
};

struct Reply {
  bool ok = false;
  std::string error;    ///< why the call failed (ok == false)
  std::string content;  ///< the message content (the JSON the schema asks for)
  Usage usage;
  double latency_s = 0.0;  ///< wall clock, or the offline provider's latency model
  std::string provider;    ///< who answered
};

/// Thread-safety (contract for every implementation): complete() may be called from
/// several threads at once — the sessions' calls run on worker threads in wall-clock mode
/// (std::async) — so an implementation guards any state it keeps; name() and isModel() are
/// const and write nothing. The offline rules keep no state, the HTTP client opens one
/// libcurl handle per call, and the record/replay cache locks its table and file.
class Provider {
 public:
  virtual ~Provider() = default;
  /// Never throws for a failed call: the reply says ok = false and why.
  virtual Reply complete(const Request& request) = 0;
  /// e.g. "openai-compatible http://127.0.0.1:8080/v1", "offline rules (not a model)".
  virtual std::string name() const = 0;
  /// False for the offline rules: outputs that used them must say so.
  virtual bool isModel() const = 0;
};

}  // namespace pose::vlm
