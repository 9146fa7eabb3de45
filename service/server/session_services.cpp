// Sessions, Sensors and Planner: the services bound to a robot's engine session.
#include <atomic>

#include "server/services.hpp"

namespace pose::service {
namespace {

constexpr size_t kMaxRejectionsListed = 100;

/// StreamFrames: maps each frame as it is read, in order. A bad frame is rejected (named in
/// the summary) and the stream goes on; frames already mapped stay mapped.
class FrameReader final : public grpc::ServerReadReactor<v1::SensorFrame> {
 public:
  FrameReader(ServerState& state, grpc::CallbackServerContext* ctx, v1::StreamSummary* summary)
      : state_(state), ctx_(ctx), summary_(summary) {
    const grpc::Status auth = state_.authenticate(ctx);
    if (!auth.ok()) {
      Finish(auth);
      return;
    }
    StartRead(&frame_);
  }

  void OnReadDone(bool ok) override {
    if (!ok) {  // the client half-closed (or the call broke): summarise
      if (session_) {
        state_.log("info", "stream_closed", {{"session", session_->id()},
                                             {"accepted", summary_->frames_accepted()},
                                             {"rejected", summary_->frames_rejected()}});
      }
      Finish(grpc::Status::OK);
      return;
    }
    const uint64_t n = index_++;
    try {
      if (!session_) {
        session_ = state_.find(frame_.session_id());
      } else if (!frame_.session_id().empty() && frame_.session_id() != session_->id()) {
        throw InvalidArgument("session_id '" + frame_.session_id() + "' differs from the stream's session '" +
                              session_->id() + "'");
      }
      const wire::DecodedFrame d = wire::decodeFrame(frame_, session_->frameFormat());
      summary_->set_points_inserted(summary_->points_inserted() + session_->mapFrame(d));
      summary_->set_frames_accepted(summary_->frames_accepted() + 1);
    } catch (const NotFound& e) {
      Finish(grpc::Status(grpc::StatusCode::NOT_FOUND, e.what()));
      return;
    } catch (const std::exception& e) {
      if (!session_) {  // nothing to map into
        Finish(statusOf(e));
        return;
      }
      summary_->set_frames_rejected(summary_->frames_rejected() + 1);
      if (static_cast<size_t>(summary_->rejections_size()) < kMaxRejectionsListed) {
        summary_->add_rejections("frame " + std::to_string(n) + ": " + e.what());
      }
      state_.log("warn", "frame_rejected", {{"session", session_->id()}, {"frame", n}, {"message", e.what()}});
    }
    StartRead(&frame_);
  }

  void OnDone() override { delete this; }

 private:
  ServerState& state_;
  grpc::CallbackServerContext* ctx_;
  v1::StreamSummary* summary_;
  v1::SensorFrame frame_;
  std::shared_ptr<PlanningSession> session_;
  uint64_t index_ = 0;
};

/// NextCommand: waits (without holding a thread) until the session has mapped the frames
/// the robot sent, then asks the planner. Cancellation and the deadline end the wait.
class NextCommandReactor final : public grpc::ServerUnaryReactor {
 public:
  NextCommandReactor(ServerState& state, grpc::CallbackServerContext* ctx, const v1::NextCommandRequest* request,
                     v1::RobotCommand* response)
      : state_(state), ctx_(ctx), request_(request), response_(response) {}

  void start() {
    const grpc::Status auth = state_.authenticate(ctx_);
    if (!auth.ok()) return finishOnce(auth);
    try {
      session_ = state_.find(request_->session_id());
    } catch (const std::exception& e) {
      return finishOnce(statusOf(e));
    }
    const auto wait = std::chrono::duration_cast<PlanningSession::Clock::duration>(
        std::chrono::duration<double>(state_.options().frame_wait_s));
    ticket_ = session_->whenMapped(request_->frames_sent(), PlanningSession::Clock::now() + wait,
                                   [this](bool mapped) { run(mapped); });
    if (ctx_->IsCancelled() && session_->cancelWait(ticket_)) finishOnce(grpc::Status::CANCELLED);
  }

  void OnCancel() override {
    if (session_ && session_->cancelWait(ticket_)) finishOnce(grpc::Status(grpc::StatusCode::CANCELLED, "cancelled"));
  }
  void OnDone() override { delete this; }

 private:
  void run(bool mapped) {
    if (!mapped) {
      return finishOnce(grpc::Status(grpc::StatusCode::DEADLINE_EXCEEDED,
                                     "frames_sent " + std::to_string(request_->frames_sent()) + " but only " +
                                         std::to_string(session_->framesMapped()) + " frames arrived within " +
                                         std::to_string(state_.options().frame_wait_s) + " s"));
    }
    try {
      *response_ = session_->nextCommand(*request_);
      finishOnce(grpc::Status::OK);
    } catch (const std::exception& e) {
      finishOnce(statusOf(e));
    }
  }
  void finishOnce(const grpc::Status& s) {
    if (finished_.exchange(true)) return;
    if (!s.ok()) {
      state_.log("warn", "rpc_failed", {{"rpc", "NextCommand"}, {"code", static_cast<int>(s.error_code())},
                                        {"message", s.error_message()}});
    }
    Finish(s);
  }

