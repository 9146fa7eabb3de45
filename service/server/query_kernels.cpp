#include "server/query_kernels.hpp"

#include <algorithm>
#include <cstring>

#include "pose/map/map_snapshot.hpp"
#include "server/request_validation.hpp"

namespace pose::service {
namespace {

/// Runs f(map) on the map a request names: the session's (under its lock) or a snapshot's.
void withRequestMap(ServerState& state, const v1::MapSource& source,
                    const std::function<void(const map::OccupancyMap&)>& f) {
  switch (source.source_case()) {
    case v1::MapSource::kSessionId: state.find(source.session_id())->withMap(f); return;
    case v1::MapSource::kSnapshot: f(map::decodeSnapshot(source.snapshot(), "map.snapshot")); return;
    default: throw InvalidArgument("map: set session_id or snapshot");
  }
}

void checkAlive(const StopCheck& stop) {
  if (stop && stop()) throw Cancelled("the call was cancelled or its deadline passed");
}

void fillCastRays(const std::vector<raycast::RayCastResult>& res, v1::CastRaysResponse* out) {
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
}

}  // namespace

v1::CastRaysResponse castRays(ServerState& state, const v1::CastRaysRequest& r, const StopCheck& stop) {
  const ServiceLimits& limits = state.options().limits;
  const CastRaysQuery q = validateCastRays(r, limits);
  std::vector<raycast::RayCastResult> res;
  withRequestMap(state, r.map(), [&](const map::OccupancyMap& m) {
    checkCastRaysOnMap(q, m, limits);
    constexpr size_t kChunk = 1 << 16;
    res.reserve(q.origins_W.size());
    for (size_t i = 0; i < q.origins_W.size(); i += kChunk) {
      checkAlive(stop);
      const size_t n = std::min(kChunk, q.origins_W.size() - i);
      const auto part = raycast::castRays(m, std::span(q.origins_W).subspan(i, n),
                                          std::span(q.directions_W).subspan(i, n), q.range_m, q.policy);
      res.insert(res.end(), part.begin(), part.end());
    }
  });
  v1::CastRaysResponse out;
  fillCastRays(res, &out);
  return out;
}

v1::PostureGridResponse evaluatePostureGrid(ServerState& state, const v1::PostureGridRequest& r,
                                            const StopCheck& stop) {
  const ServiceLimits& limits = state.options().limits;
  const PostureGridQuery q = validatePostureGrid(r, limits);
  planning::PostureGridOptions base;  // the sim profile's
  if (r.map().source_case() == v1::MapSource::kSessionId) base = state.find(r.map().session_id())->postureOptions();
  const planning::PostureGridOptions options = q.resolve(base);
  v1::PostureGridResponse out;
  withRequestMap(state, r.map(), [&](const map::OccupancyMap& m) {
    checkPostureGridOnMap(q, options, m, limits);
    std::vector<planning::PostureGains> gains;
    for (size_t i = 0; i < q.queries.size(); i += 8) {
      checkAlive(stop);
      const auto part = planning::evaluatePostureGrid(
          m, std::span(q.queries).subspan(i, std::min<size_t>(8, q.queries.size() - i)), options);
      gains.insert(gains.end(), part.begin(), part.end());
    }
    for (const planning::PostureGains& g : gains) {
      v1::PostureGains* w = out.add_results();
      for (size_t v : g.gains) w->add_gains(static_cast<uint32_t>(v));
      w->set_level_gain(static_cast<uint32_t>(g.level_gain));
      w->set_best(g.best);
      w->set_adopt(g.adopt);
      w->set_pitch(g.pitch_rad);
      w->set_roll(g.roll_rad);
    }
  });
  return out;
}

v1::SolveTspResponse solveTsp(ServerState& state, const v1::SolveTspRequest& r, const StopCheck& stop,
                              double ms_to_deadline) {
  TspQuery q = validateSolveTsp(r, state.options().limits, ms_to_deadline);
  q.options.should_stop = stop;
  const planning::TspResult res = planning::solveTsp(q.costs, q.ends, q.options);
  checkAlive(stop);  // a search that stopped because its caller went away answers no one
  v1::SolveTspResponse out;
  for (int v : res.order) out.add_order(static_cast<uint32_t>(v));
  out.set_cost(res.cost);
  out.set_proven_optimal(res.proven_optimal);
  out.set_iterations(res.iterations);
  return out;
}

}  // namespace pose::service
