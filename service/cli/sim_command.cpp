// `pose sim`: run a mission in a built-in or file scene and write its outputs.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "cli/commands.hpp"
#include "pose/client/sim_robot.hpp"
#include "pose/core/error.hpp"
#include "pose/core/file_io.hpp"
#include "pose/map/map_export.hpp"
#include "pose/methods/methods.hpp"
#include "pose/params/parameter_set.hpp"
#include "pose/record/mission_recorder.hpp"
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

/// The scene's parameter profile with --params and the flags over it.
methods::Profile missionProfile(const SimArgs& a, const sim::SceneSpec& spec, std::string* parameters_yaml) {
  params::ParameterSet set = params::ParameterSet::builtin(spec.profile);
  if (!a.params_file.empty()) {
    *parameters_yaml = readWholeFile(a.params_file, "pose sim: --params file", kMaxTextFileBytes);
    set.overrideFrom(*parameters_yaml, a.params_file);
  }
  const std::pair<const std::optional<double>*, const char*> numbers[] = {
      {&a.time_limit_s, "mission.time_limit_s"}, {&a.scan_rate_hz, "lidar.scan_rate_hz"},
      {&a.noise_m, "lidar.range_noise_std_m"},   {&a.start_jitter_m, "mission.start_jitter_m"},
      {&a.camera_period_s, "camera.period_s"}};
  for (const auto& [value, key] : numbers) {
    if (*value) set.setNumber(key, **value, "command line");
  }
  if (a.channels) set.setNumber("lidar.channels", *a.channels, "--channels");
  if (a.columns) set.setNumber("lidar.columns", *a.columns, "--columns");
  return methods::buildProfile(set);
}

/// Where the mission's commands come from: a scripted tour, the planner in this process,
/// or (pose robot) the planning server, fed by this robot's frames.
struct MissionSource {
  std::unique_ptr<robot::CommandSource> source;
  std::unique_ptr<client::RobotClient> rpc;
  client::RemoteTour* remote = nullptr;
  std::unique_ptr<client::FrameRecorder> recorder;
};

MissionSource remoteSource(const SimArgs& a, const sim::SimWorld& world, const methods::Profile& profile,
                           const sim::MissionOptions& options, const std::string& parameters_yaml) {
  if (a.method == "scripted") throw InvalidArgument("pose robot: the server runs planner methods, not scripted tours");
  MissionSource m;
  m.rpc = std::make_unique<client::RobotClient>(clientOptions(a));
  connect(*m.rpc, a.server);
  v1::OpenSessionRequest open =
      client::openRequestFor(world, profile, a.robot_name, a.method, a.seed, options, a.vlm_provider);
  open.set_parameters_yaml(parameters_yaml);
  open.set_record_mcap(a.server_record);
  const v1::Session session = m.rpc->open(open);
  std::printf("planning server %s: session %s (robot %s, method %s)\n", a.server.c_str(), session.session_id().c_str(),
              session.robot_name().c_str(), session.method().c_str());
  if (!session.recording_path().empty()) std::printf("  the server records it to %s\n", session.recording_path().c_str());
  auto tour = std::make_unique<client::RemoteTour>(*m.rpc, a.method, profile.spot, world.class_names);
  m.remote = tour.get();
  if (!a.record_dir.empty()) m.recorder = std::make_unique<client::FrameRecorder>(a.record_dir, open);
  m.source = std::move(tour);
  return m;
}