  ServerState& state_;
  grpc::CallbackServerContext* ctx_;
  const v1::NextCommandRequest* request_;
  v1::RobotCommand* response_;
  std::shared_ptr<PlanningSession> session_;
  uint64_t ticket_ = 0;
  std::atomic<bool> finished_{false};
};

/// WatchTour: the current tour, then each new version. Writes never overlap; a version
/// that appears while one is being written is sent after it (the latest wins).
class TourWriter final : public grpc::ServerWriteReactor<v1::Tour> {
 public:
  TourWriter(ServerState& state, grpc::CallbackServerContext* ctx, const v1::WatchTourRequest* request)
      : state_(state), alive_(std::make_shared<Alive>()) {
    alive_->self = this;
    const grpc::Status auth = state_.authenticate(ctx);
    if (!auth.ok()) {
      finishOnce(auth);
      return;
    }
    try {
      session_ = state_.find(request->session_id());
    } catch (const std::exception& e) {
      finishOnce(statusOf(e));
      return;
    }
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
    finishOnceLocked(grpc::Status::OK);
  }
  void OnDone() override {
    if (session_) session_->unwatch(handle_);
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
    tour_ = session_->tour();
    StartWrite(&tour_);
  }
  void finishOnce(const grpc::Status& s) {
    std::lock_guard lock(alive_->mu);
    finishOnceLocked(s);
  }
  void finishOnceLocked(const grpc::Status& s) {
    if (finished_) return;
    finished_ = true;
    Finish(s);
  }

  ServerState& state_;
  std::shared_ptr<Alive> alive_;
  std::shared_ptr<PlanningSession> session_;
  uint64_t handle_ = 0;
  v1::Tour tour_;
  bool writing_ = false, pending_ = false, finished_ = false;
};

}  // namespace

grpc::ServerUnaryReactor* SessionsService::OpenSession(grpc::CallbackServerContext* ctx,
                                                       const v1::OpenSessionRequest* request, v1::Session* response) {
  return unaryCall(state_, ctx, "OpenSession", [&] {
    const auto s = state_.open(*request);
    *response = s->describe();
    state_.log("info", "session_opened", {{"session", s->id()}, {"robot", request->robot_name()},
                                          {"method", s->settings().method}, {"profile", s->settings().profile()},
                                          {"resumed", s->resumed()}, {"frames", s->framesMapped()}});
  });
}

grpc::ServerUnaryReactor* SessionsService::CloseSession(grpc::CallbackServerContext* ctx,
                                                        const v1::CloseSessionRequest* request,
                                                        v1::CloseSessionResponse*) {
  return unaryCall(state_, ctx, "CloseSession", [&] {
    state_.close(request->session_id(), request->save_snapshot());
    state_.log("info", "session_closed", {{"session", request->session_id()}, {"saved", request->save_snapshot()}});
  });
}

grpc::ServerUnaryReactor* SessionsService::ListSessions(grpc::CallbackServerContext* ctx, const v1::ListSessionsRequest*,
                                                        v1::ListSessionsResponse* response) {
  return unaryCall(state_, ctx, "ListSessions", [&] {
    for (const auto& s : state_.sessions()) *response->add_sessions() = s->describe();
  });
}

grpc::ServerReadReactor<v1::SensorFrame>* SensorsService::StreamFrames(grpc::CallbackServerContext* ctx,
                                                                       v1::StreamSummary* summary) {
  return new FrameReader(state_, ctx, summary);
}

grpc::ServerUnaryReactor* PlannerService::GetTour(grpc::CallbackServerContext* ctx, const v1::GetTourRequest* request,
                                                  v1::Tour* response) {
  return unaryCall(state_, ctx, "GetTour", [&] { *response = state_.find(request->session_id())->tour(); });
}

grpc::ServerWriteReactor<v1::Tour>* PlannerService::WatchTour(grpc::CallbackServerContext* ctx,
                                                              const v1::WatchTourRequest* request) {
  return new TourWriter(state_, ctx, request);
}

grpc::ServerUnaryReactor* PlannerService::ReportArrival(grpc::CallbackServerContext* ctx,
                                                        const v1::ArrivalReport* request, v1::PostureCommand* response) {
  return unaryCall(state_, ctx, "ReportArrival",
                   [&] { *response = state_.find(request->session_id())->arrival(*request); });
}

grpc::ServerUnaryReactor* PlannerService::ExportMap(grpc::CallbackServerContext* ctx,
                                                    const v1::ExportMapRequest* request, v1::MapExport* response) {
  return unaryCall(state_, ctx, "ExportMap",
                   [&] { *response = state_.find(request->session_id())->exportMap(*request); });
}

grpc::ServerUnaryReactor* PlannerService::NextCommand(grpc::CallbackServerContext* ctx,
                                                      const v1::NextCommandRequest* request,
                                                      v1::RobotCommand* response) {
  auto* reactor = new NextCommandReactor(state_, ctx, request, response);
  reactor->start();
  return reactor;
}

grpc::ServerUnaryReactor* PlannerService::GetReport(grpc::CallbackServerContext* ctx,
                                                    const v1::GetReportRequest* request, v1::PlannerReport* response) {
  return unaryCall(state_, ctx, "GetReport", [&] { *response = state_.find(request->session_id())->report(); });
}

}  // namespace pose::service
