#pragma once
/// The pose.v1 services, each a gRPC callback service over the shared ServerState. Every
/// method is a raw one (raw_messages.hpp): the server parses requests itself, so that a
/// message that does not parse is INVALID_ARGUMENT naming its type, never gRPC's silent
/// UNIMPLEMENTED, and a bad frame inside a stream is rejected without ending the stream.
#include "pose/v1/pose.grpc.pb.h"
#include "server/server_state.hpp"

namespace pose::service {

using grpc::ByteBuffer;
using grpc::CallbackServerContext;
using grpc::ServerUnaryReactor;

class SessionsService final
    : public v1::Sessions::WithRawCallbackMethod_OpenSession<v1::Sessions::WithRawCallbackMethod_CloseSession<
          v1::Sessions::WithRawCallbackMethod_ListSessions<v1::Sessions::Service>>> {
 public:
  explicit SessionsService(ServerState& state) : state_(state) {}
  ServerUnaryReactor* OpenSession(CallbackServerContext* ctx, const ByteBuffer* request, ByteBuffer* response) override;
  ServerUnaryReactor* CloseSession(CallbackServerContext* ctx, const ByteBuffer* request, ByteBuffer* response) override;
  ServerUnaryReactor* ListSessions(CallbackServerContext* ctx, const ByteBuffer* request, ByteBuffer* response) override;

 private:
  ServerState& state_;
};

class SensorsService final : public v1::Sensors::WithRawCallbackMethod_StreamFrames<v1::Sensors::Service> {
 public:
  explicit SensorsService(ServerState& state) : state_(state) {}
  grpc::ServerReadReactor<ByteBuffer>* StreamFrames(CallbackServerContext* ctx, ByteBuffer* summary) override;

 private:
  ServerState& state_;
};

class PlannerService final
    : public v1::Planner::WithRawCallbackMethod_GetTour<v1::Planner::WithRawCallbackMethod_WatchTour<
          v1::Planner::WithRawCallbackMethod_ReportArrival<v1::Planner::WithRawCallbackMethod_ExportMap<
              v1::Planner::WithRawCallbackMethod_NextCommand<
                  v1::Planner::WithRawCallbackMethod_GetReport<v1::Planner::Service>>>>>> {
 public:
  explicit PlannerService(ServerState& state) : state_(state) {}
  ServerUnaryReactor* GetTour(CallbackServerContext* ctx, const ByteBuffer* request, ByteBuffer* response) override;
  grpc::ServerWriteReactor<ByteBuffer>* WatchTour(CallbackServerContext* ctx, const ByteBuffer* request) override;
  ServerUnaryReactor* ReportArrival(CallbackServerContext* ctx, const ByteBuffer* request, ByteBuffer* response) override;
  ServerUnaryReactor* ExportMap(CallbackServerContext* ctx, const ByteBuffer* request, ByteBuffer* response) override;
  ServerUnaryReactor* NextCommand(CallbackServerContext* ctx, const ByteBuffer* request, ByteBuffer* response) override;
  ServerUnaryReactor* GetReport(CallbackServerContext* ctx, const ByteBuffer* request, ByteBuffer* response) override;

 private:
  ServerState& state_;
};

class QueriesService final
    : public v1::Queries::WithRawCallbackMethod_CastRays<v1::Queries::WithRawCallbackMethod_EvaluatePostureGrid<
          v1::Queries::WithRawCallbackMethod_SolveTsp<v1::Queries::Service>>> {
 public:
  explicit QueriesService(ServerState& state) : state_(state) {}
  ServerUnaryReactor* CastRays(CallbackServerContext* ctx, const ByteBuffer* request, ByteBuffer* response) override;
  ServerUnaryReactor* EvaluatePostureGrid(CallbackServerContext* ctx, const ByteBuffer* request,
                                          ByteBuffer* response) override;
  ServerUnaryReactor* SolveTsp(CallbackServerContext* ctx, const ByteBuffer* request, ByteBuffer* response) override;

 private:
  ServerState& state_;
};

}  // namespace pose::service
