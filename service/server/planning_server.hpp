#pragma once
/// The planning server (`pose serve`): the pose.v1 services over gRPC's callback API, one
/// PlanningSession per robot, gRPC health checking and reflection, token authentication,
/// optional TLS, and a graceful shutdown that saves every session's map so that a restarted
/// server resumes where it stopped (OpenSession{resume: true}).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

namespace pose::service {

struct ServerOptions {
  /// host:port; port 0 picks a free one (see PlanningServer::port()).
  std::string listen = "127.0.0.1:50051";
  /// Required `authorization: Bearer <token>` metadata; empty: no authentication. The
  /// health service stays open (load balancers probe it without credentials).
  std::string token;
  /// PEM files; both set: TLS only (plaintext clients cannot connect).
  std::string tls_cert_path, tls_key_path;
  /// Session snapshots: <state_dir>/robots/<robot_name>/{map.posemap, session.json};
  /// VLM calls: <state_dir>/robots/<robot_name>/vlm/; sessions opened with record_mcap:
  /// <state_dir>/recordings/<session_id>.mcap. Empty: nothing is saved.
  std::filesystem::path state_dir;
  /// Largest message the server accepts or sends. gRPC's default of 4 MiB is too small for
  /// a dense scan with its panorama (an OS-1-64 frame at 2048 columns with a 2048 x 1024 PNG
  /// pair is about 8 MiB), so 64 MiB; larger is RESOURCE_EXHAUSTED.
  int max_message_bytes = 64 << 20;
  /// How long NextCommand waits for the frames it names before DEADLINE_EXCEEDED (when the
  /// call's own deadline is later or unset).
  double frame_wait_s = 30.0;
  /// One JSON object per line (structured logs); null: no logs.
  std::FILE* log = stderr;
};

class PlanningServer {
 public:
  explicit PlanningServer(ServerOptions options);
  ~PlanningServer();
  PlanningServer(const PlanningServer&) = delete;
  PlanningServer& operator=(const PlanningServer&) = delete;

  /// Binds and starts serving. Throws IoError when the address cannot be bound or the TLS
  /// files cannot be read.
  void start();
  /// The bound port (after start).
  int port() const;
  /// Stops accepting calls, gives running ones `grace_s` to finish, then saves each open
  /// session's snapshot (with a state_dir). Idempotent.
  void shutdown(double grace_s = 2.0);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pose::service