MissionSource missionSource(const SimArgs& a, const sim::SimWorld& world, const methods::Profile& profile,
                            const sim::MissionOptions& options, const std::string& parameters_yaml) {
  if (a.method == "scripted") {
    if (a.tour.empty()) throw InvalidArgument("pose sim: --method scripted needs --tour FILE");
    if (!a.server.empty()) return remoteSource(a, world, profile, options, parameters_yaml);  // refuses it
    return {std::make_unique<sim::ScriptedTour>(sim::loadTourFile(a.tour)), nullptr, nullptr, nullptr};
  }
  if (!a.tour.empty()) {
    throw InvalidArgument("pose sim: --tour is only for --method scripted (got --method " + a.method + ")");
  }
  if (!a.server.empty()) return remoteSource(a, world, profile, options, parameters_yaml);
  methods::RunSettings run;
  run.provider = vlm::ProviderConfig::fromEnvironment(vlm::ProviderConfig{});
  if (!a.vlm_provider.empty()) run.provider.kind = a.vlm_provider;
  if (!a.vlm_url.empty()) run.provider.http.base_url = a.vlm_url;
  if (!a.vlm_cache.empty()) run.provider.cache_path = a.vlm_cache;
  run.out_dir = a.out_dir;
  const methods::MissionBrief brief = methods::MissionBrief::fromWorld(world, profile);
  return {methods::makePlannerTour(a.method, brief, profile.spot, a.seed, run, /*use_environment=*/false), nullptr,
          nullptr, nullptr};  // throws for unknown names
}

/// Progress lines (rewritten in place on a terminal, one a minute otherwise) and the camera
/// frames of the posture observations as PNGs.
sim::MissionHooks missionHooks(const SimArgs& a, MissionSource* m) {
  const bool tty = isatty(fileno(stdout)) != 0;
  auto last_print = std::make_shared<double>(-1e9);
  sim::MissionHooks hooks;
  hooks.progress = [tty, last_print](const sim::TimeSample& s, double wall_s) {
    if (!tty && s.t_s - *last_print < 60.0) return;
    *last_print = s.t_s;
    std::printf("%s  t %6.0f s  C_o %5.1f %%  C_s %5.1f %%  dist %6.1f m  postures %3d  %5.0fx real time%s",
                tty ? "\r" : "", s.t_s, 100 * s.c_o, 100 * s.c_s, s.dist_m, s.n_post,
                wall_s > 0 ? s.t_s / wall_s : 0.0, tty ? "" : "\n");
    std::fflush(stdout);
  };
  const std::filesystem::path frames = std::filesystem::path(a.out_dir) / "frames";
  std::filesystem::create_directories(frames);
  hooks.on_observation = [frames](const sensors::CameraFrame& f, int k) {
    char name[64];
    std::snprintf(name, sizeof(name), "obs_%03d", k);
    cv::imwrite((frames / (std::string(name) + "_rgb.png")).string(), f.rgb);
    cv::imwrite((frames / (std::string(name) + "_instance.png")).string(), sensors::colorizeInstances(f.instance));
  };
  if (m->remote != nullptr) hooks.on_frame = m->remote->frameHook(m->recorder.get());
  return hooks;
}

void finishRecording(const SimArgs& a, const sim::MissionResult& r, record::MissionRecorder& mcap) {
  mcap.finish(r);
  const record::MissionRecordingStats& st = mcap.stats();
  std::printf("recorded %llu messages (%llu scans, %llu panoramas, %llu postures) in %s: %.1f MB, %.1f s to encode and write\n",
              static_cast<unsigned long long>(st.file.messages), static_cast<unsigned long long>(st.count("/lidar/points")),
              static_cast<unsigned long long>(st.count("/camera/panorama")),
              static_cast<unsigned long long>(st.count("/robot/posture")), a.mcap_path.c_str(),
              static_cast<double>(st.file.bytes) / 1e6, st.wall_s);
}

