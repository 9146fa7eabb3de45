#include "server/server_state.hpp"

#include <malloc.h>

#include <chrono>
#include <ctime>
#include <functional>

#include "pose/core/error.hpp"

namespace pose::service {

void ServerState::log(const char* level, const std::string& event, nlohmann::json fields) {
  if (options_.log == nullptr) return;
  const auto now = std::chrono::system_clock::now();
  const std::time_t secs = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  char ts[40];
  std::tm tm{};
  gmtime_r(&secs, &tm);
  std::strftime(ts, sizeof(ts), "%Y-%m-%dT%H:%M:%S", &tm);
  char stamp[48];
  std::snprintf(stamp, sizeof(stamp), "%s.%03dZ", ts, static_cast<int>(ms));
  nlohmann::json line = {{"ts", stamp}, {"level", level}, {"event", event}};
  line.update(fields);
  // Client text reaches the log (names, messages): bytes that are not UTF-8 are replaced
  // rather than making the dump throw.
  const std::string text = line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
  std::lock_guard lock(log_mu_);
  std::fputs(text.c_str(), options_.log);
  std::fflush(options_.log);
}

grpc::Status ServerState::authenticate(const grpc::CallbackServerContext* ctx) const {
  if (options_.token.empty()) return grpc::Status::OK;
  const auto& md = ctx->client_metadata();
  const auto it = md.find("authorization");
  if (it == md.end()) {
    return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "missing 'authorization: Bearer <token>' metadata");
  }
  const std::string value(it->second.data(), it->second.size());
  const std::string expected = "Bearer " + options_.token;
  // Constant-time comparison: the time taken does not tell how much of the token matched.
  unsigned char diff = value.size() == expected.size() ? 0 : 1;
  for (size_t i = 0; i < expected.size(); ++i) {
    diff |= static_cast<unsigned char>(expected[i] ^ (i < value.size() ? value[i] : 0));
  }
  if (diff != 0) return grpc::Status(grpc::StatusCode::UNAUTHENTICATED, "wrong token");
  return grpc::Status::OK;
}

std::filesystem::path ServerState::robotDir(const std::string& robot_name) const {
  if (options_.state_dir.empty()) return {};
  return options_.state_dir / "robots" / robot_name;
}

std::shared_ptr<PlanningSession> ServerState::open(const v1::OpenSessionRequest& request) {
  SessionSettings settings = settingsFromRequest(request, options_.limits);
  const std::filesystem::path dir = robotDir(settings.robot_name);
  if (!dir.empty()) settings.vlm_log_dir = (dir / "vlm").string();
  uint64_t n = 0;
  {
    // Reserve the robot: one OpenSession per robot at a time, so that its saved state is
    // read and rewritten by one of them only.
    std::lock_guard lock(mu_);
    for (const auto& [id, s] : sessions_) {
      if (s->settings().robot_name == settings.robot_name) {
        throw AlreadyOpen("robot '" + settings.robot_name + "' already has the open session " + id);
      }
    }
    if (opening_.count(settings.robot_name) > 0) {
      throw AlreadyOpen("robot '" + settings.robot_name + "' is being opened by another call");
    }
    if (sessions_.size() + opening_.size() >= static_cast<size_t>(options_.limits.max_sessions)) {
      throw LimitExceeded("OpenSession: " + std::to_string(sessions_.size()) +
                          " sessions are open: the limit max-sessions = " +
                          std::to_string(options_.limits.max_sessions));
    }
    opening_.insert(settings.robot_name);
    n = next_id_++;
  }
  struct Unreserve {
    ServerState* s;
    const std::string& robot;
    ~Unreserve() {
      std::lock_guard lock(s->mu_);
      s->opening_.erase(robot);
    }
  } unreserve{this, settings.robot_name};

  // Built (and its saved state read) outside the lock.
  const std::string id = settings.robot_name + "-" + std::to_string(n);
  if (request.record_mcap()) {
    if (options_.state_dir.empty()) throw InvalidArgument("record_mcap: this server has no --state-dir to record to");
    settings.recording_path = (options_.state_dir / "recordings" / (id + ".mcap")).string();
  }
  auto session = std::make_shared<PlanningSession>(id, settings);
  if (!dir.empty()) {
    RobotStore store(dir);
    if (request.resume()) {
      const PlanningSession::Restored r = session->restore(store);
      if (!r.dropped.empty()) {
        log("warn", "frame_log_tail_dropped", {{"robot", settings.robot_name}, {"message", r.dropped}});
      }
      if (r.found) {
        log("info", "session_restored", {{"robot", settings.robot_name}, {"snapshot_frames", r.snapshot_frames},
                                         {"replayed_frames", r.replayed}});
      }
      // A new snapshot of what was restored; the old log goes (also any part after a gap).
      if (r.found) {
        store.commit(session->takeSnapshot(), /*drop_all_logs=*/true);
      } else {
        store.clear();  // nothing usable (at most torn log segments)
      }
    } else {
      store.clear();
    }
    std::filesystem::create_directories(dir);
    session->attachLog(std::make_unique<FrameLogWriter>(dir, session->framesMapped() + 1), options_.wal_sync);
  }
  std::lock_guard lock(mu_);
  sessions_.emplace(session->id(), session);
  last_snapshot_[session.get()] = std::chrono::steady_clock::now();
  snapshot_frames_[session.get()] = session->framesMapped();
  return session;
}

