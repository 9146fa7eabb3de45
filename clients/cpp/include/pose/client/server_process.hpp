#pragma once
/// `pose serve` as a child process on a free loopback port: what `pose demo` and the
/// restart tests start, wait for and stop with SIGTERM.
#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

#include "pose/client/robot_client.hpp"

namespace pose::client {

class ServerProcess {
 public:
  /// Starts `binary serve --listen 127.0.0.1:0 --port-file <dir>/port --state-dir
  /// <state_dir> --grace <grace_s> <extra_args...>` with stderr to <dir>/server.log, and
  /// waits up to 30 s for the port. Throws IoError (naming the log) when it cannot start or
  /// exits first.
  ServerProcess(const std::string& binary, const std::filesystem::path& dir, const std::filesystem::path& state_dir,
                double grace_s = 5.0, const std::vector<std::string>& extra_args = {});
  ~ServerProcess();
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  int port() const { return port_; }
  std::string target() const { return "127.0.0.1:" + std::to_string(port_); }
  ClientOptions clientOptions() const;
  const std::string& log() const { return log_; }
  /// SIGTERM (the server saves its sessions), then its exit status (128 + signal if killed).
  int stop();
  /// SIGKILL (a crash: nothing is saved on the way out), then 128 + 9.
  int kill();
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  std::string log_;
};

}  // namespace pose::client
