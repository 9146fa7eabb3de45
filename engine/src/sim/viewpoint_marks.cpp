#include "pose/sim/viewpoint_marks.hpp"

#include <map>
#include <regex>

namespace pose::sim {
namespace {

/// Candidates of one side of a verdict: "5 (3.2, 4.1), 11 (5.0, 2.0)" or "none".
void readCandidates(const std::string& list, double t_s, uint32_t object_id, ViewpointMark::Status status,
                    std::vector<ViewpointMark>* out) {
  static const std::regex kItem(R"((\d+) \((-?[0-9.]+), (-?[0-9.]+)\))");
  for (auto it = std::sregex_iterator(list.begin(), list.end(), kItem); it != std::sregex_iterator(); ++it) {
    ViewpointMark m;
    m.t_s = t_s;
    m.object_id = object_id;
    m.candidate = std::stoi((*it)[1]);
    m.x_m = std::stod((*it)[2]);
    m.y_m = std::stod((*it)[3]);
    m.status = status;
    out->push_back(m);
  }
}

}  // namespace

const char* toString(ViewpointMark::Status s) {
  switch (s) {
    case ViewpointMark::Status::kKept: return "kept";
    case ViewpointMark::Status::kPruned: return "pruned";
    case ViewpointMark::Status::kVisited: return "visited";
  }
  return "?";
}

std::vector<ViewpointMark> viewpointMarks(const std::vector<std::pair<double, std::string>>& events) {
  static const std::regex kVisit(
      R"(^observed from semantic viewpoint \(object (\d+), sector (\d+)\) at \((-?[0-9.]+), (-?[0-9.]+)\))");
  static const std::regex kVerdict(R"(^vlm object (\d+) verdict: keeps (.*); prunes (.*)$)");
  std::vector<ViewpointMark> out;
  std::smatch m;
  for (const auto& [t_s, text] : events) {
    if (std::regex_search(text, m, kVisit)) {
      ViewpointMark v;
      v.t_s = t_s;
      v.object_id = static_cast<uint32_t>(std::stoul(m[1]));
      v.sector = std::stoi(m[2]);
      v.x_m = std::stod(m[3]);
      v.y_m = std::stod(m[4]);
      v.status = ViewpointMark::Status::kVisited;
      out.push_back(v);
    } else if (std::regex_match(text, m, kVerdict)) {
      const auto object_id = static_cast<uint32_t>(std::stoul(m[1]));
      readCandidates(m[2], t_s, object_id, ViewpointMark::Status::kKept, &out);
      readCandidates(m[3], t_s, object_id, ViewpointMark::Status::kPruned, &out);
    }
  }
  return out;
}

std::vector<ViewpointMark> finalViewpointMarks(const std::vector<ViewpointMark>& marks) {
  std::vector<ViewpointMark> out;
  std::map<std::pair<uint32_t, int>, size_t> verdict_at;  // (object, candidate) → index in out
  for (const ViewpointMark& m : marks) {
    if (m.status == ViewpointMark::Status::kVisited) {
      out.push_back(m);
      continue;
    }
    const auto [it, fresh] = verdict_at.try_emplace({m.object_id, m.candidate}, out.size());
    if (fresh) {
      out.push_back(m);
    } else {
      out[it->second] = m;
    }
  }
  return out;
}

}  // namespace pose::sim
