#pragma once
/// The planning server (`pose serve`): the pose.v1 services over gRPC's callback API, one
/// PlanningSession per robot, gRPC health checking and reflection, token authentication,
/// optional TLS, and a graceful shutdown that saves every session's map so that a restarted
/// server resumes where it stopped (OpenSession{resume: true}).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "server/frame_log.hpp"
#include "server/limits.hpp"

namespace pose::service {

struct ServerOptions {
  /// host:port; port 0 picks a free one (see PlanningServer::port()).
  std::string listen = "127.0.0.1:50051";
  /// Required `authorization: Bearer <token>` metadata; empty: no authentication. The
  /// health service stays open (load balancers probe it without credentials).
  std::string token;
  /// PEM files; both set: TLS only (plaintext clients cannot connect).
  std::string tls_cert_path, tls_key_path;
  /// Each robot's saved state (robot_store.hpp): <state_dir>/robots/<robot_name>/ holds its
  /// latest snapshot and the frame log since; VLM calls go to .../vlm/; sessions opened with
  /// record_mcap: <state_dir>/recordings/<session_id>.mcap. Empty: nothing is saved (no
  /// snapshots, no frame log).
  std::filesystem::path state_dir;
  /// When the frame log reaches the disk (frame_log.hpp), and the interval for kInterval.
  WalSync wal_sync = WalSync::kInterval;
  double wal_sync_ms = 1000.0;
  /// A session with new frames is snapshotted (and its log truncated) this often, or as
  /// soon as its log segment passes wal_max_bytes.
  double snapshot_interval_s = 30.0;
  uint64_t wal_max_bytes = uint64_t{256} << 20;
  /// What one request or client may cost (limits.hpp).
  ServiceLimits limits;
  /// Threads for the calls that may run long (queries, OpenSession, ExportMap).
  int worker_threads = 8;
  /// Largest message the server accepts or sends. gRPC's default of 4 MiB is too small for
  /// a dense scan with its panorama (an OS-1-64 frame at 2048 columns with a 2048 x 1024 PNG
  /// pair is about 8 MiB), so 64 MiB; larger is RESOURCE_EXHAUSTED.
  int max_message_bytes = 64 << 20;
  /// How long NextCommand waits for the frames it names before DEADLINE_EXCEEDED (when the
  /// call's own deadline is later or unset).
  double frame_wait_s = 30.0;
  static constexpr double kMaxFrameWaitS = 3600.0;  ///< frame_wait_s lies in [0, this]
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
  /// Stops accepting calls, ends the open streams and waiting NextCommand calls at once
  /// (UNAVAILABLE / CANCELLED), syncs every frame log, gives running unary calls `grace_s`
  /// to finish, then snapshots each open session (with a state_dir). Idempotent.
  void shutdown(double grace_s = 2.0);
  /// The longest grace shutdown() gives (a longer one, or a NaN, is clamped to [0, this]).
  static constexpr double kMaxGraceS = 600.0;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pose::service