/// pose robot: what the server holds after the mission; closes the session.
void finishRemote(const SimArgs& a, const sim::MissionResult& r, MissionSource& m) {
  const v1::StreamSummary summary = m.rpc->finishStream();
  const v1::MapExport exported = m.rpc->exportMap(false, !a.no_clouds, false);
  std::printf("planning server: %llu frames mapped (%llu rejected), %llu occupied voxels in its map "
              "(this robot's evaluator: %zu); %.1f s waiting on NextCommand, %.1f s encoding and sending frames\n",
              static_cast<unsigned long long>(summary.frames_accepted()),
              static_cast<unsigned long long>(summary.frames_rejected()),
              static_cast<unsigned long long>(exported.occupied_voxels()), r.outputs.map->countAll().occupied,
              m.remote->commandWallS(), m.remote->streamWallS());
  for (const std::string& why : summary.rejections()) std::printf("  rejected %s\n", why.c_str());
  if (!a.no_clouds) {
    std::filesystem::create_directories(a.out_dir);
    std::ofstream(std::filesystem::path(a.out_dir) / "server_occupied_voxels.ply", std::ios::binary)
        << exported.occupied_ply();
  }
  m.rpc->close(a.save_snapshot);
  if (m.recorder) std::printf("recorded %zu frames in %s\n", m.recorder->frames(), a.record_dir.c_str());
}

void printPlanner(const sim::MissionResult& r, const SimArgs& a, bool remote) {
  if (!r.compute.planner_cycle_ms.empty()) {
    const sim::CycleTimeStats c = sim::cycleTimeStats(r.compute.planner_cycle_ms);
    std::printf("planner: %zu cycles, mean %.1f ms, p95 %.1f ms, max %.1f ms; %zu drives cut short by collisions\n",
                c.cycles, c.mean_ms, c.p95_ms, c.max_ms, r.metrics.collisions);
  }
  const auto& events = r.outputs.events;
  if (!events.empty()) {
    std::printf("last planner events (all in events.log):\n");
    for (size_t k = events.size() > 3 ? events.size() - 3 : 0; k < events.size(); ++k) {
      std::printf("  %7.1f s  %s\n", events[k].first, events[k].second.c_str());
    }
  }
  if (const std::optional<robot::VlmReport>& v = r.metrics.vlm) {
    const std::string calls = remote ? "saved by the server under its --state-dir" : "in " + a.out_dir + "/vlm";
    std::printf("vlm: %s; %zu sessions, %zu consults (%zu more skipped: inputs unchanged), %zu heartbeats, %zu arrival "
                "calls, %zu failed; %.1f k tokens%s by t_eff (calls %s)\n",
                v->provider.c_str(), v->sessions, v->consults, v->skipped_consults, v->heartbeats, v->arrivals, v->failures,
                r.metrics.tokens_k, v->tokens_estimated ? " (estimated)" : "", calls.c_str());
  }
}