std::shared_ptr<PlanningSession> ServerState::find(const std::string& session_id) const {
  validateSessionId(session_id);
  std::lock_guard lock(mu_);
  const auto it = sessions_.find(session_id);
  if (it == sessions_.end()) {
    throw NotFound("no open session " + wire::echo(session_id) + " (ListSessions shows the open ones)");
  }
  return it->second;
}

void ServerState::snapshotSession(PlanningSession& s, bool drop_all_logs) {
  const std::filesystem::path dir = robotDir(s.settings().robot_name);
  if (dir.empty()) return;
  std::lock_guard lock(snapshot_mu_);
  const SnapshotBytes bytes = s.takeSnapshot();
  RobotStore(dir).commit(bytes, drop_all_logs);
  std::lock_guard table(mu_);
  last_snapshot_[&s] = std::chrono::steady_clock::now();
  snapshot_frames_[&s] = bytes.frames;
}

void ServerState::close(const std::string& session_id, bool save_snapshot) {
  const std::shared_ptr<PlanningSession> s = find(session_id);
  const std::filesystem::path dir = robotDir(s->settings().robot_name);
  if (save_snapshot && dir.empty()) throw InvalidArgument("save_snapshot: this server has no --state-dir");
  {
    std::lock_guard lock(mu_);
    if (sessions_.erase(session_id) == 0) throw NotFound("no open session " + wire::echo(session_id));
    last_snapshot_.erase(s.get());
    snapshot_frames_.erase(s.get());
  }
  if (!dir.empty()) {
    std::lock_guard lock(snapshot_mu_);
    s->attachLog(nullptr, options_.wal_sync);  // frames still in flight on its stream are not logged
    if (save_snapshot) {
      RobotStore(dir).commit(s->takeSnapshot(), /*drop_all_logs=*/true);
    } else {
      RobotStore(dir).clear();
    }
  }
  s->finishRecording();
  // Freed sessions' memory goes back to the system (glibc keeps it in its arenas otherwise;
  // 500 opened and closed sessions kept it all).
  malloc_trim(0);
}

std::vector<std::shared_ptr<PlanningSession>> ServerState::sessions() const {
  std::lock_guard lock(mu_);
  std::vector<std::shared_ptr<PlanningSession>> out;
  for (const auto& [id, s] : sessions_) out.push_back(s);
  return out;
}

size_t ServerState::saveAll() {
  size_t n = 0;
  for (const auto& s : sessions()) {
    if (robotDir(s->settings().robot_name).empty()) continue;
    try {
      snapshotSession(*s, /*drop_all_logs=*/false);
      ++n;
      log("info", "snapshot_saved", {{"session", s->id()}, {"frames", s->framesMapped()}});
    } catch (const std::exception& e) {
      log("error", "snapshot_failed", {{"session", s->id()}, {"message", e.what()}});
    }
  }
  return n;
}

void ServerState::expireWaits() {
  const auto now = PlanningSession::Clock::now();
  for (const auto& s : sessions()) s->expireWaits(now);
}

void ServerState::syncLogs() {
  for (const auto& s : sessions()) {
    try {
      s->syncLog();
    } catch (const std::exception& e) {
      log("error", "frame_log_sync_failed", {{"session", s->id()}, {"message", e.what()}});
    }
  }
}

