// Sessions, Sensors and Planner: the services bound to a robot's engine session.
#include <atomic>

#include "server/query_kernels.hpp"
#include "server/request_validation.hpp"
#include "server/services.hpp"

namespace pose::service {
namespace {

constexpr size_t kMaxRejectionsListed = 100;

const grpc::Status kShuttingDown(grpc::StatusCode::UNAVAILABLE, "the server is shutting down");

/// StreamFrames: maps each frame as it is read, in order. A bad frame — one that does not
/// parse, or does not decode — is rejected (named in the summary) and the stream goes on;
/// frames already mapped stay mapped.
class FrameReader final : public grpc::ServerReadReactor<ByteBuffer> {
 public:
  FrameReader(ServerState& state, CallbackServerContext* ctx, ByteBuffer* summary)
      : state_(state), ctx_(ctx), summary_out_(summary) {
    grpc::Status status = state_.authenticate(ctx);
    if (status.ok()) {
      try {
        slot_ = state_.acquireStream(ctx);
      } catch (const std::exception& e) {
        status = statusOf(e);
      }
    }
    if (status.ok() && !state_.registerLongCall(ctx)) status = kShuttingDown;
    if (!status.ok()) {
      finish(status);
      return;
    }
    registered_ = true;
    StartRead(&buffer_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) return end();
    const uint64_t n = index_++;
    v1::SensorFrame frame;
    bool parsed = false;
    try {
      parseMessage(buffer_, &frame, "frame " + std::to_string(n));
      parsed = true;
      if (!session_) {
        session_ = state_.find(frame.session_id());
      } else if (!frame.session_id().empty() && frame.session_id() != session_->id()) {
        throw InvalidArgument("session_id " + wire::echo(frame.session_id()) + " differs from the stream's session '" +
                              session_->id() + "'");
      }
      const wire::DecodedFrame d = wire::decodeFrame(frame, session_->frameFormat());
      summary_.set_points_inserted(summary_.points_inserted() + session_->mapFrame(d, bufferBytes(buffer_)));
      summary_.set_frames_accepted(summary_.frames_accepted() + 1);
    } catch (const NotFound& e) {
      return finish(grpc::Status(grpc::StatusCode::NOT_FOUND, e.what()));
    } catch (const std::exception& e) {
      if (!session_) return finish(statusOf(e));  // nothing to map into
      summary_.set_frames_rejected(summary_.frames_rejected() + 1);
      const std::string reason = parsed ? "frame " + std::to_string(n) + ": " + e.what() : std::string(e.what());
      if (static_cast<size_t>(summary_.rejections_size()) < kMaxRejectionsListed) summary_.add_rejections(reason);
      state_.log("warn", "frame_rejected", {{"session", session_->id()}, {"frame", n}, {"message", wire::echo(reason, 512)}});
    }
    StartRead(&buffer_);
  }

  void OnDone() override {
    if (registered_) state_.unregisterLongCall(ctx_);
    delete this;
  }

 private:
  /// The client half-closed, or the call broke (cancelled, or the server is stopping).
  void end() {
    if (state_.stopping()) {
      return finish(grpc::Status(grpc::StatusCode::UNAVAILABLE,
                                 "the server is shutting down; " + std::to_string(summary_.frames_accepted()) +
                                     " frames of this stream were accepted"));
    }
    if (session_) {
      try {
        if (state_.options().wal_sync == WalSync::kBatch) session_->syncLog();  // acknowledged: on disk first
      } catch (const std::exception& e) {
        return finish(statusOf(e));
      }
      state_.log("info", "stream_closed", {{"session", session_->id()},
                                           {"accepted", summary_.frames_accepted()},
                                           {"rejected", summary_.frames_rejected()}});
    }
    try {
      serializeMessage(summary_, summary_out_);
    } catch (const std::exception& e) {
      return finish(statusOf(e));
    }
    finish(grpc::Status::OK);
  }
  void finish(const grpc::Status& s) {
    if (finished_) return;
    finished_ = true;
    slot_ = {};  // free before the client hears the end (it may open the next stream at once)
    Finish(s);
  }

  ServerState& state_;
  CallbackServerContext* ctx_;
  ByteBuffer* summary_out_;
  ByteBuffer buffer_;
  v1::StreamSummary summary_;
  ServerState::StreamSlot slot_;
  std::shared_ptr<PlanningSession> session_;
  uint64_t index_ = 0;
  bool registered_ = false, finished_ = false;
};

/// NextCommand: waits (without holding a thread) until the session has mapped the frames
/// the robot sent, then asks the planner. Cancellation, shutdown and the deadline end the
/// wait.
class NextCommandReactor final : public grpc::ServerUnaryReactor {
 public:
  NextCommandReactor(ServerState& state, CallbackServerContext* ctx, const ByteBuffer* request, ByteBuffer* response)
      : state_(state), ctx_(ctx), request_bytes_(request), response_(response) {}

