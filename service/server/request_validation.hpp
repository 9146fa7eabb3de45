#pragma once
/// The planning server's validation layer: one function per request type that turns a
/// decoded pose.v1 message into the typed values its kernel takes, or throws naming the
/// field (InvalidArgument, NotFound) or the limit (LimitExceeded). Every RPC handler passes
/// its request through here before anything is allocated from it, so that geometry becomes
/// keys, ranges or allocations only once it is finite and bounded (by the session's volume
/// or an explicit ServiceLimits value). The fuzzers and the property tests call these same
/// functions (fuzz/, tests/service/validation_property_test.cpp).
///
/// Two steps where a bound depends on the map: validate*() needs only the request and the
/// limits; check*OnMap() runs once the map (a session's or a snapshot) is at hand and before
/// the kernel starts — work budgets are counted in voxel steps at that map's resolution.
#include <optional>
#include <string>
#include <vector>

#include "pose/map/occupancy_map.hpp"
#include "pose/planning/posture.hpp"
#include "pose/planning/tsp/tsp_solver.hpp"
#include "pose/raycast/ray_queries.hpp"
#include "pose/robot/body_state.hpp"
#include "pose/v1/pose.pb.h"
#include "server/limits.hpp"

namespace pose::service {

/// Contract limits of pose.proto (fixed, not configurable): they are part of the API.
inline constexpr double kMaxRayRangeM = 200.0;       ///< CastRays max_range_m
inline constexpr int kMaxPostureQueries = 1000;     ///< EvaluatePostureGrid candidates per call
inline constexpr int kMaxPostureGrid = 400;         ///< |Θ| x |Φ|
inline constexpr double kMaxPostureRangeM = 50.0;
inline constexpr double kMaxBoxInflationM = 10.0;
inline constexpr double kMaxTspCost = 1e12;         ///< sums of 2000 stay exact to 1e-3
inline constexpr size_t kMaxSessionIdBytes = 128;

/// A session id a request names: non-empty and short (NotFound otherwise, echoing it cut).
void validateSessionId(const std::string& session_id, const char* field = "session_id");

// --- CastRays ----------------------------------------------------------------------------
struct CastRaysQuery {
  std::vector<Vector3d> origins_W, directions_W;
  double range_m = 8.0;
  raycast::UnknownPolicy policy = raycast::UnknownPolicy::kPassThrough;
};
CastRaysQuery validateCastRays(const v1::CastRaysRequest& request, const ServiceLimits& limits);
/// Origins inside the map's key range (naming the first bad ray) and rays x steps within
/// max-ray-steps.
void checkCastRaysOnMap(const CastRaysQuery& query, const map::OccupancyMap& map, const ServiceLimits& limits);

// --- EvaluatePostureGrid ------------------------------------------------------------------
struct PostureGridQuery {
  std::vector<planning::PostureQuery> queries;
  /// The request's option overrides (unset: the session's, or the sim profile's, values).
  std::optional<std::vector<double>> pitches_rad, rolls_rad;
  std::optional<double> half_fov_rad, range_m, box_inflation_m;
  /// `base` with the overrides applied, checked against the contract limits (postures,
  /// range, half FOV).
  planning::PostureGridOptions resolve(planning::PostureGridOptions base) const;
};
PostureGridQuery validatePostureGrid(const v1::PostureGridRequest& request, const ServiceLimits& limits);
/// Candidates x postures x steps within max-posture-work, each object's box grid (the box
/// within its candidates' reach, planning::postureBoxGroups) at most max-posture-box-voxels,
/// sensors inside the map's key range.
void checkPostureGridOnMap(const PostureGridQuery& query, const planning::PostureGridOptions& options,
                           const map::OccupancyMap& map, const ServiceLimits& limits);

// --- SolveTsp ----------------------------------------------------------------------------
struct TspQuery {
  planning::CostMatrix costs;
  planning::TourEnds ends;
  /// Budgets resolved: the request's, capped by max-tsp-iterations, max-tsp-ms and the
  /// call's deadline (`ms_to_deadline`, infinity without one).
  planning::TspOptions options;
};
TspQuery validateSolveTsp(const v1::SolveTspRequest& request, const ServiceLimits& limits, double ms_to_deadline);

// --- Planner -----------------------------------------------------------------------------
struct NextCommandQuery {
  double mission_time_s = 0.0;
  robot::BodyState state;
  bool blocked = false;
  uint64_t frames_sent = 0;
};
NextCommandQuery validateNextCommand(const v1::NextCommandRequest& request, const ServiceLimits& limits);

struct ArrivalQuery {
  uint32_t object_id = 0;
  int32_t sector = 0;
  Isometry3d T_W_B = Isometry3d::Identity();
};
ArrivalQuery validateArrival(const v1::ArrivalReport& request, const ServiceLimits& limits);

/// |p| <= max-coordinate-m on every axis, else InvalidArgument naming `field`.
void requireBounded(const Vector3d& p_W, const ServiceLimits& limits, const std::string& field);

}  // namespace pose::service
