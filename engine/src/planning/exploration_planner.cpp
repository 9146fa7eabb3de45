#include "pose/planning/exploration_planner.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <limits>

#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"
#include "pose/planning/tour_costs.hpp"
#include "pose/planning/tsp/tsp_corpus.hpp"
#include "pose/planning/tsp/tsp_solver.hpp"

namespace pose::planning {
namespace {

/// Cost of a pair no path connects: large enough that the tour visits it last.
constexpr double kDisconnectedS = 1e6;

/// Turn angle in [−π, π). Not core's wrapAngle on purpose: the two round differently in the
/// last bit, and the benchmarked tours depend on this one's tie-breaks (measured: one of 18
/// sedem runs changes).
double turnAngle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0) a += 2.0 * kPi;
  return a - kPi;
}

TraversabilityOptions withBounds(TraversabilityOptions t, const AlignedBox3d& b) {
  t.bounds_W = Eigen::AlignedBox2d(b.min().head<2>(), b.max().head<2>());
  return t;
}

GainOptions withRegion(GainOptions g, const AlignedBox3d& b, const RobotModel& r) {
  g.region_W = b;
  g.sensor_height_m = r.lidar_height_m;
  return g;
}

}  // namespace

bool plannerProfiling() {
  static const bool on = std::getenv("POSE_PLANNER_PROFILE") != nullptr;  // read once
  return on;
}

bool sameViewpoint(const Viewpoint& a, const Viewpoint& b) {
  if (a.kind != b.kind) return false;
  if (a.kind == Viewpoint::Kind::kSemantic) return a.object_id == b.object_id && a.sector == b.sector;
  return (a.position_W - b.position_W).norm() < 1.0;
}

double travelTime(const Vector2d& a, bool has_a_yaw, double a_yaw, const Viewpoint& b, double path_m,
                  const RobotModel& robot) {
  if (!std::isfinite(path_m)) return kDisconnectedS;
  double turn = 0.0;
  const Vector2d d = b.position_W - a;
  if (d.norm() > 1e-6) {
    const double bearing = std::atan2(d.y(), d.x());
    if (has_a_yaw) turn += std::abs(turnAngle(bearing - a_yaw));
    if (b.hasYaw()) turn += std::abs(turnAngle(b.yaw_rad - bearing));
  } else if (has_a_yaw && b.hasYaw()) {
    turn += std::abs(turnAngle(b.yaw_rad - a_yaw));
  }
  return path_m / robot.speed_mps + turn / robot.turn_rate_radps;
}

ExplorationPlanner::ExplorationPlanner(const PlannerConfig& config, const RobotModel& robot)
    : config_(config),
      robot_(robot),
      grid_(withBounds(config.traversability, config.bounds_W)),
      gains_(withRegion(config.gain, config.bounds_W, robot)) {
  requireArgument(robot.speed_mps > 0, "RobotModel", "speed_mps", robot.speed_mps, "must be > 0");
  requireArgument(robot.turn_rate_radps > 0, "RobotModel", "turn_rate_radps", robot.turn_rate_radps, "must be > 0");
  requireArgument(config.semantic.num_sectors > 0, "SemanticViewpointOptions", "num_sectors",
                  config.semantic.num_sectors, "must be > 0");
  config_.exploration.speed_mps = robot.speed_mps;
  config_.semantic.camera_height_m = robot.camera_height_m;
  config_.semantic.camera_forward_m = robot.camera_forward_m;
  config_.semantic.footprint_length_m = robot.footprint_length_m;
  config_.semantic.footprint_width_m = robot.footprint_width_m;
  if (config_.cache_path_costs) path_costs_ = std::make_unique<PathCostCache>();
  posture_cache_ = std::make_unique<PostureGridCache>(config_.posture);
}

void ExplorationPlanner::setPruner(ViewpointPruner* pruner) {
  pruner_ = pruner;
  PostureGridOptions o = config_.posture;
  o.reach_sets = pruner != nullptr;
  if (o.reach_sets && config_.posture_mode == PostureMode::kLevel) {
    // A level method's pruner weighs what a level capture reaches: the grid of one posture.
    o.pitches_rad = {0.0};
    o.rolls_rad = {0.0};
  }
  posture_cache_ = std::make_unique<PostureGridCache>(o);
}

PostureQuery ExplorationPlanner::postureQuery(const Vector2d& position_W, double yaw_rad,
                                              const AlignedBox3d& object_box_W) const {
  return {Vector3d(position_W.x(), position_W.y(), robot_.lidar_height_m), yaw_rad, object_box_W};
}

PostureGains ExplorationPlanner::postureGains(const map::OccupancyMap& map, const PostureQuery& query) {
  return posture_cache_->evaluate(map, {&query, 1})[0];
}

ExplorationPlanner::~ExplorationPlanner() = default;
ExplorationPlanner::ExplorationPlanner(ExplorationPlanner&&) noexcept = default;

