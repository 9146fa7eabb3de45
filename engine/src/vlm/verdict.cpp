#include "pose/vlm/verdict.hpp"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "pose/core/types.hpp"

namespace pose::vlm {
namespace {

using nlohmann::json;

std::optional<json> parseObject(const std::string& content, std::string* error) {
  // Some servers wrap JSON in a code fence despite the schema; accept the object inside.
  const size_t a = content.find('{');
  const size_t b = content.rfind('}');
  if (a == std::string::npos || b == std::string::npos || b < a) {
    *error = "reply is not a JSON object: '" + content.substr(0, 80) + "'";
    return std::nullopt;
  }
  try {
    json j = json::parse(content.substr(a, b - a + 1));
    if (!j.is_object()) {
      *error = "reply is not a JSON object";
      return std::nullopt;
    }
    return j;
  } catch (const json::exception& e) {
    *error = std::string("reply is not JSON: ") + e.what();
    return std::nullopt;
  }
}

bool readNumber(const json& j, const char* key, double* out, std::string* error) {
  if (!j.contains(key) || !j[key].is_number()) {
    *error = std::string("reply has no number '") + key + "'";
    return false;
  }
  *out = j[key].get<double>();
  if (!std::isfinite(*out)) {
    *error = std::string("'") + key + "' is not finite";
    return false;
  }
  return true;
}

std::string readReason(const json& j) { return j.contains("reason") && j["reason"].is_string() ? j["reason"].get<std::string>() : ""; }

}  // namespace

std::string verdictSchema(int max_keep) {
  const json s = {{"type", "object"},
                  {"properties",
                   {{"keep", {{"type", "array"}, {"items", {{"type", "integer"}}}, {"maxItems", max_keep}}},
                    {"confidence", {{"type", "number"}, {"minimum", 0}, {"maximum", 1}}},
                    {"reason", {{"type", "string"}}},
                    {"done", {{"type", "boolean"}}}}},
                  {"required", {"keep", "confidence", "reason", "done"}},
                  {"additionalProperties", false}};
  return s.dump();
}

std::string heartbeatSchema() {
  const json s = {{"type", "object"},
                  {"properties", {{"status", {{"type", "string"}, {"enum", {"ok", "stale"}}}}, {"reason", {{"type", "string"}}}}},
                  {"required", {"status", "reason"}},
                  {"additionalProperties", false}};
  return s.dump();
}

std::string arrivalSchema(int max_postures) {
  const json posture = {{"type", "object"},
                        {"properties", {{"pitch_deg", {{"type", "number"}}}, {"roll_deg", {{"type", "number"}}}}},
                        {"required", {"pitch_deg", "roll_deg"}},
                        {"additionalProperties", false}};
  const json s = {{"type", "object"},
                  {"properties",
                   {{"postures", {{"type", "array"}, {"items", posture}, {"maxItems", max_postures}}},
                    {"confidence", {{"type", "number"}, {"minimum", 0}, {"maximum", 1}}},
                    {"reason", {{"type", "string"}}}}},
                  {"required", {"postures", "confidence", "reason"}},
                  {"additionalProperties", false}};
  return s.dump();
}

std::optional<Verdict> parseVerdict(const std::string& content, const std::vector<int>& candidate_ids, int max_keep,
                                    std::string* error) {
  const std::optional<json> j = parseObject(content, error);
  if (!j) return std::nullopt;
  Verdict v;
  if (!j->contains("keep") || !(*j)["keep"].is_array()) {
    *error = "reply has no array 'keep'";
    return std::nullopt;
  }
  for (const json& id : (*j)["keep"]) {
    if (!id.is_number_integer()) {
      *error = "'keep' holds a non-integer: " + id.dump();
      return std::nullopt;
    }
    const int k = id.get<int>();
    if (std::find(candidate_ids.begin(), candidate_ids.end(), k) == candidate_ids.end()) {
      ++v.dropped_unknown;
    } else if (std::find(v.keep.begin(), v.keep.end(), k) != v.keep.end()) {
      continue;  // repeated id
    } else if (static_cast<int>(v.keep.size()) >= max_keep) {
      ++v.dropped_excess;
    } else {
      v.keep.push_back(k);
    }
  }
  if (!readNumber(*j, "confidence", &v.confidence, error)) return std::nullopt;
  if (v.confidence < 0.0 || v.confidence > 1.0) {
    *error = "confidence " + std::to_string(v.confidence) + " is outside [0, 1]";
    return std::nullopt;
  }
  if (!j->contains("done") || !(*j)["done"].is_boolean()) {
    *error = "reply has no boolean 'done'";
    return std::nullopt;
  }
  v.done = (*j)["done"].get<bool>();
  v.reason = readReason(*j);
  return v;
}

std::optional<HeartbeatAnswer> parseHeartbeat(const std::string& content, std::string* error) {
  const std::optional<json> j = parseObject(content, error);
  if (!j) return std::nullopt;
  if (!j->contains("status") || !(*j)["status"].is_string()) {
    *error = "reply has no string 'status'";
    return std::nullopt;
  }
  return HeartbeatAnswer{(*j)["status"].get<std::string>(), readReason(*j)};
}

std::optional<ArrivalChoice> parseArrival(const std::string& content, const std::vector<double>& pitches,
                                          const std::vector<double>& rolls, int max_postures, std::string* error) {
  const std::optional<json> j = parseObject(content, error);
  if (!j) return std::nullopt;
  if (!j->contains("postures") || !(*j)["postures"].is_array()) {
    *error = "reply has no array 'postures'";
    return std::nullopt;
  }
  ArrivalChoice c;
  auto onGrid = [](const std::vector<double>& grid, double v_rad, double* snapped) {
    for (double g : grid) {
      if (std::abs(g - v_rad) <= 0.5 * kDegToRad) {
        *snapped = g;
        return true;
      }
    }
    return false;
  };
  for (const json& p : (*j)["postures"]) {
    double pitch = 0, roll = 0;
    if (!p.is_object() || !readNumber(p, "pitch_deg", &pitch, error) || !readNumber(p, "roll_deg", &roll, error)) {
      *error = "a posture is not {pitch_deg, roll_deg}: " + p.dump();
      return std::nullopt;
    }
    double sp = 0, sr = 0;
    if (!onGrid(pitches, pitch * kDegToRad, &sp) || !onGrid(rolls, roll * kDegToRad, &sr) ||
        static_cast<int>(c.postures_rad.size()) >= max_postures) {
      ++c.dropped_off_grid;
      continue;
    }
    if (sp == 0.0 && sr == 0.0) continue;  // level: no posture
    c.postures_rad.emplace_back(sp, sr);
  }
  if (!readNumber(*j, "confidence", &c.confidence, error)) return std::nullopt;
  if (c.confidence < 0.0 || c.confidence > 1.0) {
    *error = "confidence " + std::to_string(c.confidence) + " is outside [0, 1]";
    return std::nullopt;
  }
  c.reason = readReason(*j);
  return c;
}

}  // namespace pose::vlm
