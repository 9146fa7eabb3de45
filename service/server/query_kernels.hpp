#pragma once
/// The Queries RPCs without gRPC: each request through its validation (request_validation)
/// and then its kernel, on the map it names (a session's, under the session's lock, or a
/// snapshot's). The callback service calls these; so do the fuzzers.
#include <functional>

#include "pose/v1/pose.pb.h"
#include "server/server_state.hpp"

namespace pose::service {

/// Asked between chunks of a long kernel (every 65 536 rays, 8 posture candidates, each TSP
/// perturbation round); true stops it: Cancelled is thrown (the TSP answers its best tour).
using StopCheck = std::function<bool()>;

v1::CastRaysResponse castRays(ServerState& state, const v1::CastRaysRequest& request, const StopCheck& stop);
v1::PostureGridResponse evaluatePostureGrid(ServerState& state, const v1::PostureGridRequest& request,
                                            const StopCheck& stop);
/// `ms_to_deadline`: the call's time left (infinity without a deadline).
v1::SolveTspResponse solveTsp(ServerState& state, const v1::SolveTspRequest& request, const StopCheck& stop,
                              double ms_to_deadline);

}  // namespace pose::service