void ExplorationPlanner::integrate(const map::OccupancyMap& map, std::span<const uint64_t> touched_blocks,
                                   const Vector2d& from, const Vector2d& to, double t_s) {
  grid_.update(map, touched_blocks);
  gains_.setTime(t_s);
  if (!touched_blocks.empty()) gains_.invalidateAround(grid_, from, to, t_s);
}

std::vector<int> ExplorationPlanner::warmStart(const std::vector<Viewpoint>& nodes) const {
  // Previous order where its viewpoints survive, the new ones after them.
  std::vector<int> order{0};
  std::vector<uint8_t> used(nodes.size(), 0);
  for (const Viewpoint& prev : last_tour_) {
    for (size_t i = 0; i < nodes.size(); ++i) {
      if (!used[i] && sameViewpoint(prev, nodes[i])) {
        used[i] = 1;
        order.push_back(static_cast<int>(i) + 1);
        break;
      }
    }
  }
  for (size_t i = 0; i < nodes.size(); ++i) {
    if (!used[i]) order.push_back(static_cast<int>(i) + 1);
  }
  return order;
}

std::vector<Viewpoint> ExplorationPlanner::explorationNodes(const std::vector<ExplorationViewpoint>& evs) const {
  std::vector<Viewpoint> nodes;
  for (const ExplorationViewpoint& e : evs) {
    if (std::any_of(excluded_positions_.begin(), excluded_positions_.end(),
                    [&](const Vector2d& p) { return (p - e.position_W).norm() < 1.0; })) {
      continue;
    }
    Viewpoint v;
    v.kind = Viewpoint::Kind::kExploration;
    v.position_W = e.position_W;
    v.cell = e.cell;
    v.value = e.reward;
    nodes.push_back(v);
  }
  return nodes;
}

void ExplorationPlanner::attachPostures(const map::OccupancyMap& map, std::vector<SemanticCandidate>* candidates) {
  // Eq. (4) at sampling time (POSE Sec. IV-B (c)) for the candidates without one, in one
  // call: those the cache cannot answer share their object's box and region grid.
  std::vector<PostureQuery> queries;
  std::vector<size_t> missing;
  for (size_t i = 0; i < candidates->size(); ++i) {
    const SemanticCandidate& c = (*candidates)[i];
    if (c.posture) continue;
    missing.push_back(i);
    queries.push_back(postureQuery(c.position_W, c.yaw_rad, c.object_box_W));
  }
  if (queries.empty()) return;
  const size_t misses = posture_cache_->misses();
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<PostureGains> gains = posture_cache_->evaluate(map, queries);
  cycle_posture_ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  for (size_t k = 0; k < missing.size(); ++k) (*candidates)[missing[k]].posture = gains[k];
  cycle_postures_ += missing.size();
  cycle_posture_evaluations_ += posture_cache_->misses() - misses;
}

std::vector<Viewpoint> ExplorationPlanner::semanticNodes(const map::OccupancyMap& map,
                                                         const semantic::ObjectMap* objects, const Vector2d& robot_W,
                                                         double t_s) {
  // Per object the pruner's keep set where it has a verdict, else the geometric default,
  // best candidate per open sector (Algorithm 1 line 13); the nearest by path cost first.
  const DistanceField& field = *robot_field_;
  candidates_.clear();
  std::vector<SemanticCandidate> best;
  const bool postures = config_.posture_mode != PostureMode::kLevel;
  if (objects != nullptr) {
    PruningContext ctx{map, grid_, *objects, sectors_, robot_W, t_s, &field, robot_, {}};
    // Level methods too: their pruner's grids hold the level posture only (setPruner).
    if (postures || pruner_ != nullptr) {
      ctx.attach_postures = [this, &map](std::vector<SemanticCandidate>* cs) { attachPostures(map, cs); };
    }
    if (pruner_ != nullptr) pruner_->beginCycle(ctx);
    for (const auto& obj : objects->objects()) {
      if (std::find(config_.target_classes.begin(), config_.target_classes.end(), obj->classId()) ==
          config_.target_classes.end()) {
        continue;
      }
      std::vector<SemanticCandidate> c = candidate_cache_.candidates(map, grid_, field, *obj, config_.semantic, t_s);
      // Postures are evaluated where they are read: the pruner asks for them when it builds
      // a request (ctx.attach_postures), the tour's below.
      candidates_.insert(candidates_.end(), c.begin(), c.end());
      const auto t_keep = std::chrono::steady_clock::now();
      const std::optional<std::vector<int>> kept = pruner_ ? pruner_->keep(ctx, *obj, c) : std::nullopt;
      cycle_pruner_ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_keep).count();
      const std::vector<SemanticCandidate> chosen = kept ? keptCandidates(c, *kept, sectors_) : bestPerSector(c, sectors_);
      best.insert(best.end(), chosen.begin(), chosen.end());
    }
  }
  std::stable_sort(best.begin(), best.end(),
                   [&](const auto& a, const auto& b) { return field.cost(a.cell) < field.cost(b.cell); });
  if (static_cast<int>(best.size()) > config_.max_semantic_viewpoints) {
    best.resize(static_cast<size_t>(config_.max_semantic_viewpoints));
  }
  if (postures) attachPostures(map, &best);
  std::vector<Viewpoint> nodes;
  for (const SemanticCandidate& s : best) {
    Viewpoint v;
    v.kind = Viewpoint::Kind::kSemantic;
    v.position_W = s.position_W;
    v.cell = s.cell;
    v.yaw_rad = s.yaw_rad;
    v.object_id = s.object_id;
    v.sector = s.sector;
    v.value = s.score_px2;
    v.object_box_W = s.object_box_W;
    v.posture = s.posture;
    nodes.push_back(v);
  }
  return nodes;
}

