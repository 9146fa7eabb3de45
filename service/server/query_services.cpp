// Queries: the performance-critical kernels as RPCs, on a session's map or a snapshot
// (query_kernels.hpp: validation, then the kernel).
#include <chrono>
#include <limits>

#include "server/query_kernels.hpp"
#include "server/services.hpp"

namespace pose::service {
namespace {

/// Milliseconds left before the call's deadline (infinity without one).
double msToDeadline(const grpc::CallbackServerContext* ctx) {
  if (ctx->deadline() == std::chrono::system_clock::time_point::max()) return std::numeric_limits<double>::infinity();
  return std::chrono::duration<double, std::milli>(ctx->deadline() - std::chrono::system_clock::now()).count();
}

}  // namespace

grpc::ServerUnaryReactor* QueriesService::CastRays(CallbackServerContext* ctx, const ByteBuffer* in, ByteBuffer* out) {
  return pooledUnaryCall<v1::CastRaysRequest, v1::CastRaysResponse>(
      state_, ctx, "CastRays", in, out,
      [this](const v1::CastRaysRequest& r, v1::CastRaysResponse* response, const StopCheck& stop) {
        *response = castRays(state_, r, stop);
      });
}

grpc::ServerUnaryReactor* QueriesService::EvaluatePostureGrid(CallbackServerContext* ctx, const ByteBuffer* in,
                                                              ByteBuffer* out) {
  return pooledUnaryCall<v1::PostureGridRequest, v1::PostureGridResponse>(
      state_, ctx, "EvaluatePostureGrid", in, out,
      [this](const v1::PostureGridRequest& r, v1::PostureGridResponse* response, const StopCheck& stop) {
        *response = evaluatePostureGrid(state_, r, stop);
      });
}

grpc::ServerUnaryReactor* QueriesService::SolveTsp(CallbackServerContext* ctx, const ByteBuffer* in, ByteBuffer* out) {
  return pooledUnaryCall<v1::SolveTspRequest, v1::SolveTspResponse>(
      state_, ctx, "SolveTsp", in, out,
      [this, ctx](const v1::SolveTspRequest& r, v1::SolveTspResponse* response, const StopCheck& stop) {
        *response = solveTsp(state_, r, stop, msToDeadline(ctx));
      });
}

}  // namespace pose::service
