// `pose sim`: run a mission in a built-in or file scene and write its outputs.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <memory>
#include <string>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "cli/commands.hpp"
#include "pose/client/sim_robot.hpp"
#include "pose/core/error.hpp"
#include "pose/map/map_export.hpp"
#include "pose/methods/methods.hpp"
#include "pose/sim/mission_output.hpp"

namespace pose::cli {
namespace {

client::ClientOptions clientOptions(const SimArgs& a) {
  client::ClientOptions c;
  c.target = a.server;
  c.token = tokenOrEnvironment(a.token);
  c.tls_root_cert_path = a.tls_ca;
  return c;
}

void connect(client::RobotClient& rpc, const std::string& server) {
  if (!rpc.waitForConnected(15.0)) {
    throw IoError("cannot reach the planning server at " + server + " within 15 s (is `pose serve` running?)");
  }
}

/// pose robot --replay DIR: stream a recorded folder to the server, export its map.
int runReplay(const SimArgs& a) {
  client::RobotClient rpc(clientOptions(a));
  connect(rpc, a.server);
  const client::ReplayResult r = client::replayRecording(rpc, a.replay_dir, a.robot_name);
  std::printf("pose robot: replayed %zu frames of %s into session %s: %llu accepted, %llu rejected, %.2f M points\n",
              r.frames_read, a.replay_dir.c_str(), r.session.session_id().c_str(),
              static_cast<unsigned long long>(r.summary.frames_accepted()),
              static_cast<unsigned long long>(r.summary.frames_rejected()),
              static_cast<double>(r.summary.points_inserted()) / 1e6);
  for (const std::string& why : r.summary.rejections()) std::printf("  rejected %s\n", why.c_str());
  const v1::MapExport m = rpc.exportMap(false, true, true);
  std::filesystem::create_directories(a.out_dir);
  const std::filesystem::path ply = std::filesystem::path(a.out_dir) / "server_occupied_voxels.ply";
  std::ofstream(ply, std::ios::binary) << m.occupied_ply();
  std::printf("server map: %llu occupied, %llu free voxels; wrote %s\n",
              static_cast<unsigned long long>(m.occupied_voxels()), static_cast<unsigned long long>(m.free_voxels()),
              ply.c_str());
  rpc.close(a.save_snapshot);
  return 0;
}

int runSim(const SimArgs& a) {
  if (!a.replay_dir.empty()) return runReplay(a);
  sim::SceneSpec spec = std::filesystem::exists(a.scene) ? sim::loadSceneFile(a.scene) : sim::loadBuiltinScene(a.scene);
  std::unique_ptr<sim::TourSource> source;
  if (a.method == "scripted") {
    if (a.tour.empty()) throw InvalidArgument("pose sim: --method scripted needs --tour FILE");
    source = std::make_unique<sim::ScriptedTour>(sim::loadTourFile(a.tour));
  } else if (!a.tour.empty()) {
    throw InvalidArgument("pose sim: --tour is only for --method scripted (got --method " + a.method + ")");
  }
  const sim::SpotParams spot = sim::SpotParams::forProfile(spec.profile);
  sim::MissionOptions options;
  options.seed = a.seed;
  options.time_limit_s = a.time_limit_s;
  options.scan_rate_hz = a.scan_rate_hz;
  options.ray_range_m = spec.profile == "real" ? 3.5 : 8.0;  // ρ_max (DESIGN.md §4)
  options.lidar.channels = a.channels;
  options.lidar.columns = a.columns;
  options.lidar.range_noise_std_m = a.noise_m;
  options.start_jitter_m = a.start_jitter_m;
  options.fusion.detection_range_m = spec.profile == "real" ? 3.5 : 6.0;  // d_max (DESIGN.md §4)
  options.semantic_mapping = !a.no_semantic;
  options.camera_period_s = a.camera_period_s;

  std::printf("pose sim: scene %s (%.1f x %.1f m, %zu objects), method %s, seed %llu\n", spec.name.c_str(),
              spec.size_m.x(), spec.size_m.y(), spec.objects.size(), a.method.c_str(),
              static_cast<unsigned long long>(a.seed));
  const sim::SimWorld world = sim::buildWorld(std::move(spec));
  // Through a planning server: the planner runs there, fed by this robot's frames.
  std::unique_ptr<client::RobotClient> rpc;
  client::RemoteTour* remote = nullptr;
  std::unique_ptr<client::FrameRecorder> recorder;
  if (!a.server.empty()) {
    if (a.method == "scripted") throw InvalidArgument("pose robot: the server runs planner methods, not scripted tours");
    rpc = std::make_unique<client::RobotClient>(clientOptions(a));
    connect(*rpc, a.server);
    const v1::OpenSessionRequest open =
        client::openRequestFor(world, a.robot_name, a.method, a.seed, options, a.vlm_provider);
    const v1::Session session = rpc->open(open);
    std::printf("planning server %s: session %s (robot %s, method %s)\n", a.server.c_str(),
                session.session_id().c_str(), session.robot_name().c_str(), session.method().c_str());
    auto tour = std::make_unique<client::RemoteTour>(*rpc, a.method, spot, world.class_names);
    remote = tour.get();
    if (!a.record_dir.empty()) recorder = std::make_unique<client::FrameRecorder>(a.record_dir, open);
    source = std::move(tour);
  }
  if (!source) {  // throws for unknown names
    methods::RunSettings run;
    run.provider = vlm::ProviderConfig::fromEnvironment(vlm::ProviderConfig{});
    if (!a.vlm_provider.empty()) run.provider.kind = a.vlm_provider;
    if (!a.vlm_url.empty()) run.provider.http.base_url = a.vlm_url;
    if (!a.vlm_cache.empty()) run.provider.cache_path = a.vlm_cache;
    run.out_dir = a.out_dir;
    source = methods::makePlannerTour(a.method, world, spot, a.seed, run, /*use_environment=*/false);
  }
  sim::GroundTruthOptions gt_options;
  gt_options.ray_range_m = options.ray_range_m;
  gt_options.sweep_spacing_m = world.spec.profile == "real" ? 1.0 : 2.0;
  // Object-model C_o counts returns within d_max of the camera: at most d_max plus the
  // camera's offset from the LiDAR (DESIGN.md §6).
  gt_options.range_noise_std_m = options.lidar.range_noise_std_m;
  gt_options.observe_range_m =
      options.semantic_mapping
          ? std::min(options.ray_range_m,
                     options.fusion.detection_range_m + (spot.camera_offset_B - spot.lidar_offset_B).norm())
          : options.ray_range_m;
  const sim::GroundTruth truth = sim::buildGroundTruth(world, spot, gt_options);
  std::printf("ground truth: %zu targets, %zu surface voxels (S_o*), %zu observable from %zu reachable positions "
              "(C_o max %.3f); scene volume V = %zu voxels from %zu sweep poses\n",
              truth.targets.size(), truth.targetVoxels(), truth.observableVoxels(), truth.stats.oracle_positions,
              truth.coMax(), truth.scene_volume_voxels, truth.sweep_poses);

  const bool tty = isatty(fileno(stdout)) != 0;
  double last_print = -1e9;
  auto progress = [&](const sim::TimeSample& s, double wall_s) {
    if (!tty && s.t_s - last_print < 60.0) return;
    last_print = s.t_s;
    std::printf("%s  t %6.0f s  C_o %5.1f %%  C_s %5.1f %%  dist %6.1f m  postures %3d  %5.0fx real time%s",
                tty ? "\r" : "", s.t_s, 100 * s.c_o, 100 * s.c_s, s.dist_m, s.n_post,
                wall_s > 0 ? s.t_s / wall_s : 0.0, tty ? "" : "\n");
    std::fflush(stdout);
  };
  // Camera frames of the posture observations, for viewing.
  const std::filesystem::path frames = std::filesystem::path(a.out_dir) / "frames";
  std::filesystem::create_directories(frames);
  auto observation = [&](const sensors::CameraFrame& f, int k) {
    char name[64];
    std::snprintf(name, sizeof(name), "obs_%03d", k);
    cv::imwrite((frames / (std::string(name) + "_rgb.png")).string(), f.rgb);
    cv::imwrite((frames / (std::string(name) + "_instance.png")).string(), sensors::colorizeInstances(f.instance));
  };
  sim::MissionHooks hooks{.progress = progress, .on_observation = observation};
  if (remote != nullptr) hooks.on_frame = remote->frameHook(recorder.get());
  const sim::MissionResult r = sim::runMission(world, truth, spot, *source, options, hooks);
  if (tty) std::printf("\n");
  if (rpc) {
    const v1::StreamSummary summary = rpc->finishStream();
    const v1::MapExport m = rpc->exportMap(false, !a.no_clouds, false);
    std::printf("planning server: %llu frames mapped (%llu rejected), %llu occupied voxels in its map "
                "(this robot's evaluator: %zu); %.1f s waiting on NextCommand, %.1f s encoding and sending frames\n",
                static_cast<unsigned long long>(summary.frames_accepted()),
                static_cast<unsigned long long>(summary.frames_rejected()),
                static_cast<unsigned long long>(m.occupied_voxels()), r.map->countAll().occupied,
                remote->commandWallS(), remote->streamWallS());
    for (const std::string& why : summary.rejections()) std::printf("  rejected %s\n", why.c_str());
    if (!a.no_clouds) {
      std::filesystem::create_directories(a.out_dir);
      std::ofstream(std::filesystem::path(a.out_dir) / "server_occupied_voxels.ply", std::ios::binary)
          << m.occupied_ply();
    }
    rpc->close(a.save_snapshot);
    if (recorder) std::printf("recorded %zu frames in %s\n", recorder->frames(), a.record_dir.c_str());
  }
  sim::writeMissionOutputs(r, world, truth, a.out_dir, !a.no_clouds);
  if (!r.planner_cycle_ms.empty()) {
    const sim::CycleTimeStats c = sim::cycleTimeStats(r.planner_cycle_ms);
    std::printf("planner: %zu cycles, mean %.1f ms, p95 %.1f ms, max %.1f ms; %zu drives cut short by collisions\n",
                c.cycles, c.mean_ms, c.p95_ms, c.max_ms, r.collisions);
  }
  if (!r.events.empty()) {
    std::printf("last planner events (all in events.log):\n");
    for (size_t k = r.events.size() > 3 ? r.events.size() - 3 : 0; k < r.events.size(); ++k) {
      std::printf("  %7.1f s  %s\n", r.events[k].first, r.events[k].second.c_str());
    }
  }
  if (r.vlm) {
    const std::string calls = rpc ? "saved by the server under its --state-dir" : "in " + a.out_dir + "/vlm";
    std::printf("vlm: %s; %zu sessions, %zu consults, %zu heartbeats, %zu arrival calls, %zu failed; %.1f k tokens%s "
                "by t_eff (calls %s)\n",
                r.vlm->provider.c_str(), r.vlm->sessions, r.vlm->consults, r.vlm->heartbeats, r.vlm->arrivals,
                r.vlm->failures, r.tokens_k, r.vlm->tokens_estimated ? " (estimated)" : "", calls.c_str());
  }
  std::printf("end: %s at %.0f s; t_eff %.0f s, C_o %.1f %%, C_s %.1f %%, AUC_o %.3f, %.0f m, %d postures\n",
              r.end_reason.c_str(), r.t_end_s, r.t_eff_s, 100 * r.c_o, 100 * r.c_s, r.auc_o_own, r.l_eff_m,
              r.n_post);
  if (r.objects) {
    std::printf("objects: %zu detected (%zu frames; %zu LiDAR points on objects, %zu rejected at mask edges)\n",
                r.objects->objects().size(), r.frames, r.fusion.accepted, r.fusion.edge_rejected);
    size_t fragments = 0;
    for (const auto& obj : r.objects->objects()) {
      if (obj->voxelCount() < 20) {  // a few mis-labelled points at a mask border
        ++fragments;
        continue;
      }
      const Vector3d c = obj->centroid();
      const Vector3d size = obj->box().sizes();
      int seen = 0;
      for (const auto& sec : obj->sectors()) seen += sec.seen;
      std::printf("  #%-3u %-12s centroid (%5.1f, %5.1f, %4.1f) m  box %.1f x %.1f x %.1f m  %5zu voxels  %d/8 sectors\n",
                  obj->id(), world.class_names[obj->classId()].c_str(), c.x(), c.y(), c.z(), size.x(), size.y(),
                  size.z(), obj->voxelCount(), seen);
    }
    if (fragments > 0) std::printf("  (+%zu fragments of fewer than 20 voxels, in objects.json)\n", fragments);
  }
  std::printf("target coverage (share of S_o* %s):\n",
              r.objects ? "reconstructed by the object models" : "seen occupied in the map");
  for (size_t i = 0; i < truth.targets.size(); ++i) {
    std::printf("  %-16s %5.1f %%\n", truth.targets[i].name.c_str(), 100.0 * r.target_coverage[i]);
  }
  std::printf("compute: %.1f s wall for %.0f s simulated (%.0fx real time); %zu scans, %.2f M points\n", r.wall_s,
              r.t_end_s, r.t_end_s / r.wall_s, r.scans, static_cast<double>(r.points) / 1e6);
  // What writeMissionOutputs wrote: the clouds only without --no-clouds, objects only with
  // semantic mapping, events.log only for a source that logs.
  std::string files = "metrics.json, timeseries.csv, topdown.png, trajectory.json";
  if (!r.events.empty()) files += ", events.log";
  if (r.objects) files += a.no_clouds ? ", objects.json" : ", objects.{json,ply,pcd}";
  if (!a.no_clouds) files += ", occupied_voxels.ply";
  if (rpc && !a.no_clouds) files += ", server_occupied_voxels.ply";
  std::printf("wrote %s/{%s, frames/}%s\n", a.out_dir.c_str(), files.c_str(),
              a.no_clouds ? " (no point clouds: --no-clouds)" : "");
  return 0;
}

}  // namespace

void addSimOptions(CLI::App* cmd, SimArgs* a) {
  cmd->add_option("--scene", a->scene, "built-in scene name or scene file")->capture_default_str();
  cmd->add_option("--method", a->method,
                  "tour source: sedem, sedem-5dof, vlm-at-arrival, pose, pose-wo-vp, pose-wo-ps, pose-wo-aa, or "
                  "scripted (with --tour)")
      ->capture_default_str();
  cmd->add_option("--tour", a->tour, "tour file for --method scripted");
  cmd->add_option("--seed", a->seed, "random seed")->capture_default_str();
  cmd->add_option("--out", a->out_dir, "output folder")->capture_default_str();
  cmd->add_option("--time-limit", a->time_limit_s, "mission time limit (s)")->capture_default_str();
  cmd->add_option("--scan-rate", a->scan_rate_hz, "LiDAR scans per second")->capture_default_str();
  cmd->add_option("--channels", a->channels, "LiDAR channels")->capture_default_str();
  cmd->add_option("--columns", a->columns, "LiDAR columns")->capture_default_str();
  cmd->add_option("--noise", a->noise_m, "LiDAR range noise sigma (m)")->capture_default_str();
  cmd->add_option("--start-jitter", a->start_jitter_m, "seeded start offset up to this distance (m), random yaw")
      ->capture_default_str();
  cmd->add_option("--camera-period", a->camera_period_s, "seconds between camera frames while moving")
      ->capture_default_str();
  cmd->add_flag("--no-semantic", a->no_semantic, "no camera-LiDAR fusion: C_o from the occupancy map");
  cmd->add_flag("--no-clouds", a->no_clouds, "do not write occupied_voxels.ply and objects.{ply,pcd}");
  cmd->add_option("--vlm", a->vlm_provider,
                  "VLM provider for pose, pose-wo-ps, pose-wo-aa, vlm-at-arrival: offline (default, rules, not a "
                  "model) | openai | record | replay (or POSE_VLM_PROVIDER)");
  cmd->add_option("--vlm-url", a->vlm_url, "OpenAI-compatible base URL, e.g. http://127.0.0.1:8080/v1 (or POSE_VLM_BASE_URL)");
  cmd->add_option("--vlm-cache", a->vlm_cache, "record/replay JSONL cache (or POSE_VLM_CACHE)");
}

void addRobotOptions(CLI::App* cmd, SimArgs* a) {
  cmd->add_option("--server", a->server, "planning server host:port (pose serve)")->required();
  cmd->add_option("--token", a->token, "bearer token the server requires (or POSE_TOKEN)");
  cmd->add_option("--tls-ca", a->tls_ca, "PEM certificate to trust: connect with TLS");
  cmd->add_option("--robot-name", a->robot_name, "this robot's name on the server")->capture_default_str();
  cmd->add_option("--record", a->record_dir, "also write every frame sent to this folder");
  cmd->add_option("--replay", a->replay_dir, "stream a recorded folder instead of running a mission");
  cmd->add_flag("--save-snapshot", a->save_snapshot, "ask the server to keep this robot's map when done");
}

CommandRunner addRobotCommand(CLI::App& app) {
  auto args = std::make_shared<SimArgs>();
  args->method = "pose";
  args->out_dir = "out/robot";
  CLI::App* cmd = app.add_subcommand("robot", "Simulated robot: run a mission through a planning server");
  addSimOptions(cmd, args.get());
  addRobotOptions(cmd, args.get());
  return [args] { return runSim(*args); };
}

CommandRunner addSimCommand(CLI::App& app) {
  auto args = std::make_shared<SimArgs>();
  CLI::App* cmd = app.add_subcommand("sim", "Run a mission in a simulated scene");
  addSimOptions(cmd, args.get());
  return [args] { return runSim(*args); };
}

int runSimWith(const SimArgs& args) { return runSim(args); }

}  // namespace pose::cli
