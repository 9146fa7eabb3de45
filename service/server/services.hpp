#pragma once
/// The pose.v1 services, each a gRPC callback service over the shared ServerState.
#include "pose/v1/pose.grpc.pb.h"
#include "server/server_state.hpp"

namespace pose::service {

class SessionsService final : public v1::Sessions::CallbackService {
 public:
  explicit SessionsService(ServerState& state) : state_(state) {}
  grpc::ServerUnaryReactor* OpenSession(grpc::CallbackServerContext* ctx, const v1::OpenSessionRequest* request,
                                        v1::Session* response) override;
  grpc::ServerUnaryReactor* CloseSession(grpc::CallbackServerContext* ctx, const v1::CloseSessionRequest* request,
                                         v1::CloseSessionResponse* response) override;
  grpc::ServerUnaryReactor* ListSessions(grpc::CallbackServerContext* ctx, const v1::ListSessionsRequest* request,
                                         v1::ListSessionsResponse* response) override;

 private:
  ServerState& state_;
};

class SensorsService final : public v1::Sensors::CallbackService {
 public:
  explicit SensorsService(ServerState& state) : state_(state) {}
  grpc::ServerReadReactor<v1::SensorFrame>* StreamFrames(grpc::CallbackServerContext* ctx,
                                                         v1::StreamSummary* summary) override;

 private:
  ServerState& state_;
};

class PlannerService final : public v1::Planner::CallbackService {
 public:
  explicit PlannerService(ServerState& state) : state_(state) {}
  grpc::ServerUnaryReactor* GetTour(grpc::CallbackServerContext* ctx, const v1::GetTourRequest* request,
                                    v1::Tour* response) override;
  grpc::ServerWriteReactor<v1::Tour>* WatchTour(grpc::CallbackServerContext* ctx,
                                                const v1::WatchTourRequest* request) override;
  grpc::ServerUnaryReactor* ReportArrival(grpc::CallbackServerContext* ctx, const v1::ArrivalReport* request,
                                          v1::PostureCommand* response) override;
  grpc::ServerUnaryReactor* ExportMap(grpc::CallbackServerContext* ctx, const v1::ExportMapRequest* request,
                                      v1::MapExport* response) override;
  grpc::ServerUnaryReactor* NextCommand(grpc::CallbackServerContext* ctx, const v1::NextCommandRequest* request,
                                        v1::RobotCommand* response) override;
  grpc::ServerUnaryReactor* GetReport(grpc::CallbackServerContext* ctx, const v1::GetReportRequest* request,
                                      v1::PlannerReport* response) override;

 private:
  ServerState& state_;
};

class QueriesService final : public v1::Queries::CallbackService {
 public:
  explicit QueriesService(ServerState& state) : state_(state) {}
  grpc::ServerUnaryReactor* CastRays(grpc::CallbackServerContext* ctx, const v1::CastRaysRequest* request,
                                     v1::CastRaysResponse* response) override;
  grpc::ServerUnaryReactor* EvaluatePostureGrid(grpc::CallbackServerContext* ctx, const v1::PostureGridRequest* request,
                                                v1::PostureGridResponse* response) override;
  grpc::ServerUnaryReactor* SolveTsp(grpc::CallbackServerContext* ctx, const v1::SolveTspRequest* request,
                                     v1::SolveTspResponse* response) override;

 private:
  ServerState& state_;
};

}  // namespace pose::service