  void start() {
    const grpc::Status auth = state_.authenticate(ctx_);
    if (!auth.ok()) return finishOnce(auth);
    try {
      parseMessage(*request_bytes_, &request_);
      query_ = validateNextCommand(request_, state_.options().limits);
      session_ = state_.find(request_.session_id());
    } catch (const std::exception& e) {
      return finishOnce(statusOf(e));
    }
    if (!state_.registerLongCall(ctx_)) return finishOnce(kShuttingDown);
    registered_ = true;
    const auto wait = std::chrono::duration_cast<PlanningSession::Clock::duration>(
        std::chrono::duration<double>(state_.options().frame_wait_s));
    ticket_ = session_->whenMapped(query_.frames_sent, PlanningSession::Clock::now() + wait,
                                   [this](bool mapped) { run(mapped); });
    if (ctx_->IsCancelled() && session_->cancelWait(ticket_)) finishOnce(grpc::Status::CANCELLED);
  }

  void OnCancel() override {
    if (session_ && session_->cancelWait(ticket_)) {
      finishOnce(state_.stopping() ? kShuttingDown : grpc::Status(grpc::StatusCode::CANCELLED, "cancelled"));
    }
  }
  void OnDone() override {
    if (registered_) state_.unregisterLongCall(ctx_);
    delete this;
  }

 private:
  void run(bool mapped) {
    if (!mapped && state_.stopping()) return finishOnce(kShuttingDown);
    if (!mapped) {
      return finishOnce(grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                                     "frames_sent " + std::to_string(query_.frames_sent) + " but only " +
                                         std::to_string(session_->framesMapped()) + " frames arrived within " +
                                         std::to_string(state_.options().frame_wait_s) + " s"));
    }
    try {
      if (state_.options().wal_sync == WalSync::kBatch) session_->syncLog();  // the answer acknowledges them
      serializeMessage(session_->nextCommand(query_), response_);
      finishOnce(grpc::Status::OK);
    } catch (const std::exception& e) {
      finishOnce(statusOf(e));
    }
  }
  void finishOnce(const grpc::Status& s) {
    if (finished_.exchange(true)) return;
    if (!s.ok()) {
      state_.log("warn", "rpc_failed", {{"rpc", "NextCommand"}, {"code", static_cast<int>(s.error_code())},
                                        {"message", wire::echo(s.error_message(), 512)}});
    }
    Finish(s);
  }

  ServerState& state_;
  CallbackServerContext* ctx_;
  const ByteBuffer* request_bytes_;
  ByteBuffer* response_;
  v1::NextCommandRequest request_;
  NextCommandQuery query_;
  std::shared_ptr<PlanningSession> session_;
  uint64_t ticket_ = 0;
  bool registered_ = false;
  std::atomic<bool> finished_{false};
};

/// WatchTour: the current tour, then each new version. Writes never overlap; a version
/// that appears while one is being written is sent after it (the latest wins).
class TourWriter final : public grpc::ServerWriteReactor<ByteBuffer> {
 public:
  TourWriter(ServerState& state, CallbackServerContext* ctx, const ByteBuffer* request)
      : state_(state), ctx_(ctx), alive_(std::make_shared<Alive>()) {
    alive_->self = this;
    grpc::Status status = state_.authenticate(ctx);
    try {
      if (status.ok()) {
        v1::WatchTourRequest r;
        parseMessage(*request, &r);
        session_ = state_.find(r.session_id());
        slot_ = state_.acquireStream(ctx);
      }
    } catch (const std::exception& e) {
      status = statusOf(e);
    }
    if (status.ok() && !state_.registerLongCall(ctx)) status = kShuttingDown;
    if (!status.ok()) {
      session_.reset();
      finishOnce(status);
      return;
    }
    registered_ = true;
    std::weak_ptr<Alive> alive = alive_;
    handle_ = session_->watch([alive](uint64_t) {
      if (const auto a = alive.lock()) {
        std::lock_guard lock(a->mu);
        if (a->self != nullptr) a->self->onNewTourLocked();
      }
    });
    std::lock_guard lock(alive_->mu);
    onNewTourLocked();
  }

  void OnWriteDone(bool ok) override {
    std::lock_guard lock(alive_->mu);
    writing_ = false;
    if (!ok) return finishOnceLocked(grpc::Status::OK);
    if (pending_) {
      pending_ = false;
      onNewTourLocked();
    }
  }
  void OnCancel() override {
    std::lock_guard lock(alive_->mu);
    finishOnceLocked(state_.stopping() ? kShuttingDown : grpc::Status::OK);
  }
  void OnDone() override {
    if (session_) session_->unwatch(handle_);
    if (registered_) state_.unregisterLongCall(ctx_);
    {
      std::lock_guard lock(alive_->mu);
      alive_->self = nullptr;
    }
    delete this;
  }

 private:
  struct Alive {
    std::mutex mu;
    TourWriter* self = nullptr;
  };
  void onNewTourLocked() {
    if (finished_) return;
    if (writing_) {
      pending_ = true;
      return;
    }
    writing_ = true;
    try {
      serializeMessage(session_->tour(), &tour_);
    } catch (const std::exception& e) {
      writing_ = false;
      return finishOnceLocked(statusOf(e));
    }
    StartWrite(&tour_);
  }
  void finishOnce(const grpc::Status& s) {
    std::lock_guard lock(alive_->mu);
    finishOnceLocked(s);
  }
  void finishOnceLocked(const grpc::Status& s) {
    if (finished_) return;
    finished_ = true;
    slot_ = {};
    Finish(s);
  }

