#pragma once
/// What every service of the planning server shares: the options, the open sessions, the
/// structured log, authentication and the mapping of engine errors to gRPC status codes.
///
/// Thread-safety: every member may be called from any gRPC thread at once. The session
/// table is guarded by one mutex (held only to look up, add or remove a session, never
/// while a session works), the log by another; options are immutable after construction.
/// Sessions are shared_ptr so that a call keeps its session alive while another closes it.
#include <atomic>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>
#include <nlohmann/json.hpp>

#include "pose/core/error.hpp"
#include "server/planning_server.hpp"
#include "server/planning_session.hpp"

namespace pose::service {

class ServerState {
 public:
  explicit ServerState(ServerOptions options) : options_(std::move(options)) {}
  const ServerOptions& options() const { return options_; }

  /// One JSON line: {"ts": ..., "level": ..., "event": ..., fields...}.
  void log(const char* level, const std::string& event, nlohmann::json fields = nlohmann::json::object());

  /// OK, or UNAUTHENTICATED when a token is configured and the call lacks it.
  grpc::Status authenticate(const grpc::CallbackServerContext* ctx) const;

  /// Opens a session (resuming a snapshot when asked); throws InvalidArgument / AlreadyOpen.
  std::shared_ptr<PlanningSession> open(const v1::OpenSessionRequest& request);
  /// Throws NotFound naming the id.
  std::shared_ptr<PlanningSession> find(const std::string& session_id) const;
  /// Removes it (saving its snapshot first when asked); throws NotFound.
  void close(const std::string& session_id, bool save_snapshot);
  std::vector<std::shared_ptr<PlanningSession>> sessions() const;
  /// Saves every open session's snapshot (shutdown). Returns how many were saved.
  size_t saveAll();
  /// Expires NextCommand waits past their limit, in every session.
  void expireWaits();

  /// Where a robot's snapshot lives ("" without a state_dir).
  std::filesystem::path robotDir(const std::string& robot_name) const;

 private:
  const ServerOptions options_;
  mutable std::mutex mu_;
  std::map<std::string, std::shared_ptr<PlanningSession>> sessions_;
  std::mutex log_mu_;
  uint64_t next_id_ = 1;
};

/// A robot already has an open session.
class AlreadyOpen : public Error {
 public:
  using Error::Error;
};

/// A call stopped early because its client cancelled it or its deadline passed.
class Cancelled : public Error {
 public:
  using Error::Error;
};

/// The status a caught exception maps to: InvalidArgument, FormatError, OutOfRange →
/// INVALID_ARGUMENT; NotFound → NOT_FOUND; AlreadyOpen → ALREADY_EXISTS; Cancelled →
/// CANCELLED; anything else → INTERNAL. The message is the exception's text.
grpc::Status statusOf(const std::exception& e);

/// Runs a unary handler body: authenticates, runs `body`, maps exceptions, logs failures,
/// and finishes the default reactor.
template <typename Body>
grpc::ServerUnaryReactor* unaryCall(ServerState& state, grpc::CallbackServerContext* ctx, const char* rpc, Body&& body) {
  grpc::ServerUnaryReactor* reactor = ctx->DefaultReactor();
  grpc::Status status = state.authenticate(ctx);
  if (status.ok() && ctx->IsCancelled()) status = grpc::Status(grpc::StatusCode::CANCELLED, "cancelled before it ran");
  if (status.ok()) {
    try {
      body();
    } catch (const std::exception& e) {
      status = statusOf(e);
    }
  }
  if (!status.ok()) {
    state.log("warn", "rpc_failed", {{"rpc", rpc}, {"code", static_cast<int>(status.error_code())},
                                     {"message", status.error_message()}, {"peer", ctx->peer()}});
  }
  reactor->Finish(status);
  return reactor;
}

}  // namespace pose::service