void ServerState::snapshotDue() {
  const auto now = std::chrono::steady_clock::now();
  const auto interval = std::chrono::duration<double>(options_.snapshot_interval_s);
  for (const auto& s : sessions()) {
    if (robotDir(s->settings().robot_name).empty()) continue;
    bool due = false;
    {
      std::lock_guard lock(mu_);
      const auto at = last_snapshot_.find(s.get());
      if (at == last_snapshot_.end()) continue;  // closed meanwhile
      const bool new_frames = s->framesMapped() != snapshot_frames_[s.get()];
      due = new_frames && (now - at->second >= interval || s->logBytes() >= options_.wal_max_bytes);
    }
    if (!due) continue;
    try {
      const auto t0 = std::chrono::steady_clock::now();
      snapshotSession(*s, /*drop_all_logs=*/false);
      log("info", "snapshot_saved",
          {{"session", s->id()},
           {"frames", s->framesMapped()},
           {"ms", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count()}});
    } catch (const std::exception& e) {
      log("error", "snapshot_failed", {{"session", s->id()}, {"message", e.what()}});
    }
  }
}

ServerState::StreamSlot& ServerState::StreamSlot::operator=(StreamSlot&& o) noexcept {
  if (this != &o) {
    release();
    state_ = std::exchange(o.state_, nullptr);
    key_ = std::move(o.key_);
  }
  return *this;
}

ServerState::StreamSlot::~StreamSlot() { release(); }

void ServerState::StreamSlot::release() noexcept {
  if (state_ == nullptr) return;
  std::lock_guard lock(state_->mu_);
  if (--state_->streams_[key_] <= 0) state_->streams_.erase(key_);
  state_ = nullptr;
}

ServerState::StreamSlot ServerState::acquireStream(const grpc::CallbackServerContext* ctx) {
  // Keyed by a hash of the presented credentials: the token itself is kept nowhere.
  const auto& md = ctx->client_metadata();
  const auto it = md.find("authorization");
  const std::string credentials = it == md.end() ? std::string() : std::string(it->second.data(), it->second.size());
  const std::string key = std::to_string(std::hash<std::string>{}(credentials));
  std::lock_guard lock(mu_);
  int& open = streams_[key];
  if (open >= options_.limits.max_streams_per_token) {
    if (open == 0) streams_.erase(key);
    throw LimitExceeded(std::to_string(open) + " streams are open with this token: the limit max-streams-per-token = " +
                        std::to_string(options_.limits.max_streams_per_token));
  }
  ++open;
  return StreamSlot(this, key);
}

bool ServerState::registerLongCall(grpc::CallbackServerContext* ctx) {
  std::lock_guard lock(calls_mu_);
  if (stopping_) return false;
  long_calls_.insert(ctx);
  return true;
}

void ServerState::unregisterLongCall(grpc::CallbackServerContext* ctx) {
  std::lock_guard lock(calls_mu_);
  long_calls_.erase(ctx);
}

void ServerState::cancelLongCalls() {
  {
    std::lock_guard lock(calls_mu_);
    stopping_ = true;
  }
  // Parked NextCommand calls are answered UNAVAILABLE; the streams are cancelled.
  for (const auto& s : sessions()) s->expireWaits(PlanningSession::Clock::time_point::max());
  std::lock_guard lock(calls_mu_);  // recursive: a cancelled call may unregister from within
  const std::vector<grpc::CallbackServerContext*> calls(long_calls_.begin(), long_calls_.end());
  for (grpc::CallbackServerContext* ctx : calls) {
    if (long_calls_.count(ctx) > 0) ctx->TryCancel();
  }
}

bool ServerState::stopping() const {
  std::lock_guard lock(calls_mu_);
  return stopping_;
}

grpc::Status statusOf(const std::exception& e) {
  using grpc::StatusCode;
  if (dynamic_cast<const InvalidArgument*>(&e) != nullptr || dynamic_cast<const FormatError*>(&e) != nullptr ||
      dynamic_cast<const OutOfRange*>(&e) != nullptr) {
    return grpc::Status(StatusCode::INVALID_ARGUMENT, e.what());
  }
  if (dynamic_cast<const LimitExceeded*>(&e) != nullptr) return grpc::Status(StatusCode::RESOURCE_EXHAUSTED, e.what());
  if (dynamic_cast<const NotFound*>(&e) != nullptr) return grpc::Status(StatusCode::NOT_FOUND, e.what());
  if (dynamic_cast<const AlreadyOpen*>(&e) != nullptr) return grpc::Status(StatusCode::ALREADY_EXISTS, e.what());
  if (dynamic_cast<const Cancelled*>(&e) != nullptr) return grpc::Status(StatusCode::CANCELLED, e.what());
  return grpc::Status(StatusCode::INTERNAL, e.what());
}

}  // namespace pose::service
