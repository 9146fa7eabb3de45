#pragma once
/// One planning cycle of the exploration planner (POSE Sec. IV-E and DESIGN.md §5, the
/// planar `sedem` configuration): traversability update → robot Dijkstra field →
/// frontiers → exploration viewpoints (eq. 9) → semantic sector viewpoints with S(v) →
/// open TSP from the robot over both sets, cost = path cost / u + turning / ω, warm-started
/// from the previous cycle's order.
///
/// The planner owns only caches (grid, gain cache, last order) and the sector book; the
/// maps are passed in each cycle, so the same planner serves the simulator and a robot.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "pose/map/occupancy_map.hpp"
#include "pose/planning/exploration.hpp"
#include "pose/planning/path_search.hpp"
#include "pose/planning/posture.hpp"
#include "pose/planning/posture_cache.hpp"
#include "pose/planning/robot_model.hpp"
#include "pose/planning/semantic_viewpoints.hpp"
#include "pose/planning/traversability.hpp"
#include "pose/planning/viewpoint_pruner.hpp"
#include "pose/semantic/object_map.hpp"

namespace pose::planning {

/// How a semantic viewpoint is observed (DESIGN.md §7 methods differ here).
enum class PostureMode : uint8_t {
  kLevel,       ///< face the object, level capture (sedem, pose-wo-ps)
  kFacing,      ///< face the object, then tilt to (θ*, φ*) (sedem-5dof, pose-wo-aa)
  kAimAligned,  ///< the smallest turn reproducing the band axis, eqs. (5)–(8) (pose)
};

struct PlannerConfig {
  std::string method = "sedem";
  AlignedBox3d bounds_W{Vector3d(0, 0, 0), Vector3d(10, 10, 3)};  ///< exploration volume
  TraversabilityOptions traversability;  ///< bounds_W is set from the 3D bounds
  GainOptions gain;                      ///< region_W and sensor height set from bounds/robot
  ExplorationOptions exploration;
  SemanticViewpointOptions semantic;
  std::vector<uint16_t> target_classes;  ///< classes whose objects are inspected
  PostureMode posture_mode = PostureMode::kLevel;
  PostureGridOptions posture;            ///< Θ, Φ, δ_b, ρ_max of eq. (4)
  double yaw_step_rad = 5.0 * kDegToRad; ///< δψ of eq. (7) (not given in the paper)
  /// ε of the gain-tolerant aim-aligned selection (chooseArrivalPosture): 0 is the paper's
  /// rule, eq. (4)'s argmax executed per eqs. (5)–(8).
  double posture_gain_tolerance = 0.0;
  int min_frontier_cells = 5;
  /// Nearest (by path cost) semantic viewpoints that go into one tour; the rest wait for a
  /// later cycle (keeps the cost matrix, one Dijkstra field per node, within budget).
  int max_semantic_viewpoints = 16;
  /// Tour-solver kicks per cycle: a fixed budget (no clock), so cycles are deterministic.
  /// 100 reaches the 1 s solve on every problem of the planner corpus (n 13..23, median
  /// 0.8 ms; docs/benchmarks.md "Planner corpus").
  int64_t tsp_iterations = 100;
  /// Tour costs between viewpoints out of each other's sight: exact (Dijkstra) for this many
  /// nearest per viewpoint, estimated (see plan()) for the rest.
  int exact_neighbours = 6;
  double detour_factor = 1.2;
  /// Keep exact pair costs across cycles (PathCostCache; identical results, less work).
  bool cache_path_costs = true;
  uint64_t seed = 1;
};

struct Viewpoint {
  enum class Kind : uint8_t { kExploration, kSemantic };
  Kind kind = Kind::kExploration;
  Vector2d position_W = Vector2d::Zero();
  int cell = -1;
  double yaw_rad = 0.0;   ///< semantic: base yaw facing the object; exploration: unused
  uint32_t object_id = 0; ///< semantic only
  int sector = -1;        ///< semantic only
  double value = 0.0;     ///< exploration: reward r(P); semantic: S(v) in px²
  /// Semantic: the candidate's object box (SemanticCandidate::object_box_W) and the posture
  /// of eq. (4) it carries from sampling (pose-aware methods; empty otherwise).
  AlignedBox3d object_box_W;
  std::optional<PostureGains> posture;
  bool hasYaw() const { return kind == Kind::kSemantic; }
};

struct PlanStats {
  double ms = 0.0;
  size_t frontier_clusters = 0, exploration_viewpoints = 0, semantic_candidates = 0, semantic_viewpoints = 0;
  size_t gain_evaluations = 0;  ///< cumulative
  /// Eq. (4) grids this cycle: candidates given a posture, and how many of them had to be
  /// evaluated (the rest were current in the posture cache).
  size_t posture_candidates = 0, posture_evaluations = 0;
  double tour_cost = 0.0;
};

struct Plan {
  std::vector<Viewpoint> tour;  ///< visiting order, robot excluded
  PlanStats stats;
  bool empty() const { return tour.empty(); }
};

class ExplorationPlanner {
 public:
  /// Throws InvalidArgument for an empty bounds box or bad options (naming the field).
  ExplorationPlanner(const PlannerConfig& config, const RobotModel& robot);
  ~ExplorationPlanner();
  ExplorationPlanner(ExplorationPlanner&&) noexcept;

