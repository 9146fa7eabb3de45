#pragma once
/// What every service of the planning server shares: the options, the open sessions, the
/// structured log, authentication and the mapping of engine errors to gRPC status codes.
///
/// Thread-safety: every member may be called from any gRPC thread at once. The session
/// table is guarded by one mutex (held only to look up, add or remove a session, never
/// while a session works), the log by another; options are immutable after construction.
/// Sessions are shared_ptr so that a call keeps its session alive while another closes it.
#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <grpcpp/grpcpp.h>
#include <nlohmann/json.hpp>

#include "pose/core/error.hpp"
#include "server/planning_server.hpp"
#include "server/planning_session.hpp"
#include "server/raw_messages.hpp"
#include "server/worker_pool.hpp"
#include "wire/wire.hpp"

namespace pose::service {

class ServerState {
 public:
  explicit ServerState(ServerOptions options) : options_(std::move(options)), pool_(options_.worker_threads) {}
  const ServerOptions& options() const { return options_; }
  /// The threads long calls run on (pooledUnaryCall).
  WorkerPool& pool() { return pool_; }

  /// One JSON line: {"ts": ..., "level": ..., "event": ..., fields...}. Strings that are not
  /// UTF-8 are written with replacement characters; no field ever holds the token.
  void log(const char* level, const std::string& event, nlohmann::json fields = nlohmann::json::object());

  /// OK, or UNAUTHENTICATED when a token is configured and the call lacks it.
  grpc::Status authenticate(const grpc::CallbackServerContext* ctx) const;

  /// Opens a session (resuming its robot's saved state when asked, else starting it
  /// afresh), with its frame log when there is a state_dir. Throws InvalidArgument /
  /// AlreadyOpen / LimitExceeded (max-sessions) / FormatError (a corrupt saved state, the
  /// file named).
  std::shared_ptr<PlanningSession> open(const v1::OpenSessionRequest& request);
  /// Throws NotFound naming the id.
  std::shared_ptr<PlanningSession> find(const std::string& session_id) const;
  /// Removes it: with save_snapshot its state is committed for a later resume, without it
  /// the robot's saved state is removed. Throws NotFound.
  void close(const std::string& session_id, bool save_snapshot);
  std::vector<std::shared_ptr<PlanningSession>> sessions() const;
  /// Snapshots every open session (shutdown). Returns how many were saved.
  size_t saveAll();
  /// Expires NextCommand waits past their limit, in every session.
  void expireWaits();
  /// Syncs every session's frame log (the interval policy).
  void syncLogs();
  /// Snapshots the sessions whose last snapshot is older than snapshot_interval_s (and
  /// that have new frames since), or whose log passed wal_max_bytes.
  void snapshotDue();

  /// Where a robot's snapshot lives ("" without a state_dir).
  std::filesystem::path robotDir(const std::string& robot_name) const;

  /// A StreamFrames or WatchTour call holds one of its token's max-streams-per-token slots
  /// while it is open; the slot is given back when this is destroyed.
  class StreamSlot {
   public:
    StreamSlot() = default;
    StreamSlot(ServerState* state, std::string key) : state_(state), key_(std::move(key)) {}
    StreamSlot(StreamSlot&& o) noexcept : state_(std::exchange(o.state_, nullptr)), key_(std::move(o.key_)) {}
    StreamSlot& operator=(StreamSlot&& o) noexcept;
    ~StreamSlot();

   private:
    void release() noexcept;
    ServerState* state_ = nullptr;
    std::string key_;
  };
  /// Takes a stream slot for the call's token; throws LimitExceeded naming the limit.
  StreamSlot acquireStream(const grpc::CallbackServerContext* ctx);

  /// Calls that wait for something (streams, parked NextCommand calls) register here, so
  /// that shutdown can end them at once instead of waiting out the grace period. register
  /// returns false once shutdown has begun (the call should finish UNAVAILABLE).
  bool registerLongCall(grpc::CallbackServerContext* ctx);
  void unregisterLongCall(grpc::CallbackServerContext* ctx);
  /// Marks the server stopping and cancels every registered call.
  void cancelLongCalls();
  bool stopping() const;

 private:
  void snapshotSession(PlanningSession& session, bool drop_all_logs);