void printObjects(const sim::MissionResult& r, const sim::SimWorld& world, const sim::GroundTruth& truth) {
  if (r.outputs.objects) {
    std::printf("objects: %zu detected (%zu frames; %zu LiDAR points on objects, %zu rejected at mask edges)\n",
                r.outputs.objects->objects().size(), r.metrics.frames, r.metrics.fusion.accepted,
                r.metrics.fusion.edge_rejected);
    size_t fragments = 0;
    for (const auto& obj : r.outputs.objects->objects()) {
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
              r.outputs.objects ? "reconstructed by the object models" : "seen occupied in the map");
  for (size_t i = 0; i < truth.targets.size(); ++i) {
    std::printf("  %-16s %5.1f %%\n", truth.targets[i].name.c_str(), 100.0 * r.metrics.target_coverage[i]);
  }
}

int runSim(const SimArgs& a) {
  if (!a.replay_dir.empty()) return runReplay(a);
  sim::SceneSpec spec = std::filesystem::exists(a.scene) ? sim::loadSceneFile(a.scene) : sim::loadBuiltinScene(a.scene);
  std::string parameters_yaml;
  const methods::Profile profile = missionProfile(a, spec, &parameters_yaml);
  sim::MissionOptions options = profile.mission;
  options.seed = a.seed;
  options.semantic_mapping = !a.no_semantic;
  options.run_to_completion = !a.stop_at_cutoff;
  options.validate();  // before the ground truth, which takes seconds to minutes
  std::printf("pose sim: scene %s (%.1f x %.1f m, %zu objects), method %s, seed %llu, profile %s\n", spec.name.c_str(),
              spec.size_m.x(), spec.size_m.y(), spec.objects.size(), a.method.c_str(),
              static_cast<unsigned long long>(a.seed), profile.name.c_str());
  const sim::SimWorld world = sim::buildWorld(std::move(spec));
  MissionSource m = missionSource(a, world, profile, options, parameters_yaml);
  sim::GroundTruthOptions gt_options = profile.ground_truth;
  if (!options.semantic_mapping) gt_options.observe_range_m = gt_options.ray_range_m;  // C_o from the map: ρ_max
  const sim::GroundTruth truth = sim::buildGroundTruth(world, profile.spot, gt_options);
  std::printf("ground truth: %zu targets, %zu surface voxels (S_o*), %zu observable from %zu reachable positions "
              "(C_o max %.3f); scene volume V = %zu voxels from %zu sweep poses\n",
              truth.targets.size(), truth.targetVoxels(), truth.observableVoxels(), truth.stats.oracle_positions,
              truth.coMax(), truth.scene_volume_voxels, truth.sweep_poses);
  sim::MissionHooks hooks = missionHooks(a, &m);
  std::unique_ptr<record::MissionRecorder> mcap;
  if (!a.mcap_path.empty()) {
    mcap = std::make_unique<record::MissionRecorder>(a.mcap_path, profile.spot, world.class_names);
    hooks = mcap->hooks(hooks);
  }
  const sim::MissionResult r = sim::runMission(world, truth, profile.spot, *m.source, options, hooks);
  if (isatty(fileno(stdout)) != 0) std::printf("\n");
  if (mcap) finishRecording(a, r, *mcap);
  if (m.rpc) finishRemote(a, r, m);
  sim::writeMissionOutputs(r, world, truth, a.out_dir, !a.no_clouds);
  printPlanner(r, a, m.rpc != nullptr);
  const sim::MissionMetrics& k = r.metrics;
  std::printf("end: %s at %.0f s; t_eff %.0f s, C_o %.1f %%, C_s %.1f %%, AUC_o %.3f, %.0f m, %d postures\n",
              k.end_reason.c_str(), k.t_end_s, k.t_eff_s, 100 * k.c_o, 100 * k.c_s, k.auc_o_own, k.l_eff_m, k.n_post);
  const sim::Completion& c = k.completion;
  std::printf("the paper's cutoff: t_eff %.0f s, %.0f m, %d postures, C_o %.1f %% (of the observable surface "
              "%.1f %%; C_o max %.1f %%), C_s %.1f %%\n",
              k.t_eff_s, k.l_eff_m, k.n_post, 100 * k.c_o, 100 * k.c_o_observable, 100 * truth.coMax(), 100 * k.c_s);
  std::printf("the planner's completion: %s (%s) at %.0f s, %.0f m, %d postures, C_o %.1f %% (of the observable "
              "surface %.1f %%), C_s %.1f %%\n",
              c.reached ? "reached" : "not reached", c.end_reason.c_str(), c.t_s, c.l_m, c.n_post, 100 * c.c_o,
              100 * c.c_o_observable, 100 * c.c_s);
  printObjects(r, world, truth);
  std::printf("compute: %.1f s wall for %.0f s simulated (%.0fx real time); %zu scans, %.2f M points\n",
              r.compute.wall_s, k.t_end_s, k.t_end_s / r.compute.wall_s, r.compute.scans,
              static_cast<double>(r.compute.points) / 1e6);
  std::printf("wrote %s/{metrics.json, timeseries.csv, topdown.png, trajectory.json, %sframes/}\n", a.out_dir.c_str(),
              a.no_clouds ? (r.outputs.objects ? "objects.json, " : "")
                          : (r.outputs.objects ? "occupied_voxels.ply, objects.{json,ply,pcd}, " : "occupied_voxels.ply, "));
  return 0;
}

}  // namespace

