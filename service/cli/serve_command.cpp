// `pose serve`: the planning server. Runs until SIGTERM or SIGINT, then shuts down
// gracefully, saving each open session's map snapshot under --state-dir.
#include <malloc.h>
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include "cli/commands.hpp"
#include "pose/planning/tsp/cost_matrix.hpp"
#include "server/planning_server.hpp"

namespace pose::cli {
namespace {

struct ServeArgs {
  std::string listen = "127.0.0.1:50051";
  std::string port_file;
  std::string token;
  std::string tls_cert, tls_key;
  std::string state_dir;
  int max_message_mb = 64;
  double frame_wait_s = 30.0;
  double grace_s = 5.0;
  std::string wal_sync = "interval";
  double wal_sync_ms = 1000.0;
  double snapshot_interval_s = 30.0;
  double wal_max_mb = 256.0;
  service::ServiceLimits limits;
};

/// Buffers past 256 KiB (a frame's points, a decoded panorama) are mapped and unmapped on
/// their own. glibc otherwise raises this threshold as such buffers are freed and serves
/// them from its per-thread arenas, whose fragmentation grew the server's RSS by ~3 MB/min
/// for as long as robots streamed (pose_load, docs/benchmarks.md). Setting the threshold
/// fixes it; MALLOC_MMAP_THRESHOLD_ in the environment still wins.
void boundHeapGrowth() {
  if (std::getenv("MALLOC_MMAP_THRESHOLD_") == nullptr) (void)mallopt(M_MMAP_THRESHOLD, 256 * 1024);
}

int runServe(const ServeArgs& a) {
  boundHeapGrowth();
  // Block the stop signals in every thread (gRPC's threads inherit this mask), then wait
  // for them here: no work happens inside a signal handler.
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGTERM);
  sigaddset(&stop, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);

  service::ServerOptions o;
  o.listen = a.listen;
  o.token = tokenOrEnvironment(a.token);
  o.tls_cert_path = a.tls_cert;
  o.tls_key_path = a.tls_key;
  o.state_dir = a.state_dir;
  o.max_message_bytes = a.max_message_mb << 20;
  o.frame_wait_s = a.frame_wait_s;
  o.wal_sync = service::walSyncFromName(a.wal_sync);
  o.wal_sync_ms = a.wal_sync_ms;
  o.snapshot_interval_s = a.snapshot_interval_s;
  o.wal_max_bytes = static_cast<uint64_t>(a.wal_max_mb * (1 << 20));
  o.limits = a.limits;
  service::PlanningServer server(o);
  server.start();
  if (!a.port_file.empty()) {  // written whole, then renamed: a reader never sees half a number
    const std::string tmp = a.port_file + ".tmp";
    std::ofstream(tmp) << server.port() << "\n";
    std::filesystem::rename(tmp, a.port_file);
  }
  int sig = 0;
  sigwait(&stop, &sig);
  std::fprintf(stderr, "pose serve: %s received, shutting down\n", sig == SIGTERM ? "SIGTERM" : "SIGINT");
  server.shutdown(a.grace_s);
  return 0;
}

}  // namespace

CommandRunner addServeCommand(CLI::App& app) {
  auto a = std::make_shared<ServeArgs>();
  CLI::App* cmd = app.add_subcommand("serve", "Run the planning server (gRPC, pose.v1)");
  cmd->add_option("--listen", a->listen, "host:port to listen on (port 0: any free port)")->capture_default_str();
  cmd->add_option("--port-file", a->port_file, "write the bound port to this file once serving");
  cmd->add_option("--token", a->token, "require 'authorization: Bearer TOKEN' on every call (or POSE_TOKEN)");
  cmd->add_option("--tls-cert", a->tls_cert, "PEM certificate (with --tls-key: TLS only)");
  cmd->add_option("--tls-key", a->tls_key, "PEM private key");
  cmd->add_option("--state-dir", a->state_dir, "session snapshots and VLM logs (resume after a restart)");
  cmd->add_option("--max-message-mb", a->max_message_mb, "largest message accepted or sent (MiB)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--frame-wait", a->frame_wait_s, "seconds NextCommand waits for the frames it names")
      ->capture_default_str()
      ->check(CLI::Range(0.0, service::ServerOptions::kMaxFrameWaitS));
  cmd->add_option("--grace", a->grace_s, "seconds running unary calls get to finish at shutdown")
      ->capture_default_str()
      ->check(CLI::Range(0.0, service::PlanningServer::kMaxGraceS));
  // Crash safety (docs/usage.md: the frame log and snapshots).
  cmd->add_option("--wal-sync", a->wal_sync, "when the frame log reaches the disk: always, batch, interval, none")
      ->capture_default_str()
      ->check(CLI::IsMember({"always", "batch", "interval", "none"}));
  cmd->add_option("--wal-sync-ms", a->wal_sync_ms, "interval of --wal-sync interval (ms)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 600000.0));
  cmd->add_option("--snapshot-every", a->snapshot_interval_s, "seconds between a session's snapshots (log truncated)")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 86400.0));
  cmd->add_option("--wal-max-mb", a->wal_max_mb, "snapshot early once a session's log segment passes this (MiB)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1e6));
  // Limits (docs/usage.md: what one request or client may cost).
  service::ServiceLimits& l = a->limits;
  cmd->add_option("--max-sessions", l.max_sessions, "open sessions")->capture_default_str()->check(CLI::Range(1, 100000));
  cmd->add_option("--max-session-area-m2", l.max_session_area_m2, "footprint of a session's exploration bounds")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-session-height-m", l.max_session_height_m, "height of a session's exploration bounds")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-coordinate-m", l.max_coordinate_m, "|world coordinate| in any request")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1e6));
  cmd->add_option("--max-streams-per-token", l.max_streams_per_token, "StreamFrames + WatchTour calls open per token")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  cmd->add_option("--max-image-pixels", l.max_image_pixels, "decoded pixels of one image or mask")
      ->capture_default_str()
      ->check(CLI::Range(uint64_t{1}, uint64_t{16384} * 16384));
  cmd->add_option("--max-frame-points", l.max_frame_points, "points in one frame")
      ->capture_default_str()
      ->check(CLI::Range(uint64_t{1}, uint64_t{1} << 40));
  cmd->add_option("--max-ray-steps", l.max_ray_steps, "CastRays: rays x ceil(range / resolution) per call")
      ->capture_default_str();
  cmd->add_option("--max-posture-work", l.max_posture_work,
                  "EvaluatePostureGrid: candidates x postures x ceil(range / resolution) per call")
      ->capture_default_str();
  cmd->add_option("--max-posture-box-voxels", l.max_posture_box_voxels,
                  "EvaluatePostureGrid: voxels of a candidate's box within the sensor's reach")
      ->capture_default_str()
      ->check(CLI::Range(uint64_t{1}, uint64_t{1} << 31));
  cmd->add_option("--max-tsp-nodes", l.max_tsp_nodes, "SolveTsp: nodes (the solver takes at most 10000)")
      ->capture_default_str()
      ->check(CLI::Range(1u, static_cast<unsigned>(planning::kMaxCostMatrixNodes)));
  cmd->add_option("--max-tsp-iterations", l.max_tsp_iterations, "SolveTsp: perturbation rounds a request may ask for")
      ->capture_default_str()
      ->check(CLI::Range(int64_t{1}, int64_t{1} << 40));
  cmd->add_option("--max-tsp-ms", l.max_tsp_time_ms, "SolveTsp: wall-clock time of one search (ms)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 3.6e6));
  return [a] { return runServe(*a); };
}

}  // namespace pose::cli
