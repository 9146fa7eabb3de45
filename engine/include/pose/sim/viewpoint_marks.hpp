#pragma once
/// The semantic viewpoints of a mission as its planner's event log names them, for the
/// recordings and the 3D report: every visit ("observed from semantic viewpoint (object o,
/// sector s) at (x, y)", planning::Executor) and every VLM verdict ("vlm object o verdict:
/// keeps id (x, y), ...; prunes id (x, y), ...", vlm::SessionManager, logged when it
/// changes). The log is what a planning server reports back to the robot too, so this
/// works the same for a mission planned in-process and through `pose serve`.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace pose::sim {

struct ViewpointMark {
  enum class Status : uint8_t {
    kKept,     ///< a verdict kept this candidate (it may be visited later)
    kPruned,   ///< a verdict dropped it: the robot will not go there
    kVisited,  ///< the robot observed the object from here
  };
  double t_s = 0.0;        ///< when the event was logged (simulated time)
  uint32_t object_id = 0;
  int candidate = -1;      ///< SemanticCandidate::id for verdict marks, -1 for visits
  int sector = -1;         ///< for visits, -1 for verdict marks
  double x_m = 0.0, y_m = 0.0;
  Status status = Status::kKept;
};

const char* toString(ViewpointMark::Status s);

/// Every mark in the log, in log order (a later verdict on the same candidate supersedes
/// an earlier one). Lines of other kinds are skipped.
std::vector<ViewpointMark> viewpointMarks(const std::vector<std::pair<double, std::string>>& events);

/// The state at the end: per (object, candidate) the last verdict mark, and every visit.
std::vector<ViewpointMark> finalViewpointMarks(const std::vector<ViewpointMark>& marks);

}  // namespace pose::sim
