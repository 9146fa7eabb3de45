#include "pose/client/robot_client.hpp"

#include <chrono>
#include <iterator>
#include <fstream>
#include <sstream>

namespace pose::client {
namespace {

void check(const char* rpc, const grpc::Status& status) {
  if (!status.ok()) throw RpcError(rpc, status);
}

const char* codeName(grpc::StatusCode c) {
  static const char* const kNames[] = {"OK", "CANCELLED", "UNKNOWN", "INVALID_ARGUMENT", "DEADLINE_EXCEEDED",
                                       "NOT_FOUND", "ALREADY_EXISTS", "PERMISSION_DENIED", "RESOURCE_EXHAUSTED",
                                       "FAILED_PRECONDITION", "ABORTED", "OUT_OF_RANGE", "UNIMPLEMENTED",
                                       "INTERNAL", "UNAVAILABLE", "DATA_LOSS", "UNAUTHENTICATED"};
  const auto i = static_cast<size_t>(c);
  return i < std::size(kNames) ? kNames[i] : "?";
}

}  // namespace

RpcError::RpcError(const std::string& rpc, const grpc::Status& status)
    : Error(rpc + " failed: " + codeName(status.error_code()) + ": " + status.error_message()),
      code_(status.error_code()) {}

RobotClient::RobotClient(ClientOptions options) : options_(std::move(options)) {
  std::shared_ptr<grpc::ChannelCredentials> creds;
  if (!options_.tls_root_cert_path.empty()) {
    std::ifstream in(options_.tls_root_cert_path, std::ios::binary);
    if (!in) throw IoError("cannot read the TLS root certificate '" + options_.tls_root_cert_path + "'");
    std::ostringstream pem;
    pem << in.rdbuf();
    grpc::SslCredentialsOptions ssl;
    ssl.pem_root_certs = pem.str();
    creds = grpc::SslCredentials(ssl);
  } else {
    creds = grpc::InsecureChannelCredentials();
  }
  grpc::ChannelArguments args;
  args.SetMaxReceiveMessageSize(options_.max_message_bytes);
  args.SetMaxSendMessageSize(options_.max_message_bytes);
  channel_ = grpc::CreateCustomChannel(options_.target, creds, args);
  sessions_ = v1::Sessions::NewStub(channel_);
  sensors_ = v1::Sensors::NewStub(channel_);
  planner_ = v1::Planner::NewStub(channel_);
  queries_ = v1::Queries::NewStub(channel_);
}

RobotClient::~RobotClient() {
  if (stream_) {
    stream_ctx_->TryCancel();
    (void)stream_->Finish();
  }
}

bool RobotClient::waitForConnected(double timeout_s) {
  return channel_->WaitForConnected(std::chrono::system_clock::now() +
                                    std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1000)));
}

void RobotClient::prepare(grpc::ClientContext* ctx, bool deadline) const {
  if (!options_.token.empty()) ctx->AddMetadata("authorization", "Bearer " + options_.token);
  if (deadline) {
    ctx->set_deadline(std::chrono::system_clock::now() +
                      std::chrono::milliseconds(static_cast<int64_t>(options_.deadline_s * 1000)));
  }
}

v1::Session RobotClient::open(const v1::OpenSessionRequest& request) {
  const v1::Session s = unary("OpenSession", *sessions_, &v1::Sessions::Stub::OpenSession, request);
  session_id_ = s.session_id();
  frames_sent_ = s.frames();
  return s;
}

void RobotClient::close(bool save_snapshot) {
  (void)finishStream();
  v1::CloseSessionRequest r;
  r.set_session_id(session_id_);
  r.set_save_snapshot(save_snapshot);
  (void)unary("CloseSession", *sessions_, &v1::Sessions::Stub::CloseSession, r);
}

void RobotClient::send(v1::SensorFrame frame) {
  if (!stream_) {
    stream_ctx_ = std::make_unique<grpc::ClientContext>();
    prepare(stream_ctx_.get(), /*deadline=*/false);
    stream_summary_.Clear();
    stream_ = sensors_->StreamFrames(stream_ctx_.get(), &stream_summary_);
  }
  if (frame.session_id().empty()) frame.set_session_id(session_id_);
  if (!stream_->Write(frame)) {  // the server ended the stream: its status says why
    const grpc::Status status = stream_->Finish();
    stream_.reset();
    throw RpcError("StreamFrames", status.ok() ? grpc::Status(grpc::StatusCode::UNAVAILABLE, "stream closed") : status);
  }
  ++frames_sent_;
}

v1::StreamSummary RobotClient::finishStream() {
  if (!stream_) return {};
  stream_->WritesDone();
  const grpc::Status status = stream_->Finish();
  stream_.reset();
  check("StreamFrames", status);
  return stream_summary_;
}

v1::RobotCommand RobotClient::next(double mission_time_s, const v1::BodyState& state, bool blocked) {
  v1::NextCommandRequest r;
  r.set_session_id(session_id_);
  r.set_mission_time_s(mission_time_s);
  *r.mutable_state() = state;
  r.set_frames_sent(frames_sent_);
  r.set_blocked(blocked);
  return unary("NextCommand", *planner_, &v1::Planner::Stub::NextCommand, r);
}

v1::Tour RobotClient::tour() {
  v1::GetTourRequest r;
  r.set_session_id(session_id_);
  return unary("GetTour", *planner_, &v1::Planner::Stub::GetTour, r);
}

v1::PlannerReport RobotClient::report() {
  v1::GetReportRequest r;
  r.set_session_id(session_id_);
  return unary("GetReport", *planner_, &v1::Planner::Stub::GetReport, r);
}

v1::MapExport RobotClient::exportMap(bool snapshot, bool ply, bool objects) {
  v1::ExportMapRequest r;
  r.set_session_id(session_id_);
  r.set_include_snapshot(snapshot);
  r.set_include_ply(ply);
  r.set_include_objects(objects);
  return unary("ExportMap", *planner_, &v1::Planner::Stub::ExportMap, r);
}

v1::PostureCommand RobotClient::reportArrival(const v1::ArrivalReport& report) {
  v1::ArrivalReport r = report;
  if (r.session_id().empty()) r.set_session_id(session_id_);
  return unary("ReportArrival", *planner_, &v1::Planner::Stub::ReportArrival, r);
}

v1::CastRaysResponse RobotClient::castRays(const v1::CastRaysRequest& request) {
  return unary("CastRays", *queries_, &v1::Queries::Stub::CastRays, request);
}

v1::PostureGridResponse RobotClient::evaluatePostureGrid(const v1::PostureGridRequest& request) {
  return unary("EvaluatePostureGrid", *queries_, &v1::Queries::Stub::EvaluatePostureGrid, request);
}

v1::SolveTspResponse RobotClient::solveTsp(const v1::SolveTspRequest& request) {
  return unary("SolveTsp", *queries_, &v1::Queries::Stub::SolveTsp, request);
}

}  // namespace pose::client
