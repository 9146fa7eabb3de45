// Queries: the performance-critical kernels as RPCs, on a session's map or a snapshot.
#include <cmath>
#include <limits>

#include "pose/map/map_snapshot.hpp"
#include "pose/planning/posture.hpp"
#include "pose/planning/tsp/tsp_solver.hpp"
#include "pose/raycast/ray_queries.hpp"
#include "server/services.hpp"
#include "wire/wire.hpp"

namespace pose::service {
namespace {

constexpr uint32_t kMaxTspNodes = 2000;  // n² costs: 32 MB of doubles, within the message limit

/// Runs f(map) on the map a request names: the session's (under its lock) or a snapshot's.
void withRequestMap(ServerState& state, const v1::MapSource& source,
                    const std::function<void(const map::OccupancyMap&)>& f) {
  switch (source.source_case()) {
    case v1::MapSource::kSessionId: state.find(source.session_id())->withMap(f); return;
    case v1::MapSource::kSnapshot: f(map::decodeSnapshot(source.snapshot(), "map.snapshot")); return;
    default: throw InvalidArgument("map: set session_id or snapshot");
  }
}

planning::PostureGridOptions postureOptions(ServerState& state, const v1::PostureGridRequest& r) {
  planning::PostureGridOptions o;  // the sim profile's
  if (r.map().source_case() == v1::MapSource::kSessionId) o = state.find(r.map().session_id())->postureOptions();
  const v1::PostureGridOptions& w = r.options();
  auto degrees = [](const auto& values, const char* field) {
    std::vector<double> out;
    for (double v : values) {
      if (!std::isfinite(v) || std::abs(v) > 90.0) {
        throw InvalidArgument(std::string("options.") + field + ": " + std::to_string(v) + " is not in [-90, 90]");
      }
      out.push_back(v * kDegToRad);
    }
    return out;
  };
  if (w.pitches_deg_size() > 0) o.pitches_rad = degrees(w.pitches_deg(), "pitches_deg");
  if (w.rolls_deg_size() > 0) o.rolls_rad = degrees(w.rolls_deg(), "rolls_deg");
  if (w.half_fov_deg() != 0) o.half_fov_rad = w.half_fov_deg() * kDegToRad;
  if (w.range_m() != 0) o.range_m = w.range_m();
  if (w.box_inflation_m() != 0) o.box_inflation_m = w.box_inflation_m();
  for (double v : {w.half_fov_deg(), w.range_m(), w.box_inflation_m()}) {
    if (!std::isfinite(v) || v < 0) throw InvalidArgument("options: half_fov_deg, range_m and box_inflation_m must be finite and >= 0");
  }
  return o;
}

}  // namespace

grpc::ServerUnaryReactor* QueriesService::CastRays(grpc::CallbackServerContext* ctx, const v1::CastRaysRequest* r,
                                                   v1::CastRaysResponse* out) {
  return unaryCall(state_, ctx, "CastRays", [&] {
    const std::vector<wire::Ray> rays = wire::decodeRays(r->rays(), "rays");
    if (!std::isfinite(r->max_range_m()) || r->max_range_m() < 0) {
      throw InvalidArgument("max_range_m must be finite and >= 0 (0: 8 m)");
    }
    const double range = r->max_range_m() == 0 ? 8.0 : r->max_range_m();
    std::vector<Vector3d> origins(rays.size()), dirs(rays.size());
    for (size_t i = 0; i < rays.size(); ++i) {
      origins[i] = rays[i].origin;
      dirs[i] = rays[i].direction;
    }
    const auto policy = r->stop_at_unknown() ? raycast::UnknownPolicy::kStop : raycast::UnknownPolicy::kPassThrough;
    withRequestMap(state_, r->map(), [&](const map::OccupancyMap& m) {
      const std::vector<raycast::RayCastResult> res = raycast::castRays(m, origins, dirs, range, policy);
      out->mutable_outcomes()->Reserve(static_cast<int>(res.size()));
      out->mutable_distances_m()->Reserve(static_cast<int>(res.size()));
      std::string* keys = out->mutable_keys();
      keys->resize(12 * res.size());
      for (size_t i = 0; i < res.size(); ++i) {
        const auto o = res[i].outcome;
        out->add_outcomes(o == raycast::RayCastResult::Outcome::kOccupied  ? v1::CastRaysResponse::OCCUPIED
                          : o == raycast::RayCastResult::Outcome::kUnknown ? v1::CastRaysResponse::UNKNOWN
                                                                           : v1::CastRaysResponse::NO_HIT);
        out->add_distances_m(static_cast<float>(res[i].distance_m));
        const int32_t k[3] = {static_cast<int32_t>(res[i].key.x()), static_cast<int32_t>(res[i].key.y()),
                              static_cast<int32_t>(res[i].key.z())};
        std::memcpy(keys->data() + 12 * i, k, 12);
      }
    });
  });
}

grpc::ServerUnaryReactor* QueriesService::EvaluatePostureGrid(grpc::CallbackServerContext* ctx,
                                                              const v1::PostureGridRequest* r,
                                                              v1::PostureGridResponse* out) {
  return unaryCall(state_, ctx, "EvaluatePostureGrid", [&] {
    if (r->queries_size() == 0) throw InvalidArgument("queries: at least one candidate is needed");
    std::vector<planning::PostureQuery> queries;
    for (int i = 0; i < r->queries_size(); ++i) {
      const v1::PostureQuery& q = r->queries(i);
      const std::string where = "queries[" + std::to_string(i) + "]";
      if (!q.has_object_box()) throw InvalidArgument(where + ".object_box is not set");
      if (!std::isfinite(q.yaw())) throw InvalidArgument(where + ".yaw is not finite");
      planning::PostureQuery pq;
      pq.sensor_W = wire::fromWire(q.sensor(), where + ".sensor");
      pq.yaw_rad = q.yaw();
      pq.object_box_W = wire::boxFromWire(q.object_box(), where + ".object_box");
      queries.push_back(pq);
    }
    const planning::PostureGridOptions options = postureOptions(state_, *r);
    withRequestMap(state_, r->map(), [&](const map::OccupancyMap& m) {
      for (const planning::PostureGains& g : planning::evaluatePostureGrid(m, queries, options)) {
        v1::PostureGains* w = out->add_results();
        for (size_t v : g.gains) w->add_gains(static_cast<uint32_t>(v));
        w->set_level_gain(static_cast<uint32_t>(g.level_gain));
        w->set_best(g.best);
        w->set_adopt(g.adopt);
        w->set_pitch(g.pitch_rad);
        w->set_roll(g.roll_rad);
      }
    });
  });
}

grpc::ServerUnaryReactor* QueriesService::SolveTsp(grpc::CallbackServerContext* ctx, const v1::SolveTspRequest* r,
                                                   v1::SolveTspResponse* out) {
  return unaryCall(state_, ctx, "SolveTsp", [&] {
    if (r->n() > kMaxTspNodes) {
      throw InvalidArgument("n = " + std::to_string(r->n()) + " exceeds " + std::to_string(kMaxTspNodes));
    }
    const auto n = static_cast<int>(r->n());
    if (static_cast<uint64_t>(r->costs_size()) != static_cast<uint64_t>(n) * static_cast<uint64_t>(n)) {
      throw InvalidArgument("costs has " + std::to_string(r->costs_size()) + " values; n x n = " +
                            std::to_string(static_cast<uint64_t>(n) * n) + " expected");
    }
    const planning::CostMatrix costs(n, std::vector<double>(r->costs().begin(), r->costs().end()));
    planning::TourEnds ends;
    switch (r->ends()) {
      case v1::SolveTspRequest::CLOSED: ends = planning::TourEnds::closed(static_cast<int>(r->start())); break;
      case v1::SolveTspRequest::OPEN_FROM: ends = planning::TourEnds::openFrom(static_cast<int>(r->start())); break;
      case v1::SolveTspRequest::OPEN_BETWEEN:
        ends = planning::TourEnds::openBetween(static_cast<int>(r->start()), static_cast<int>(r->end()));
        break;
      default: throw InvalidArgument("ends " + std::to_string(r->ends()) + " is not CLOSED, OPEN_FROM or OPEN_BETWEEN");
    }
    if (!std::isfinite(r->time_limit_ms()) || r->time_limit_ms() < 0) {
      throw InvalidArgument("time_limit_ms must be finite and >= 0");
    }
    planning::TspOptions o;
    o.seed = r->seed();
    const bool deadline = r->time_limit_ms() > 0;
    o.time_limit_ms = deadline ? r->time_limit_ms() : std::numeric_limits<double>::infinity();
    o.max_iterations = r->max_iterations() > 0 ? r->max_iterations() : (deadline ? -1 : 1000);
    for (uint32_t v : r->warm_start()) o.warm_start.push_back(static_cast<int>(v));
    const planning::TspResult res = planning::solveTsp(costs, ends, o);
    for (int v : res.order) out->add_order(static_cast<uint32_t>(v));
    out->set_cost(res.cost);
    out->set_proven_optimal(res.proven_optimal);
    out->set_iterations(res.iterations);
  });
}

}  // namespace pose::service