void addSimOptions(CLI::App* cmd, SimArgs* a) {
  cmd->add_option("--scene", a->scene, "built-in scene name or scene file")->capture_default_str();
  cmd->add_option("--method", a->method, "command source: " + methods::methodList() + ", or scripted (with --tour)")
      ->capture_default_str();
  cmd->add_option("--tour", a->tour, "tour file for --method scripted");
  cmd->add_option("--seed", a->seed, "random seed")->capture_default_str();
  cmd->add_option("--out", a->out_dir, "output folder")->capture_default_str();
  cmd->add_option("--params", a->params_file,
                  "YAML file of parameters over the scene's profile (keys as in engine/profiles/sim.yaml)");
  cmd->add_option("--time-limit", a->time_limit_s, "mission time limit (s) [profile: 1200]");
  cmd->add_option("--scan-rate", a->scan_rate_hz, "LiDAR scans per second [profile: 1]");
  cmd->add_option("--channels", a->channels, "LiDAR channels [profile: 32]");
  cmd->add_option("--columns", a->columns, "LiDAR columns [profile: 512]");
  cmd->add_option("--noise", a->noise_m, "LiDAR range noise sigma (m) [profile: 0.02]");
  cmd->add_option("--start-jitter", a->start_jitter_m,
                  "seeded start offset up to this distance (m), random yaw [profile: 0.5]");
  cmd->add_option("--camera-period", a->camera_period_s, "seconds between camera frames while moving [profile: 3]");
  cmd->add_flag("--no-semantic", a->no_semantic, "no camera-LiDAR fusion: C_o from the occupancy map");
  cmd->add_flag("--no-clouds", a->no_clouds, "do not write occupied_voxels.ply and objects.{ply,pcd}");
  cmd->add_flag("--stop-at-cutoff", a->stop_at_cutoff,
                "end the mission at the paper's termination rule (default: go on to the planner's own completion "
                "or the time limit; the paper's metrics are the same either way)");
  cmd->add_option("--vlm", a->vlm_provider,
                  "VLM provider for pose, pose-wo-ps, pose-wo-aa, vlm-at-arrival: geometric (default, set cover over "
                  "reach sets, not a model) | offline (rules, not a model) | openai | record | replay (or "
                  "POSE_VLM_PROVIDER)");
  cmd->add_option("--vlm-url", a->vlm_url, "OpenAI-compatible base URL, e.g. http://127.0.0.1:8080/v1 (or POSE_VLM_BASE_URL)");
  cmd->add_option("--vlm-cache", a->vlm_cache, "record/replay JSONL cache (or POSE_VLM_CACHE)");
  cmd->add_option("--mcap", a->mcap_path,
                  "also record the mission to this MCAP file (scans, panoramas, poses, objects, planner events; "
                  "opens in Foxglove)");
}

void addRobotOptions(CLI::App* cmd, SimArgs* a) {
  cmd->add_option("--server", a->server, "planning server host:port (pose serve)")->required();
  cmd->add_option("--token", a->token, "bearer token the server requires (or POSE_TOKEN)");
  cmd->add_option("--tls-ca", a->tls_ca, "PEM certificate to trust: connect with TLS");
  cmd->add_option("--robot-name", a->robot_name, "this robot's name on the server")->capture_default_str();
  cmd->add_option("--record", a->record_dir, "also write every frame sent to this folder");
  cmd->add_option("--replay", a->replay_dir, "stream a recorded folder instead of running a mission");
  cmd->add_flag("--save-snapshot", a->save_snapshot, "ask the server to keep this robot's map when done");
  cmd->add_flag("--server-record", a->server_record,
                "ask the server to record the session to <its --state-dir>/recordings/<session>.mcap");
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
