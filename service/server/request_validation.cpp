#include "server/request_validation.hpp"

#include <cmath>
#include <limits>

#include "pose/core/error.hpp"
#include "pose/core/types.hpp"
#include "wire/wire.hpp"

namespace pose::service {
namespace {

std::string num(double v) { return formatLimit(v); }

/// ceil(range / resolution): the voxel steps of one ray.
double stepsPerRay(double range_m, double resolution_m) { return std::ceil(range_m / resolution_m); }

}  // namespace

void validateSessionId(const std::string& id, const char* field) {
  if (id.empty()) throw NotFound(std::string(field) + " is empty");
  if (id.size() > kMaxSessionIdBytes) {
    throw NotFound("no open session " + wire::echo(id) + " (ListSessions shows the open ones)");
  }
}

void requireBounded(const Vector3d& p, const ServiceLimits& limits, const std::string& field) {
  if (p.cwiseAbs().maxCoeff() <= limits.max_coordinate_m) return;
  throw LimitExceeded(field + " (" + num(p.x()) + ", " + num(p.y()) + ", " + num(p.z()) + ") lies beyond +-" +
                      num(limits.max_coordinate_m) + " m: the limit max-coordinate-m = " +
                      num(limits.max_coordinate_m));
}

// --- CastRays ----------------------------------------------------------------------------

CastRaysQuery validateCastRays(const v1::CastRaysRequest& r, const ServiceLimits& limits) {
  if (r.map().source_case() == v1::MapSource::SOURCE_NOT_SET) throw InvalidArgument("map: set session_id or snapshot");
  if (r.map().source_case() == v1::MapSource::kSessionId) validateSessionId(r.map().session_id(), "map.session_id");
  CastRaysQuery q;
  wire::decodeRays(r.rays(), "rays", &q.origins_W, &q.directions_W);
  for (size_t i = 0; i < q.origins_W.size(); ++i) {
    if (q.origins_W[i].cwiseAbs().maxCoeff() > limits.max_coordinate_m) {
      requireBounded(q.origins_W[i], limits, "rays: ray " + std::to_string(i) + "'s origin");
    }
  }
  if (!std::isfinite(r.max_range_m()) || r.max_range_m() < 0 || r.max_range_m() > kMaxRayRangeM) {
    throw InvalidArgument("max_range_m " + num(r.max_range_m()) + " must be in [0, " + num(kMaxRayRangeM) +
                          "] (0: 8 m)");
  }
  q.range_m = r.max_range_m() == 0 ? 8.0 : r.max_range_m();
  q.policy = r.stop_at_unknown() ? raycast::UnknownPolicy::kStop : raycast::UnknownPolicy::kPassThrough;
  return q;
}

void checkCastRaysOnMap(const CastRaysQuery& q, const map::OccupancyMap& m, const ServiceLimits& limits) {
  const double steps = static_cast<double>(q.origins_W.size()) * stepsPerRay(q.range_m, m.resolution());
  requireWithin(steps, static_cast<double>(limits.max_ray_steps),
                "CastRays: " + std::to_string(q.origins_W.size()) + " rays x " +
                    num(stepsPerRay(q.range_m, m.resolution())) + " voxel steps =",
                "max-ray-steps");
  map::VoxelKey key;
  for (size_t i = 0; i < q.origins_W.size(); ++i) {  // name a bad ray before casting any
    if (!m.tryKeyOf(q.origins_W[i], &key)) {
      throw InvalidArgument("rays: ray " + std::to_string(i) + "'s origin lies beyond the map's key range");
    }
  }
}

// --- EvaluatePostureGrid ------------------------------------------------------------------

PostureGridQuery validatePostureGrid(const v1::PostureGridRequest& r, const ServiceLimits& limits) {
  if (r.map().source_case() == v1::MapSource::SOURCE_NOT_SET) throw InvalidArgument("map: set session_id or snapshot");
  if (r.map().source_case() == v1::MapSource::kSessionId) validateSessionId(r.map().session_id(), "map.session_id");
  if (r.queries_size() == 0) throw InvalidArgument("queries: at least one candidate is needed");
  if (r.queries_size() > kMaxPostureQueries) {
    throw InvalidArgument("queries: " + std::to_string(r.queries_size()) + " candidates exceed " +
                          std::to_string(kMaxPostureQueries) + " per call");
  }
  PostureGridQuery out;
  for (int i = 0; i < r.queries_size(); ++i) {
    const v1::PostureQuery& q = r.queries(i);
    const std::string where = "queries[" + std::to_string(i) + "]";
    if (!q.has_object_box()) throw InvalidArgument(where + ".object_box is not set");
    if (!std::isfinite(q.yaw())) throw InvalidArgument(where + ".yaw is not finite");
    planning::PostureQuery pq;
    pq.sensor_W = wire::fromWire(q.sensor(), where + ".sensor");
    requireBounded(pq.sensor_W, limits, where + ".sensor");
    pq.yaw_rad = q.yaw();
    pq.object_box_W = wire::boxFromWire(q.object_box(), where + ".object_box");
    requireBounded(pq.object_box_W.min(), limits, where + ".object_box.min");
    requireBounded(pq.object_box_W.max(), limits, where + ".object_box.max");
    out.queries.push_back(pq);
  }
  const v1::PostureGridOptions& w = r.options();
  auto degrees = [](const auto& values, const char* field) {
    std::vector<double> rad;
    for (double v : values) {
      if (!std::isfinite(v) || std::abs(v) > 90.0) {
        throw InvalidArgument(std::string("options.") + field + ": " + num(v) + " is not in [-90, 90]");
      }
      rad.push_back(v * kDegToRad);
    }
    return rad;
  };
  if (w.pitches_deg_size() > kMaxPostureGrid || w.rolls_deg_size() > kMaxPostureGrid) {
    throw InvalidArgument("options: more than " + std::to_string(kMaxPostureGrid) + " pitches or rolls");
  }
  if (w.pitches_deg_size() > 0) out.pitches_rad = degrees(w.pitches_deg(), "pitches_deg");
  if (w.rolls_deg_size() > 0) out.rolls_rad = degrees(w.rolls_deg(), "rolls_deg");
  const std::pair<double, const char*> scalars[] = {
      {w.half_fov_deg(), "half_fov_deg"}, {w.range_m(), "range_m"}, {w.box_inflation_m(), "box_inflation_m"}};
  for (const auto& [v, name] : scalars) {
    if (!std::isfinite(v) || v < 0) throw InvalidArgument(std::string("options.") + name + " " + num(v) + " must be finite and >= 0");
  }
  if (w.half_fov_deg() > 90.0) throw InvalidArgument("options.half_fov_deg " + num(w.half_fov_deg()) + " exceeds 90");
  if (w.range_m() > kMaxPostureRangeM) {
    throw InvalidArgument("options.range_m " + num(w.range_m()) + " exceeds " + num(kMaxPostureRangeM));
  }
  if (w.box_inflation_m() > kMaxBoxInflationM) {
    throw InvalidArgument("options.box_inflation_m " + num(w.box_inflation_m()) + " exceeds " + num(kMaxBoxInflationM));
  }
  if (w.half_fov_deg() != 0) out.half_fov_rad = w.half_fov_deg() * kDegToRad;
  if (w.range_m() != 0) out.range_m = w.range_m();
  if (w.box_inflation_m() != 0) out.box_inflation_m = w.box_inflation_m();
  return out;
}

planning::PostureGridOptions PostureGridQuery::resolve(planning::PostureGridOptions o) const {
  if (pitches_rad) o.pitches_rad = *pitches_rad;
  if (rolls_rad) o.rolls_rad = *rolls_rad;
  if (half_fov_rad) o.half_fov_rad = *half_fov_rad;
  if (range_m) o.range_m = *range_m;
  if (box_inflation_m) o.box_inflation_m = *box_inflation_m;
  if (o.range_m > kMaxPostureRangeM) throw InvalidArgument("options.range_m " + num(o.range_m) + " exceeds " + num(kMaxPostureRangeM));
  if (o.pitches_rad.size() * o.rolls_rad.size() > static_cast<size_t>(kMaxPostureGrid)) {
    throw InvalidArgument("options: " + std::to_string(o.pitches_rad.size() * o.rolls_rad.size()) +
                          " postures exceed " + std::to_string(kMaxPostureGrid));
  }
  return o;
}

void checkPostureGridOnMap(const PostureGridQuery& q, const planning::PostureGridOptions& o,
                           const map::OccupancyMap& m, const ServiceLimits& limits) {
  // The kernel's cost: it casts each direction of its lattice towards the box once
  // (voxel steps), then each posture counts over the rays of its band (cheaper per step:
  // about an eighth of a cast step per posture, measured).
  const double postures = static_cast<double>(o.pitches_rad.size() * o.rolls_rad.size());
  const double steps = stepsPerRay(o.range_m, m.resolution());
  double work = 0.0;
  map::VoxelKey key;
  for (size_t i = 0; i < q.queries.size(); ++i) {
    const planning::PostureQuery& pq = q.queries[i];
    const std::string where = "queries[" + std::to_string(i) + "]";
    if (!m.tryKeyOf(pq.sensor_W, &key)) throw InvalidArgument(where + ".sensor lies beyond the map's key range");
    work += static_cast<double>(planning::postureDirectionsBound(pq, o)) * steps * (1.0 + postures / 8.0);
  }
  // The kernel indexes one box grid per object (the candidates with the same box), only
  // within the reach of its candidates' sensors: the memory of the largest such grid.
  for (const planning::PostureBoxGroup& g : planning::postureBoxGroups(m, q.queries, o)) {
    const std::string where = "queries[" + std::to_string(g.queries.front()) + "]" +
                              (g.queries.size() > 1 ? " (and " + std::to_string(g.queries.size() - 1) +
                                                          " more with its object box)"
                                                    : std::string());
    requireWithin(g.voxels, static_cast<double>(limits.max_posture_box_voxels),
                  where + ": the inflated object box within the sensors' reach holds (voxels)",
                  "max-posture-box-voxels");
  }
  requireWithin(work, static_cast<double>(limits.max_posture_work),
                "EvaluatePostureGrid: " + std::to_string(q.queries.size()) + " candidates x their lattice directions x " +
                    num(steps) + " voxel steps x (1 + " + num(postures) + " postures / 8) =",
                "max-posture-work");
}

// --- SolveTsp ----------------------------------------------------------------------------

TspQuery validateSolveTsp(const v1::SolveTspRequest& r, const ServiceLimits& limits, double ms_to_deadline) {
  requireWithin(r.n(), limits.max_tsp_nodes, "SolveTsp: n =", "max-tsp-nodes");
  const uint64_t n = r.n();
  if (static_cast<uint64_t>(r.costs_size()) != n * n) {
    throw InvalidArgument("costs has " + std::to_string(r.costs_size()) + " values; n x n = " +
                          std::to_string(n * n) + " expected");
  }
  for (int k = 0; k < r.costs_size(); ++k) {
    const double c = r.costs(k);
    if (c > kMaxTspCost) {  // NaN, negative and infinite are named by CostMatrix
      throw InvalidArgument("cost(" + std::to_string(k / r.n()) + ", " + std::to_string(k % r.n()) + ") = " + num(c) +
                            " exceeds " + num(kMaxTspCost));
    }
  }
  auto node = [&](uint32_t v, const char* field) {
    if (n > 0 && v >= n) {
      throw InvalidArgument(std::string(field) + " = " + std::to_string(v) + " is not a node (n = " +
                            std::to_string(n) + ")");
    }
    return static_cast<int>(v);
  };
  TspQuery q;
  q.costs = planning::CostMatrix(static_cast<int>(n), std::vector<double>(r.costs().begin(), r.costs().end()));
  switch (r.ends()) {
    case v1::SolveTspRequest::CLOSED: q.ends = planning::TourEnds::closed(node(r.start(), "start")); break;
    case v1::SolveTspRequest::OPEN_FROM: q.ends = planning::TourEnds::openFrom(node(r.start(), "start")); break;
    case v1::SolveTspRequest::OPEN_BETWEEN:
      q.ends = planning::TourEnds::openBetween(node(r.start(), "start"), node(r.end(), "end"));
      break;
    default: throw InvalidArgument("ends " + std::to_string(r.ends()) + " is not CLOSED, OPEN_FROM or OPEN_BETWEEN");
  }
  if (static_cast<uint64_t>(r.warm_start_size()) > n) {
    throw InvalidArgument("warm_start has " + std::to_string(r.warm_start_size()) + " nodes for n = " + std::to_string(n));
  }
  for (uint32_t v : r.warm_start()) q.options.warm_start.push_back(node(v, "warm_start node"));
  if (!std::isfinite(r.time_limit_ms()) || r.time_limit_ms() < 0) {
    throw InvalidArgument("time_limit_ms " + num(r.time_limit_ms()) + " must be finite and >= 0");
  }
  requireWithin(static_cast<double>(r.max_iterations()), static_cast<double>(limits.max_tsp_iterations),
                "SolveTsp: max_iterations", "max-tsp-iterations");
  q.options.seed = r.seed();
  const bool timed = r.time_limit_ms() > 0;
  q.options.time_limit_ms = timed ? r.time_limit_ms() : std::numeric_limits<double>::infinity();
  q.options.max_iterations = r.max_iterations() > 0 ? r.max_iterations() : (timed ? -1 : 1000);
  // The server's cap, and the call's deadline (50 ms and a tenth of the time left are kept
  // for the answer), bound the search too: the best tour so far is returned by then.
  q.options.time_limit_ms = std::min(q.options.time_limit_ms, limits.max_tsp_time_ms);
  if (std::isfinite(ms_to_deadline)) {
    q.options.time_limit_ms = std::min(q.options.time_limit_ms, std::max(1.0, 0.9 * ms_to_deadline - 50.0));
  }
  return q;
}

// --- Planner -----------------------------------------------------------------------------

NextCommandQuery validateNextCommand(const v1::NextCommandRequest& r, const ServiceLimits& limits) {
  validateSessionId(r.session_id());
  if (!std::isfinite(r.mission_time_s()) || r.mission_time_s() < 0) {
    throw InvalidArgument("mission_time_s must be finite and >= 0");
  }
  if (!r.has_state()) throw InvalidArgument("state is not set");
  NextCommandQuery q;
  q.mission_time_s = r.mission_time_s();
  q.state = wire::fromWire(r.state(), "state");
  requireBounded(Vector3d(q.state.x_m, q.state.y_m, 0.0), limits, "state position");
  for (const auto& [v, name] : {std::pair{q.state.yaw_rad, "state.yaw"}, std::pair{q.state.pitch_rad, "state.pitch"},
                                std::pair{q.state.roll_rad, "state.roll"}}) {
    if (std::abs(v) > 1e6) throw InvalidArgument(std::string(name) + " " + num(v) + " is not an angle (|value| <= 1e6 rad)");
  }
  q.blocked = r.blocked();
  q.frames_sent = r.frames_sent();
  return q;
}

ArrivalQuery validateArrival(const v1::ArrivalReport& r, const ServiceLimits& limits) {
  validateSessionId(r.session_id());
  if (!r.has_body_pose()) throw InvalidArgument("body_pose is not set");
  ArrivalQuery q;
  q.object_id = r.object_id();
  q.sector = r.sector();
  q.T_W_B = wire::fromWire(r.body_pose(), "body_pose");
  requireBounded(q.T_W_B.translation(), limits, "body_pose.position");
  return q;
}

}  // namespace pose::service