  ServerState& state_;
  CallbackServerContext* ctx_;
  std::shared_ptr<Alive> alive_;
  std::shared_ptr<PlanningSession> session_;
  ServerState::StreamSlot slot_;
  uint64_t handle_ = 0;
  ByteBuffer tour_;
  bool writing_ = false, pending_ = false, finished_ = false, registered_ = false;
};

}  // namespace

grpc::ServerUnaryReactor* SessionsService::OpenSession(CallbackServerContext* ctx, const ByteBuffer* in,
                                                       ByteBuffer* out) {
  return pooledUnaryCall<v1::OpenSessionRequest, v1::Session>(  // a resume replays the frame log
      state_, ctx, "OpenSession", in, out,
      [this](const v1::OpenSessionRequest& request, v1::Session* response, const StopCheck&) {
        const auto s = state_.open(request);
        *response = s->describe();
        state_.log("info", "session_opened", {{"session", s->id()}, {"robot", s->settings().robot_name},
                                              {"method", s->settings().method}, {"profile", s->settings().profile()},
                                              {"resumed", s->resumed()}, {"frames", s->framesMapped()}});
      });
}

grpc::ServerUnaryReactor* SessionsService::CloseSession(CallbackServerContext* ctx, const ByteBuffer* in,
                                                        ByteBuffer* out) {
  return rawUnaryCall<v1::CloseSessionRequest, v1::CloseSessionResponse>(
      state_, ctx, "CloseSession", in, out, [&](const v1::CloseSessionRequest& request, v1::CloseSessionResponse*) {
        state_.close(request.session_id(), request.save_snapshot());
        state_.log("info", "session_closed", {{"session", request.session_id()}, {"saved", request.save_snapshot()}});
      });
}

grpc::ServerUnaryReactor* SessionsService::ListSessions(CallbackServerContext* ctx, const ByteBuffer* in,
                                                        ByteBuffer* out) {
  return rawUnaryCall<v1::ListSessionsRequest, v1::ListSessionsResponse>(
      state_, ctx, "ListSessions", in, out, [&](const v1::ListSessionsRequest&, v1::ListSessionsResponse* response) {
        for (const auto& s : state_.sessions()) *response->add_sessions() = s->describe();
      });
}

grpc::ServerReadReactor<ByteBuffer>* SensorsService::StreamFrames(CallbackServerContext* ctx, ByteBuffer* summary) {
  return new FrameReader(state_, ctx, summary);
}

grpc::ServerUnaryReactor* PlannerService::GetTour(CallbackServerContext* ctx, const ByteBuffer* in, ByteBuffer* out) {
  return rawUnaryCall<v1::GetTourRequest, v1::Tour>(state_, ctx, "GetTour", in, out,
                                                    [&](const v1::GetTourRequest& request, v1::Tour* response) {
                                                      *response = state_.find(request.session_id())->tour();
                                                    });
}

grpc::ServerWriteReactor<ByteBuffer>* PlannerService::WatchTour(CallbackServerContext* ctx, const ByteBuffer* in) {
  return new TourWriter(state_, ctx, in);
}

grpc::ServerUnaryReactor* PlannerService::ReportArrival(CallbackServerContext* ctx, const ByteBuffer* in,
                                                        ByteBuffer* out) {
  return rawUnaryCall<v1::ArrivalReport, v1::PostureCommand>(
      state_, ctx, "ReportArrival", in, out, [&](const v1::ArrivalReport& request, v1::PostureCommand* response) {
        const ArrivalQuery q = validateArrival(request, state_.options().limits);
        *response = state_.find(request.session_id())->arrival(q);
      });
}

grpc::ServerUnaryReactor* PlannerService::ExportMap(CallbackServerContext* ctx, const ByteBuffer* in,
                                                    ByteBuffer* out) {
  return pooledUnaryCall<v1::ExportMapRequest, v1::MapExport>(  // PLY and snapshots of large maps take a while
      state_, ctx, "ExportMap", in, out,
      [this](const v1::ExportMapRequest& request, v1::MapExport* response, const StopCheck&) {
        *response = state_.find(request.session_id())->exportMap(request);
      });
}

grpc::ServerUnaryReactor* PlannerService::NextCommand(CallbackServerContext* ctx, const ByteBuffer* in,
                                                      ByteBuffer* out) {
  auto* reactor = new NextCommandReactor(state_, ctx, in, out);
  reactor->start();
  return reactor;
}

grpc::ServerUnaryReactor* PlannerService::GetReport(CallbackServerContext* ctx, const ByteBuffer* in,
                                                    ByteBuffer* out) {
  return rawUnaryCall<v1::GetReportRequest, v1::PlannerReport>(
      state_, ctx, "GetReport", in, out, [&](const v1::GetReportRequest& request, v1::PlannerReport* response) {
        *response = state_.find(request.session_id())->report();
      });
}

}  // namespace pose::service
