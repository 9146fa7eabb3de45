#pragma once
// Sub-commands of the `pose` executable. Each registers itself on the CLI11 app and returns
// the process exit code when run.
#include <CLI/CLI.hpp>

#include <cstdint>
#include <cstdlib>
#include <functional>
#include <optional>
#include <string>

namespace pose::cli {

/// A registered sub-command: call it after parsing when it was chosen.
using CommandRunner = std::function<int()>;

/// `pose demo`: the main job — autonomous sedem mission in factory_a → out/demo/.
CommandRunner addDemoCommand(CLI::App& app);
/// `pose room-demo`: engine demo in the built-in room (scans → map → statistics, PLY).
CommandRunner addRoomDemoCommand(CLI::App& app);

/// Options of a simulated mission (`pose sim`, and `pose demo` with its own defaults).
struct SimArgs {
  std::string scene = "factory_a";
  std::string method = "scripted";
  std::string tour;
  uint64_t seed = 1;
  std::string out_dir = "out/sim";
  /// A parameter file over the scene's profile (engine/profiles/<profile>.yaml).
  std::string params_file;
  // Flags over the profile's values (unset: the profile decides).
  std::optional<double> time_limit_s;     // mission.time_limit_s
  std::optional<double> scan_rate_hz;     // lidar.scan_rate_hz
  std::optional<int> channels;            // lidar.channels
  std::optional<int> columns;             // lidar.columns
  std::optional<double> noise_m;          // lidar.range_noise_std_m
  std::optional<double> start_jitter_m;   // mission.start_jitter_m
  std::optional<double> camera_period_s;  // camera.period_s
  bool no_semantic = false;
  bool no_clouds = false;     // skip the PLY/PCD clouds (the benchmark suite does)
  bool stop_at_cutoff = false;  // end at the paper's rule instead of the planner's completion
  // VLM provider (methods with VLM use); POSE_VLM_* in the environment fill what is unset.
  std::string vlm_provider;  // geometric | offline | openai | record | replay
  std::string vlm_url;
  std::string vlm_cache;
  // Through a planning server (`pose robot`): the planner runs there, fed by the stream.
  std::string server;        // host:port; empty: the planner runs in this process
  std::string token;
  std::string tls_ca;
  std::string robot_name = "spot";
  std::string record_dir;    // also record the frames sent (replay with pose robot --replay)
  std::string replay_dir;    // stream a recording instead of running a mission
  bool save_snapshot = false;
  std::string mcap_path;     // also record the mission to this MCAP file (pose/record)
  bool server_record = false;  // ask the planning server to record the session (OpenSession.record_mcap)
};
void addSimOptions(CLI::App* cmd, SimArgs* args);
int runSimWith(const SimArgs& args);

/// `pose sim`: mission in a simulated scene → metrics.json, CSV, PNG, PLY.
CommandRunner addSimCommand(CLI::App& app);
/// `pose robot`: the simulated robot drives its mission through a planning server (or
/// replays a recording to one).
CommandRunner addRobotCommand(CLI::App& app);
/// Adds --server, --token, --tls-ca, --robot-name, --record, --replay, --save-snapshot.
void addRobotOptions(CLI::App* cmd, SimArgs* args);

/// `pose serve`: the planning server.
CommandRunner addServeCommand(CLI::App& app);

/// The bearer token given on the command line, else POSE_TOKEN, else none.
inline std::string tokenOrEnvironment(const std::string& given) {
  if (!given.empty()) return given;
  const char* t = std::getenv("POSE_TOKEN");
  return t != nullptr ? t : "";
}

/// `pose bench --suite paper`: the paper's experiment → tables, figures, report.
CommandRunner addBenchCommand(CLI::App& app);

/// `pose tsp FILE`: TSPLIB instance → tour solver → length (or one JSON line).
CommandRunner addTspCommand(CLI::App& app);

}  // namespace pose::cli