  /// Brings the caches up to date with the map: the grid cells under `touched_blocks` and
  /// the gain cache around the segment the robot scanned along since the last call.
  void integrate(const map::OccupancyMap& map, std::span<const uint64_t> touched_blocks,
                 const Vector2d& scanned_from_W, const Vector2d& scanned_to_W, double t_s);

  /// Plans a tour from the robot at (x, y, ψ). `objects` may be null (no semantic mapping).
  Plan plan(const map::OccupancyMap& map, const semantic::ObjectMap* objects, const Vector2d& robot_W,
            double robot_yaw_rad, double t_s = 0.0);

  /// Cell path from the robot (the field of the last plan()) to a viewpoint, as waypoints.
  std::vector<Vector2d> pathTo(const Viewpoint& v) const;

  /// Keeps a viewpoint out of later tours (the executor could not get there): a semantic
  /// one retires its sector, an exploration one bars candidates within 1 m of it.
  void exclude(const Viewpoint& v);

  /// Semantic viewpoints per object come from `pruner` (its keep set, or the geometric
  /// default where it has no verdict); null (default): the geometric default throughout.
  /// Not owned; must outlive the planner's plan() calls.
  /// With a pruner the posture grids also keep each candidate's reach set (what the
  /// coverage-driven verdicts weigh; PostureGridOptions::reach_sets); a level method's
  /// pruner gets grids of the level posture alone.
  void setPruner(ViewpointPruner* pruner);

  SectorBook& sectors() { return sectors_; }
  const SectorBook& sectors() const { return sectors_; }
  const TraversabilityGrid& grid() const { return grid_; }
  const PlannerConfig& config() const { return config_; }
  const RobotModel& robot() const { return robot_; }
  /// Semantic candidates of the last plan() (all surviving, before the per-sector choice),
  /// without postures: eq. (4) is evaluated where it is read — for the tour's semantic
  /// viewpoints, and for every candidate of an object whose pruner builds a request
  /// (PruningContext::attach_postures) — through the exact posture cache.
  const std::vector<SemanticCandidate>& lastCandidates() const { return candidates_; }

  /// Eq. (4)'s query for a semantic candidate or viewpoint: the level sensor at the LiDAR
  /// height above its position, its base yaw, the object box it was scored against.
  PostureQuery postureQuery(const Vector2d& position_W, double yaw_rad, const AlignedBox3d& object_box_W) const;
  /// Eq. (4) through the planner's posture cache: the grid a candidate got at sampling while
  /// no map block its rays can cross has changed since, else evaluated afresh (and cached).
  PostureGains postureGains(const map::OccupancyMap& map, const PostureQuery& query);
  const PostureGridCache& postureCache() const { return *posture_cache_; }

 private:
  std::vector<int> warmStart(const std::vector<Viewpoint>& nodes) const;
  /// The exploration viewpoints of this cycle as tour nodes (excluded places dropped).
  std::vector<Viewpoint> explorationNodes(const std::vector<ExplorationViewpoint>& evs) const;
  /// The semantic viewpoints of this cycle as tour nodes: per target object the pruner's
  /// keep set or the best candidate per open sector, nearest first, at most
  /// max_semantic_viewpoints. Sets candidates_.
  std::vector<Viewpoint> semanticNodes(const map::OccupancyMap& map, const semantic::ObjectMap* objects,
                                       const Vector2d& robot_W, double t_s);
  /// Sets the posture (eq. 4) of every candidate without one through the posture cache.
  void attachPostures(const map::OccupancyMap& map, std::vector<SemanticCandidate>* candidates);

  PlannerConfig config_;
  RobotModel robot_;
  TraversabilityGrid grid_;
  GainEvaluator gains_;
  SectorBook sectors_;
  std::optional<DistanceField> robot_field_;
  std::vector<Viewpoint> last_tour_;
  std::vector<SemanticCandidate> candidates_;
  CandidateCache candidate_cache_;
  std::vector<Vector2d> excluded_positions_;
  ViewpointPruner* pruner_ = nullptr;
  std::unique_ptr<class PathCostCache> path_costs_;
  std::unique_ptr<PostureGridCache> posture_cache_;
  size_t cycle_postures_ = 0, cycle_posture_evaluations_ = 0;
  double cycle_posture_ms_ = 0.0, cycle_pruner_ms_ = 0.0;  ///< POSE_PLANNER_PROFILE splits (the pruner's include its grids)
};

/// True when POSE_PLANNER_PROFILE is set: cycle time splits and events go to stderr.
bool plannerProfiling();

/// The same viewpoint across cycles: a semantic one by (object, sector), an exploration one
/// within 1 m.
bool sameViewpoint(const Viewpoint& a, const Viewpoint& b);

/// Travel-time cost of going from viewpoint a (heading `a_yaw`, or any heading when
/// !has_a_yaw) to b over a path of cost `path_m`: path_m/u + the turn at departure towards
/// b and, when b has a yaw, the turn at arrival into it, over ω.
double travelTime(const Vector2d& a, bool has_a_yaw, double a_yaw, const Viewpoint& b, double path_m,
                  const RobotModel& robot);

}  // namespace pose::planning
