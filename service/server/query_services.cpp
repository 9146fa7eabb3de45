// Queries: the performance-critical kernels as RPCs, on a session's map or a snapshot.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>

#include "pose/map/map_snapshot.hpp"
#include "pose/planning/posture.hpp"
#include "pose/planning/tsp/tsp_solver.hpp"
#include "pose/raycast/ray_queries.hpp"
#include "server/services.hpp"
#include "wire/wire.hpp"

namespace pose::service {
namespace {

// Deliberate limits: a request within the message size must not buy unbounded work.
constexpr uint32_t kMaxTspNodes = 2000;      // n² costs: 32 MB of doubles, within the message limit
constexpr double kMaxRayRangeM = 200.0;      // CastRays: 2000 voxel steps per ray at 0.1 m
constexpr int kMaxPostureQueries = 1000;     // EvaluatePostureGrid: ~30 ms each on one core
constexpr int kMaxPostureGrid = 400;         // |Θ| x |Φ|
constexpr double kMaxPostureRangeM = 50.0;

/// Runs f(map) on the map a request names: the session's (under its lock) or a snapshot's.
void withRequestMap(ServerState& state, const v1::MapSource& source,
                    const std::function<void(const map::OccupancyMap&)>& f) {
  switch (source.source_case()) {
    case v1::MapSource::kSessionId: state.find(source.session_id())->withMap(f); return;
    case v1::MapSource::kSnapshot: f(map::decodeSnapshot(source.snapshot(), "map.snapshot")); return;
    default: throw InvalidArgument("map: set session_id or snapshot");
  }
}

/// Throws Cancelled when the call was cancelled or its deadline passed (checked between
/// chunks of a long kernel, so a caller that gave up does not keep the cores busy).
void checkAlive(const grpc::CallbackServerContext* ctx) {
  if (ctx->IsCancelled()) throw Cancelled("the call was cancelled or its deadline passed");
}

/// Milliseconds left before the call's deadline (infinity without one).
double msToDeadline(const grpc::CallbackServerContext* ctx) {
  if (ctx->deadline() == std::chrono::system_clock::time_point::max()) return std::numeric_limits<double>::infinity();
  return std::chrono::duration<double, std::milli>(ctx->deadline() - std::chrono::system_clock::now()).count();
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
  if (o.range_m > kMaxPostureRangeM) {
    throw InvalidArgument("options.range_m " + std::to_string(o.range_m) + " exceeds " + std::to_string(kMaxPostureRangeM));
  }
  if (o.half_fov_rad > 90.0 * kDegToRad) throw InvalidArgument("options.half_fov_deg exceeds 90");
  if (o.pitches_rad.size() * o.rolls_rad.size() > static_cast<size_t>(kMaxPostureGrid)) {
    throw InvalidArgument("options: " + std::to_string(o.pitches_rad.size() * o.rolls_rad.size()) +
                          " postures exceed " + std::to_string(kMaxPostureGrid));
  }
  return o;
}

}  // namespace

grpc::ServerUnaryReactor* QueriesService::CastRays(grpc::CallbackServerContext* ctx, const v1::CastRaysRequest* r,
                                                   v1::CastRaysResponse* out) {
  return unaryCall(state_, ctx, "CastRays", [&] {
    std::vector<Vector3d> origins, dirs;
    wire::decodeRays(r->rays(), "rays", &origins, &dirs);
    if (!std::isfinite(r->max_range_m()) || r->max_range_m() < 0 || r->max_range_m() > kMaxRayRangeM) {
      throw InvalidArgument("max_range_m " + std::to_string(r->max_range_m()) + " must be in [0, " +
                            std::to_string(kMaxRayRangeM) + "] (0: 8 m)");
    }
    const double range = r->max_range_m() == 0 ? 8.0 : r->max_range_m();
    const auto policy = r->stop_at_unknown() ? raycast::UnknownPolicy::kStop : raycast::UnknownPolicy::kPassThrough;
    std::vector<raycast::RayCastResult> res;
    withRequestMap(state_, r->map(), [&](const map::OccupancyMap& m) {
      for (size_t i = 0; i < origins.size(); ++i) {  // name a bad ray before casting any
        try {
          (void)m.keyOf(origins[i]);
        } catch (const OutOfRange& e) {
          throw InvalidArgument("rays: ray " + std::to_string(i) + ": " + e.what());
        }
      }
      constexpr size_t kChunk = 1 << 16;
      res.reserve(origins.size());
      for (size_t i = 0; i < origins.size(); i += kChunk) {
        checkAlive(ctx);
        const size_t n = std::min(kChunk, origins.size() - i);
        const auto part = raycast::castRays(m, std::span(origins).subspan(i, n), std::span(dirs).subspan(i, n), range,
                                            policy);
        res.insert(res.end(), part.begin(), part.end());
      }
    });
    // Fill the packed arrays in place (no per-element appends).
    const int n = static_cast<int>(res.size());
    out->mutable_outcomes()->Resize(n, v1::CastRaysResponse::NO_HIT);
    out->mutable_distances_m()->Resize(n, 0.0f);
    int* outcomes = out->mutable_outcomes()->mutable_data();
    float* distances = out->mutable_distances_m()->mutable_data();
    std::string* keys = out->mutable_keys();
    keys->resize(12 * res.size());
    for (int i = 0; i < n; ++i) {
      const raycast::RayCastResult& c = res[static_cast<size_t>(i)];
      outcomes[i] = c.outcome == raycast::RayCastResult::Outcome::kOccupied  ? v1::CastRaysResponse::OCCUPIED
                    : c.outcome == raycast::RayCastResult::Outcome::kUnknown ? v1::CastRaysResponse::UNKNOWN
                                                                             : v1::CastRaysResponse::NO_HIT;
      distances[i] = static_cast<float>(c.distance_m);
      const int32_t k[3] = {static_cast<int32_t>(c.key.x()), static_cast<int32_t>(c.key.y()),
                            static_cast<int32_t>(c.key.z())};
      std::memcpy(keys->data() + 12 * static_cast<size_t>(i), k, 12);
    }
  });
}

grpc::ServerUnaryReactor* QueriesService::EvaluatePostureGrid(grpc::CallbackServerContext* ctx,
                                                              const v1::PostureGridRequest* r,
                                                              v1::PostureGridResponse* out) {
  return unaryCall(state_, ctx, "EvaluatePostureGrid", [&] {
    if (r->queries_size() == 0) throw InvalidArgument("queries: at least one candidate is needed");
    if (r->queries_size() > kMaxPostureQueries) {
      throw InvalidArgument("queries: " + std::to_string(r->queries_size()) + " candidates exceed " +
                            std::to_string(kMaxPostureQueries) + " per call");
    }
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
      std::vector<planning::PostureGains> gains;
      for (size_t i = 0; i < queries.size(); i += 8) {
        checkAlive(ctx);
        const auto part = planning::evaluatePostureGrid(
            m, std::span(queries).subspan(i, std::min<size_t>(8, queries.size() - i)), options);
        gains.insert(gains.end(), part.begin(), part.end());
      }
      for (const planning::PostureGains& g : gains) {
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
    // The call's deadline bounds the search too (the best tour so far is returned by then);
    // 50 ms and a tenth of the time left are kept for the answer.
    const double left = msToDeadline(ctx);
    o.time_limit_ms = std::min(o.time_limit_ms, std::max(1.0, 0.9 * left - 50.0));
    for (uint32_t v : r->warm_start()) o.warm_start.push_back(static_cast<int>(v));
    const planning::TspResult res = planning::solveTsp(costs, ends, o);
    for (int v : res.order) out->add_order(static_cast<uint32_t>(v));
    out->set_cost(res.cost);
    out->set_proven_optimal(res.proven_optimal);
    out->set_iterations(res.iterations);
  });
}

}  // namespace pose::service
