#pragma once
/// The robot side of the planning service: a small synchronous client that opens a
/// session, streams sensor frames, asks for the next command and fetches tours, reports
/// and maps. One RobotClient per robot; calls from one thread at a time (the frame stream
/// is one open call).
#include <memory>
#include <string>

#include <grpcpp/grpcpp.h>

#include "pose/core/error.hpp"
#include "pose/v1/pose.grpc.pb.h"

namespace pose::client {

/// A call the server answered with an error (or could not be made).
class RpcError : public Error {
 public:
  RpcError(const std::string& rpc, const grpc::Status& status);
  grpc::StatusCode code() const { return code_; }

 private:
  grpc::StatusCode code_;
};

struct ClientOptions {
  std::string target = "127.0.0.1:50051";  ///< host:port of `pose serve`
  std::string token;                       ///< sent as `authorization: Bearer <token>`
  /// PEM of the CA (or self-signed certificate) to trust; set: TLS, else plaintext.
  std::string tls_root_cert_path;
  double deadline_s = 120.0;               ///< per unary call
  int max_message_bytes = 64 << 20;        ///< matches the server's default
};

class RobotClient {
 public:
  /// Throws IoError when the TLS root certificate cannot be read.
  explicit RobotClient(ClientOptions options);
  ~RobotClient();

  const std::shared_ptr<grpc::Channel>& channel() const { return channel_; }
  /// Waits until the channel is connected; false after timeout_s.
  bool waitForConnected(double timeout_s);

  v1::Session open(const v1::OpenSessionRequest& request);
  void close(bool save_snapshot);
  const std::string& sessionId() const { return session_id_; }
  /// Frames of this session the server holds or was sent (Session.frames at open + sent).
  uint64_t framesSent() const { return frames_sent_; }

  /// Sends one frame on the session's stream (opened on first use). Throws RpcError when
  /// the stream broke (the server's status is then in the error).
  void send(v1::SensorFrame frame);
  /// Half-closes the stream and returns the server's summary (empty if none was open).
  v1::StreamSummary finishStream();

  /// The planner's next command (the server first maps every frame sent so far).
  v1::RobotCommand next(double mission_time_s, const v1::BodyState& state, bool blocked);
  v1::Tour tour();
  v1::PlannerReport report();
  v1::MapExport exportMap(bool snapshot, bool ply, bool objects);
  v1::PostureCommand reportArrival(const v1::ArrivalReport& report);

  v1::CastRaysResponse castRays(const v1::CastRaysRequest& request);
  v1::PostureGridResponse evaluatePostureGrid(const v1::PostureGridRequest& request);
  v1::SolveTspResponse solveTsp(const v1::SolveTspRequest& request);

 private:
  void prepare(grpc::ClientContext* ctx, bool deadline = true) const;
  /// One unary call with this client's token and deadline; throws RpcError on failure.
  template <typename Stub, typename Request, typename Response>
  Response unary(const char* rpc, Stub& stub,
                 grpc::Status (Stub::*method)(grpc::ClientContext*, const Request&, Response*),
                 const Request& request) const {
    grpc::ClientContext ctx;
    prepare(&ctx);
    Response out;
    const grpc::Status status = (stub.*method)(&ctx, request, &out);
    if (!status.ok()) throw RpcError(rpc, status);
    return out;
  }

  ClientOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<v1::Sessions::Stub> sessions_;
  std::unique_ptr<v1::Sensors::Stub> sensors_;
  std::unique_ptr<v1::Planner::Stub> planner_;
  std::unique_ptr<v1::Queries::Stub> queries_;
  std::string session_id_;
  uint64_t frames_sent_ = 0;
  std::unique_ptr<grpc::ClientContext> stream_ctx_;
  v1::StreamSummary stream_summary_;
  std::unique_ptr<grpc::ClientWriter<v1::SensorFrame>> stream_;
};

}  // namespace pose::client