  const ServerOptions options_;
  mutable std::mutex mu_;
  std::map<std::string, std::shared_ptr<PlanningSession>> sessions_;
  std::set<std::string> opening_;  // robots whose OpenSession is under way
  std::map<std::string, int> streams_;  // open stream calls per token key
  std::mutex log_mu_;
  std::mutex snapshot_mu_;  // one snapshot at a time (periodic, close, shutdown)
  std::map<const PlanningSession*, std::chrono::steady_clock::time_point> last_snapshot_;
  std::map<const PlanningSession*, uint64_t> snapshot_frames_;
  mutable std::recursive_mutex calls_mu_;
  std::set<grpc::CallbackServerContext*> long_calls_;
  bool stopping_ = false;
  uint64_t next_id_ = 1;
  WorkerPool pool_;  // last: joined first, while everything it may touch still exists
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
/// INVALID_ARGUMENT; LimitExceeded → RESOURCE_EXHAUSTED; NotFound → NOT_FOUND;
/// AlreadyOpen → ALREADY_EXISTS; Cancelled → CANCELLED; anything else → INTERNAL. The
/// message is the exception's text.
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
                                     {"message", wire::echo(status.error_message(), 512)}, {"peer", ctx->peer()}});
  }
  reactor->Finish(status);
  return reactor;
}

/// unaryCall for a raw method: parses the request (INVALID_ARGUMENT naming its type when
/// it does not parse), runs body(request, &response), serializes the response.
template <typename Request, typename Response, typename Body>
grpc::ServerUnaryReactor* rawUnaryCall(ServerState& state, grpc::CallbackServerContext* ctx, const char* rpc,
                                       const grpc::ByteBuffer* in, grpc::ByteBuffer* out, Body&& body) {
  return unaryCall(state, ctx, rpc, [&] {
    Request request;
    parseMessage(*in, &request);
    Response response;
    body(request, &response);
    serializeMessage(response, out);
  });
}

/// A unary call that may run long: authenticated and parsed at once, then body(request,
/// &response, stop) runs on the worker pool, where stop() turns true once the client has
/// cancelled, the deadline has passed or the server is shutting down — so kernels observe
/// cancellation (a method that computes in place holds a gRPC thread and never learns it).
template <typename Request, typename Response, typename Body>
grpc::ServerUnaryReactor* pooledUnaryCall(ServerState& state, grpc::CallbackServerContext* ctx, const char* rpc,
                                          const grpc::ByteBuffer* in, grpc::ByteBuffer* out, Body body) {
  class Reactor final : public grpc::ServerUnaryReactor {
   public:
    Reactor(ServerState& state, grpc::CallbackServerContext* ctx, const char* rpc, grpc::ByteBuffer* out, Body body)
        : state_(state), ctx_(ctx), rpc_(rpc), out_(out), body_(std::move(body)) {}
    void start(const grpc::ByteBuffer* in) {
      grpc::Status status = state_.authenticate(ctx_);
      if (status.ok()) {
        try {
          parseMessage(*in, &request_);
        } catch (const std::exception& e) {
          status = statusOf(e);
        }
      }
      if (status.ok() && !state_.registerLongCall(ctx_)) {
        status = grpc::Status(grpc::StatusCode::UNAVAILABLE, "the server is shutting down");
      }
      if (!status.ok()) return finish(status);
      registered_ = true;
      state_.pool().submit([this] { run(); });
    }
    void OnCancel() override { cancelled_ = true; }
    void OnDone() override {
      if (registered_) state_.unregisterLongCall(ctx_);
      delete this;
    }

   private:
    void run() {
      const auto deadline = ctx_->deadline();
      const std::function<bool()> stop = [this, deadline] {
        return cancelled_.load() || std::chrono::system_clock::now() > deadline;
      };
      grpc::Status status;
      try {
        if (stop()) throw Cancelled("cancelled before it ran");
        Response response;
        body_(request_, &response, stop);
        serializeMessage(response, out_);
      } catch (const std::exception& e) {
        status = statusOf(e);
      }
      finish(status);  // the last use of this: OnDone may follow at once
    }
    void finish(const grpc::Status& s) {
      if (!s.ok()) {
        state_.log("warn", "rpc_failed", {{"rpc", rpc_}, {"code", static_cast<int>(s.error_code())},
                                          {"message", wire::echo(s.error_message(), 512)}, {"peer", ctx_->peer()}});
      }
      Finish(s);
    }

    ServerState& state_;
    grpc::CallbackServerContext* ctx_;
    const char* rpc_;
    grpc::ByteBuffer* out_;
    Body body_;
    Request request_;
    std::atomic<bool> cancelled_{false};
    bool registered_ = false;
  };
  auto* reactor = new Reactor(state, ctx, rpc, out, std::move(body));
  reactor->start(in);
  return reactor;
}

}  // namespace pose::service
