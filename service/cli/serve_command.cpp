// `pose serve`: the planning server. Runs until SIGTERM or SIGINT, then shuts down
// gracefully, saving each open session's map snapshot under --state-dir.
#include <signal.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include "cli/commands.hpp"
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
};

int runServe(const ServeArgs& a) {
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
      ->capture_default_str();
  cmd->add_option("--grace", a->grace_s, "seconds running calls get to finish at shutdown")->capture_default_str();
  return [a] { return runServe(*a); };
}

}  // namespace pose::cli
