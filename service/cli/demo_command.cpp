// `pose room-demo`: the engine demo — simulate LiDAR scans along the built-in room's loop,
// insert them into the occupancy map, print map statistics and throughput, write PLY.
// `pose demo`: the main job — starts `pose serve` on a loopback port, runs the simulated robot
// through it (pose robot) on factory_a with method pose and the offline geometric verdict provider,
// stops the server with SIGTERM, and writes the run's report (run_report.py).
#include <chrono>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <string>

#include <unistd.h>


#include "cli/commands.hpp"
#include "pose/client/server_process.hpp"
#include "pose/core/error.hpp"
#include "pose/map/map_export.hpp"
#include "pose/map/map_snapshot.hpp"
#include "pose/map/occupancy_map.hpp"
#include "pose/raycast/scan_inserter.hpp"
#include "pose/sensors/lidar_model.hpp"
#include "pose/sim/demo_world.hpp"
#include "pose/sim/scene_spec.hpp"

namespace pose::cli {
namespace {

struct DemoArgs {
  std::string out_dir = "out/room_demo";
  int poses = 24;
  double resolution_m = 0.1;
  double max_range_m = 8.0;
  double noise_m = 0.0;
  uint64_t seed = 1;
};

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

int runDemo(const DemoArgs& args) {
  namespace fs = std::filesystem;
  fs::create_directories(args.out_dir);
  sim::DemoWorld world = sim::makeDemoWorld(args.poses);
  sensors::LidarOptions lidar_options;
  lidar_options.range_noise_std_m = args.noise_m;
  const sensors::LidarModel lidar(lidar_options);
  map::OccupancyMapOptions map_options;
  map_options.resolution_m = args.resolution_m;
  map::OccupancyMap map(map_options);
  raycast::ScanInserter inserter({.max_range_m = args.max_range_m, .parallel = true});

  std::printf("pose demo: built-in room 12 x 8 x 3 m, LiDAR %d x %d, %.2f m voxels, %.1f m range\n",
              lidar_options.channels, lidar_options.columns, args.resolution_m, args.max_range_m);
  const bool tty = isatty(fileno(stdout)) != 0;
  double sim_s = 0.0, insert_s = 0.0;
  size_t points = 0;
  for (size_t i = 0; i < world.trajectory.size(); ++i) {
    auto t0 = std::chrono::steady_clock::now();
    const sensors::LidarScan scan = lidar.simulate(world.scene, world.trajectory[i], args.seed, i);
    sim_s += secondsSince(t0);
    t0 = std::chrono::steady_clock::now();
    const raycast::ScanInsertStats stats = inserter.insert(scan.origin_W, scan.points_W, &map);
    insert_s += secondsSince(t0);
    points += scan.points_W.size();
    // One updating line on a terminal; every fourth scan on its own line in a log.
    const bool last = i + 1 == world.trajectory.size();
    if (tty || last || i % 4 == 0) {
      std::printf("%s  scan %2zu/%zu: %zu returns, %zu free + %zu occupied voxel updates%s",
                  tty ? "\r" : "", i + 1, world.trajectory.size(), scan.points_W.size(),
                  stats.voxels_free, stats.voxels_occupied, tty ? "   " : "\n");
      std::fflush(stdout);
    }
  }
  if (tty) std::printf("\n");

  const map::StateCounts all = map.countAll();
  const map::StateCounts room = map.countInBox(world.room_W);
  const double room_known = 100.0 * static_cast<double>(room.known()) / static_cast<double>(room.total());
  std::printf("map: %zu blocks, %zu voxels allocated, %.1f MiB\n", map.numBlocks(),
              map.numAllocatedVoxels(), static_cast<double>(map.memoryUsageBytes()) / (1024.0 * 1024.0));
  std::printf("     %zu free, %zu occupied; room interior %.1f %% known\n", all.free,
              all.occupied, room_known);
  std::printf("throughput: LiDAR simulation %.2f M rays/s, insertion %.2f M points/s "
              "(%zu points in %.3f s, all threads)\n",
              static_cast<double>(world.trajectory.size() * lidar.numRays()) / sim_s / 1e6,
              static_cast<double>(points) / insert_s / 1e6, points, insert_s);

  const fs::path ply = fs::path(args.out_dir) / "occupied_voxels.ply";
  const size_t n = map::writeVoxelsPly(map, map::VoxelState::kOccupied, ply);
  const fs::path snapshot = fs::path(args.out_dir) / "map.posemap";
  map::saveSnapshot(map, snapshot);
  std::printf("wrote %s (%zu voxels) and %s\n", ply.c_str(), n, snapshot.c_str());
  return 0;
}

int runServedDemo(SimArgs a) {
  namespace fs = std::filesystem;
  const fs::path out = a.out_dir;
  for (const char* stale : {"frames", "server", "vlm"}) fs::remove_all(out / stale);
  client::ServerProcess server("/proc/self/exe", out / "server", out / "server" / "state");
  a.server = "127.0.0.1:" + std::to_string(server.port());
  if (a.mcap_path.empty()) a.mcap_path = (out / "mission.mcap").string();  // the robot's recording
  std::printf("pose demo: planning server `pose serve` on %s (log: %s)\n", a.server.c_str(), server.log().c_str());
  std::fflush(stdout);
  const int rc = runSimWith(a);
  const int server_rc = server.stop();
  std::printf("pose demo: server stopped with SIGTERM (exit %d)\n", server_rc);
  std::fflush(stdout);  // before the report script writes to the same stdout
  if (rc != 0 || server_rc != 0) return rc != 0 ? rc : server_rc;
  const std::string src = POSE_SOURCE_DIR;
  const std::string cmd = "/usr/bin/python3 '" + src + "/bench/scripts/run_report.py' '" + out.string() + "' '" + src +
                          "/bench/paper/paper_results.json'";
  if (std::system(cmd.c_str()) != 0) {
    std::printf("pose demo: report not drawn (needs /usr/bin/python3 with python3-matplotlib); outputs are in %s\n",
                out.c_str());
  }
  return 0;
}

}  // namespace

CommandRunner addDemoCommand(CLI::App& app) {
  auto args = std::make_shared<SimArgs>();
  args->scene = "factory_a";
  args->method = "pose";
  args->vlm_provider = "geometric";
  args->out_dir = "out/demo";
  CLI::App* cmd = app.add_subcommand(
      "demo", "Main demo: pose serve on loopback, the simulated robot's pose mission in factory_a through it");
  addSimOptions(cmd, args.get());
  return [args] { return runServedDemo(*args); };
}

CommandRunner addRoomDemoCommand(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  CLI::App* cmd = app.add_subcommand("room-demo", "Engine demo: scan the built-in room, build the map");
  cmd->add_option("--out", args->out_dir, "output folder")->capture_default_str();
  cmd->add_option("--poses", args->poses, "scan poses on the loop")->capture_default_str()
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--resolution", args->resolution_m, "voxel size (m)")->capture_default_str();
  cmd->add_option("--max-range", args->max_range_m, "insertion range (m)")->capture_default_str();
  cmd->add_option("--noise", args->noise_m, "LiDAR range noise sigma (m)")->capture_default_str();
  cmd->add_option("--seed", args->seed, "noise seed")->capture_default_str();
  return [args] { return runDemo(*args); };
}

}  // namespace pose::cli
