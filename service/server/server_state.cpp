#include "server/server_state.hpp"

#include <chrono>
#include <ctime>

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
  const std::string text = line.dump() + "\n";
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
  SessionSettings settings = settingsFromRequest(request);
  const std::filesystem::path dir = robotDir(settings.robot_name);
  if (!dir.empty()) settings.vlm_log_dir = (dir / "vlm").string();
  auto refuseIfOpenLocked = [&] {
    for (const auto& [id, s] : sessions_) {
      if (s->settings().robot_name == settings.robot_name) {
        throw AlreadyOpen("robot '" + settings.robot_name + "' already has the open session " + id);
      }
    }
  };
  uint64_t n = 0;
  {
    std::lock_guard lock(mu_);
    refuseIfOpenLocked();  // early, before building anything
    n = next_id_++;
  }
  // Built (and its snapshot read) outside the lock; checked again where it is registered, so
  // two concurrent opens for one robot cannot both succeed.
  const std::string id = settings.robot_name + "-" + std::to_string(n);
  if (request.record_mcap()) {
    if (options_.state_dir.empty()) throw InvalidArgument("record_mcap: this server has no --state-dir to record to");
    settings.recording_path = (options_.state_dir / "recordings" / (id + ".mcap")).string();
  }
  auto session = std::make_shared<PlanningSession>(id, settings);
  if (request.resume() && !dir.empty()) session->loadSnapshot(dir);
  std::lock_guard lock(mu_);
  refuseIfOpenLocked();
  sessions_.emplace(session->id(), session);
  return session;
}

std::shared_ptr<PlanningSession> ServerState::find(const std::string& session_id) const {
  std::lock_guard lock(mu_);
  const auto it = sessions_.find(session_id);
  if (it == sessions_.end()) {
    throw NotFound(session_id.empty() ? std::string("session_id is empty")
                                      : "no open session '" + session_id + "' (ListSessions shows the open ones)");
  }
  return it->second;
}

void ServerState::close(const std::string& session_id, bool save_snapshot) {
  const std::shared_ptr<PlanningSession> s = find(session_id);
  if (save_snapshot) {
    const std::filesystem::path dir = robotDir(s->settings().robot_name);
    if (dir.empty()) throw InvalidArgument("save_snapshot: this server has no --state-dir");
    s->saveSnapshot(dir);
  }
  s->finishRecording();
  std::lock_guard lock(mu_);
  sessions_.erase(session_id);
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
    const std::filesystem::path dir = robotDir(s->settings().robot_name);
    if (dir.empty()) continue;
    try {
      s->saveSnapshot(dir);
      ++n;
      log("info", "snapshot_saved", {{"session", s->id()}, {"dir", dir.string()}, {"frames", s->framesMapped()}});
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

grpc::Status statusOf(const std::exception& e) {
  using grpc::StatusCode;
  if (dynamic_cast<const InvalidArgument*>(&e) != nullptr || dynamic_cast<const FormatError*>(&e) != nullptr ||
      dynamic_cast<const OutOfRange*>(&e) != nullptr) {
    return grpc::Status(StatusCode::INVALID_ARGUMENT, e.what());
  }
  if (dynamic_cast<const NotFound*>(&e) != nullptr) return grpc::Status(StatusCode::NOT_FOUND, e.what());
  if (dynamic_cast<const AlreadyOpen*>(&e) != nullptr) return grpc::Status(StatusCode::ALREADY_EXISTS, e.what());
  if (dynamic_cast<const Cancelled*>(&e) != nullptr) return grpc::Status(StatusCode::CANCELLED, e.what());
  return grpc::Status(StatusCode::INTERNAL, e.what());
}

}  // namespace pose::service
