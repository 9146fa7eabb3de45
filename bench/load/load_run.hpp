#pragma once
/// The planning server under a sustained load (issue #21 item 5): N robots stream OS-1-64
/// frames at a fixed rate (a panorama and its instance mask every few frames) into their
/// own sessions while one query client calls CastRays and EvaluatePostureGrid on the first
/// robot's map at fixed rates. What `build/bin/pose_load` runs and its test drives briefly.
///
/// Each robot replays the demo world's loop (bench scans: 64 x 1024 returns per frame,
/// rendered once and shared); the map therefore stops growing after the first laps, which
/// is what makes a flat RSS after warm-up the test of a leak-free server.
#include <sys/types.h>

#include <string>
#include <vector>

#include "pose/client/robot_client.hpp"

namespace pose::load {

struct LoadOptions {
  int robots = 4;
  double frame_rate_hz = 10.0;
  int image_every = 10;  ///< a panorama + mask on every k-th frame (10 at 10 Hz: 1 Hz); 0: none
  double duration_s = 600.0;
  double warmup_s = 60.0;  ///< RSS growth is measured from here to the end
  double ack_every_s =
      10.0;  ///< each robot ends its stream this often: the server's summary acknowledges it
  double cast_rays_hz = 5.0;    ///< query client: CastRays calls per second (0: none)
  int cast_rays = 10000;        ///< rays per call, 8 m each
  double posture_hz = 1.0;      ///< query client: EvaluatePostureGrid calls per second (0: none)
  int posture_candidates = 10;  ///< queries per EvaluatePostureGrid call
  double sample_every_s = 1.0;  ///< server CPU / RSS sampling period
  int loop_poses = 60;          ///< distinct frames on the loop each robot replays
};

/// One robot's stream.
struct RobotTally {
  std::string session_id;
  uint64_t sent = 0;
  uint64_t accepted = 0;  ///< summed over the stream summaries
  uint64_t rejected = 0;
  uint64_t late = 0;                ///< frames sent more than one period after their slot
  double max_lag_s = 0.0;           ///< worst lag of a send behind its slot
  std::vector<std::string> errors;  ///< broken streams, rejections (first few)
};

/// One query kind's latencies (client-side wall time of the unary call).
struct QueryTally {
  std::string rpc;
  uint64_t calls = 0;
  uint64_t failed = 0;
  double p50_ms = 0, p95_ms = 0, p99_ms = 0, max_ms = 0;
  std::vector<std::string> errors;  ///< first few
};

struct ProcessSample {
  double t_s = 0;
  double server_cpu_pct = 0;  ///< over the last period; 100 = one core
  double server_rss_mb = 0;
  double client_cpu_pct = 0;  ///< this process (robots + query client), for the reader's budget
  uint64_t frames_sent = 0;   ///< all robots, so far
};

struct LoadReport {
  LoadOptions options;
  double wall_s = 0;
  std::vector<RobotTally> robots;
  std::vector<QueryTally> queries;
  std::vector<ProcessSample> samples;  ///< empty when no server pid was given
  double rss_at_warmup_mb = 0, rss_end_mb = 0, rss_max_mb = 0;
  double rss_growth_pct = 0;        ///< (end - at warm-up) / at warm-up
  double rss_slope_mb_per_min = 0;  ///< least-squares over the samples after warm-up
  double server_cpu_mean_pct = 0;   ///< after warm-up
  double client_cpu_mean_pct = 0;
  /// Every frame sent was accepted, none rejected, no stream broke, no query failed.
  bool lossless() const;
};

/// Runs the load against the server at `target` (its pid, when > 0, is sampled from /proc).
/// Opens one session per robot (robot names "load-<i>") and closes them at the end without
/// snapshots. Throws when a session cannot be opened; everything later is tallied.
LoadReport runLoad(const LoadOptions& options, const client::ClientOptions& target,
                   pid_t server_pid);

/// The report as JSON (report.json) and the samples as CSV (samples.csv), and a summary for
/// the terminal.
std::string reportJson(const LoadReport& report);
std::string samplesCsv(const LoadReport& report);
std::string reportTable(const LoadReport& report);

/// The q-quantile (0..1) of `values` by nearest rank; 0 for none.
double quantile(std::vector<double> values, double q);

}  // namespace pose::load
