#pragma once
/// The planner's hook for semantic viewpoint pruning (POSE Sec. IV-C, Algorithm 1 line 13):
/// per target object and cycle, either a keep-only set of candidate ids or "no verdict",
/// in which case the planner falls back to the geometric default (best candidate per open
/// sector). The planner does not know who decides; the VLM sessions (pose/vlm) do.
#include <functional>
#include <optional>
#include <vector>

#include "pose/map/occupancy_map.hpp"
#include "pose/planning/path_search.hpp"
#include "pose/planning/robot_model.hpp"
#include "pose/planning/semantic_viewpoints.hpp"
#include "pose/planning/traversability.hpp"
#include "pose/semantic/object_map.hpp"

namespace pose::planning {

/// What a pruner may look at in one planning cycle.
struct PruningContext {
  const map::OccupancyMap& map;
  const TraversabilityGrid& grid;
  const semantic::ObjectMap& objects;
  const SectorBook& sectors;
  Vector2d robot_W = Vector2d::Zero();
  double t_s = 0.0;
  /// Path costs from the robot (weighted metres, the tour's travel cost); may be null.
  const DistanceField* robot_field = nullptr;
  RobotModel robot;  ///< speed and body rates (execution costs)
  /// Sets eq. (4)'s posture on each candidate that has none, through the planner's cache
  /// (exact: equal to a cold evaluation); for a level method the grid holds the level
  /// posture only. Postures are evaluated when something reads them: a pruner calls this
  /// for the candidates it is about to show a model or weigh, the planner for the tour's.
  /// Valid during the keep() call only: a pruner must not keep the context.
  std::function<void(std::vector<SemanticCandidate>*)> attach_postures;
};

class ViewpointPruner {
 public:
  virtual ~ViewpointPruner() = default;
  /// Called once per cycle before any keep() (new objects, session ticks of idle objects).
  virtual void beginCycle(const PruningContext& /*ctx*/) {}
  /// The ids (SemanticCandidate::id) of `object`'s candidates to visit, or nothing: use the
  /// geometric default. `candidates` are this cycle's surviving ones (sector order).
  virtual std::optional<std::vector<int>> keep(const PruningContext& ctx, const semantic::ObjectModel& object,
                                               const std::vector<SemanticCandidate>& candidates) = 0;
};

/// The candidates of `candidates` whose id is in `kept` and whose sector is still open.
std::vector<SemanticCandidate> keptCandidates(const std::vector<SemanticCandidate>& candidates,
                                              const std::vector<int>& kept, const SectorBook& book);

}  // namespace pose::planning