Plan ExplorationPlanner::plan(const map::OccupancyMap& map, const semantic::ObjectMap* objects,
                              const Vector2d& robot_W, double robot_yaw, double t_s) {
  const auto t0 = std::chrono::steady_clock::now();
  Plan plan;
  Vector2i rc = grid_.cellOf(robot_W);
  rc = rc.cwiseMax(Vector2i(0, 0)).cwiseMin(Vector2i(grid_.width() - 1, grid_.height() - 1));
  robot_field_.emplace(grid_, grid_.index(rc));
  const DistanceField& field = *robot_field_;

  // Exploration viewpoints.
  const std::vector<FrontierCluster> clusters = findFrontiers(grid_, config_.min_frontier_cells);
  const auto t1 = std::chrono::steady_clock::now();
  const std::vector<ExplorationViewpoint> evs =
      selectExplorationViewpoints(map, grid_, field, clusters, gains_, config_.exploration);
  const auto t2 = std::chrono::steady_clock::now();
  std::vector<Viewpoint> nodes = explorationNodes(evs);
  cycle_postures_ = cycle_posture_evaluations_ = 0;
  cycle_posture_ms_ = cycle_pruner_ms_ = 0.0;
  const std::vector<Viewpoint> semantic = semanticNodes(map, objects, robot_W, t_s);
  nodes.insert(nodes.end(), semantic.begin(), semantic.end());
  const auto t3 = std::chrono::steady_clock::now();
  plan.stats.frontier_clusters = clusters.size();
  plan.stats.exploration_viewpoints = evs.size();
  plan.stats.semantic_candidates = candidates_.size();
  plan.stats.semantic_viewpoints = semantic.size();
  plan.stats.posture_candidates = cycle_postures_;
  plan.stats.posture_evaluations = cycle_posture_evaluations_;

  if (!nodes.empty()) {
    const CostMatrix matrix = tourCostMatrix(grid_, field, robot_W, robot_yaw, nodes, robot_,
                                             {config_.exact_neighbours, config_.detour_factor}, path_costs_.get());
    TspOptions to;
    to.time_limit_ms = std::numeric_limits<double>::infinity();
    to.max_iterations = config_.tsp_iterations;
    to.seed = config_.seed;
    to.warm_start = warmStart(nodes);
    dumpTspProblemIfAsked(matrix, TourEnds::openFrom(0), to);  // POSE_TSP_DUMP=DIR: benchmark corpus
    const TspResult r = solveTsp(matrix, TourEnds::openFrom(0), to);
    for (size_t k = 1; k < r.order.size(); ++k) plan.tour.push_back(nodes[static_cast<size_t>(r.order[k] - 1)]);
    plan.stats.tour_cost = r.cost;
  }
  last_tour_ = plan.tour;
  if (path_costs_) path_costs_->endCycle();
  if (plannerProfiling()) {
    auto ms = [](auto a, auto b) { return std::chrono::duration<double, std::milli>(b - a).count(); };
    const auto t4 = std::chrono::steady_clock::now();
    std::fprintf(stderr, "plan: field+frontiers %.1f ms (%zu clusters), exploration %.1f ms (%zu, gains %zu), semantic %.1f ms (%zu), tsp %.1f ms, postures %zu (%zu evaluated), posture grids %.1f ms, pruner %.1f ms\n",
                 ms(t0, t1), clusters.size(), ms(t1, t2), evs.size(), gains_.evaluations(), ms(t2, t3), semantic.size(), ms(t3, t4),
                 cycle_postures_, cycle_posture_evaluations_, cycle_posture_ms_, cycle_pruner_ms_);
  }
  plan.stats.gain_evaluations = gains_.evaluations();
  plan.stats.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return plan;
}

void ExplorationPlanner::exclude(const Viewpoint& v) {
  if (v.kind == Viewpoint::Kind::kSemantic) {
    sectors_.retire(v.object_id, v.sector);
  } else {
    excluded_positions_.push_back(v.position_W);
  }
}

std::vector<Vector2d> ExplorationPlanner::pathTo(const Viewpoint& v) const {
  if (!robot_field_) return {};
  const std::vector<int> cells = robot_field_->cellsTo(v.cell);
  if (cells.empty()) return {};
  std::vector<Vector2d> wps = simplifyPath(grid_, cells);
  wps.back() = v.position_W;  // the exact viewpoint, not its cell centre
  return wps;
}

}  // namespace pose::planning
