// pose_load: the planning server under N robots' sensor streams plus a query client, for a
// bounded time, on loopback (issue #21 item 5). By default it starts `pose serve` itself (the
// `pose` binary beside this one) so it can sample the server's CPU and RSS; --target points
// it at a running server instead (with --server-pid to sample that one).
//
//   build/bin/pose_load --robots 4 --duration 600 --out out/load
//
// Writes <out>/report.json and <out>/samples.csv and prints a summary. Exit status: 0, or 1
// with --check when a frame was lost or rejected or a query failed, 2 on bad arguments.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>

#include "load_run.hpp"
#include "pose/client/server_process.hpp"

namespace {

std::string besideThisBinary(const std::string& name) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? name : (self.parent_path() / name).string();
}

void writeFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw pose::IoError("cannot write " + path.string());
}

}  // namespace

int main(int argc, char** argv) {
  using namespace pose;
  load::LoadOptions o;
  std::string pose_binary = besideThisBinary("pose"), target, token, out_dir = "out/load";
  std::vector<std::string> serve_args;
  pid_t server_pid = 0;
  bool check = false;
  CLI::App app{
      "pose_load: robots streaming scans and images plus a query client against `pose serve`"};
  app.add_option("--robots", o.robots, "robots, one session and one stream each")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  app.add_option("--rate-hz", o.frame_rate_hz, "frames per second per robot")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 100.0));
  app.add_option("--image-every", o.image_every,
                 "a panorama + mask every k-th frame (0: scans only)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  app.add_option("--duration", o.duration_s, "seconds of load")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 86400.0));
  app.add_option("--warmup", o.warmup_s, "seconds before RSS growth is measured")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 86400.0));
  app.add_option("--ack-every", o.ack_every_s, "seconds between a robot's stream summaries")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 86400.0));
  app.add_option("--cast-rays-hz", o.cast_rays_hz,
                 "query client: CastRays calls per second (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--cast-rays", o.cast_rays, "rays per CastRays call (8 m)")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000000));
  app.add_option("--posture-hz", o.posture_hz,
                 "query client: EvaluatePostureGrid calls per second (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--posture-candidates", o.posture_candidates,
                 "queries per EvaluatePostureGrid call")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  app.add_option("--sample-every", o.sample_every_s, "seconds between CPU / RSS samples")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 3600.0));
  app.add_option("--loop-poses", o.loop_poses, "distinct frames on the loop the robots replay")
      ->capture_default_str()
      ->check(CLI::Range(2, 10000));
  app.add_option("--pose", pose_binary, "the `pose` binary to start as the server")
      ->capture_default_str();
  app.add_option("--serve-arg", serve_args, "an extra argument for `pose serve` (repeatable)")
      ->allow_extra_args(false);
  app.add_option("--target", target, "host:port of a running server (then nothing is started)");
  app.add_option("--server-pid", server_pid,
                 "with --target: the server's pid, to sample its CPU and RSS");
  app.add_option("--token", token, "bearer token for the server");
  app.add_option("--out", out_dir,
                 "folder for report.json, samples.csv (and the started server's log)")
      ->capture_default_str();
  app.add_flag("--check", check, "exit 1 when a frame was lost or rejected or a query failed");
  CLI11_PARSE(app, argc, argv);
  try {
    namespace fs = std::filesystem;
    fs::create_directories(out_dir);
    std::unique_ptr<client::ServerProcess> server;
    client::ClientOptions c;
    if (target.empty()) {
      if (!token.empty()) serve_args.insert(serve_args.end(), {"--token", token});
      fs::remove_all(fs::path(out_dir) / "state");
      server = std::make_unique<client::ServerProcess>(
          pose_binary, out_dir, fs::path(out_dir) / "state", 5.0, serve_args);
      c = server->clientOptions();
      server_pid = server->pid();
    } else {
      c.target = target;
    }
    c.token = token;
    c.deadline_s = 30.0;
    std::cerr << "pose_load: " << o.robots << " robots x " << o.frame_rate_hz << " Hz for "
              << o.duration_s << " s against " << c.target
              << (server ? " (started: " + pose_binary + ")" : std::string()) << "\n";
    const load::LoadReport report = load::runLoad(o, c, server_pid);
    if (server) {
      const int rc = server->stop();
      if (rc != 0)
        std::cerr << "pose_load: the server exited with status " << rc << "; see " << server->log()
                  << "\n";
    }
    writeFile(fs::path(out_dir) / "report.json", load::reportJson(report));
    writeFile(fs::path(out_dir) / "samples.csv", load::samplesCsv(report));
    std::cout << load::reportTable(report)
              << "report: " << (fs::path(out_dir) / "report.json").string() << "\n";
    return check && !report.lossless() ? 1 : 0;
  } catch (const std::exception& e) {
    std::cerr << "pose_load: " << e.what() << "\n";
    return 1;
  }
}
