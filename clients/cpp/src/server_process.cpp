#include "pose/client/server_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <thread>
#include <vector>

extern char** environ;

namespace pose::client {

ServerProcess::ServerProcess(const std::string& binary, const std::filesystem::path& dir,
                             const std::filesystem::path& state_dir, double grace_s,
                             const std::vector<std::string>& extra_args) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  const fs::path port_file = dir / "port";
  fs::remove(port_file);
  log_ = (dir / "server.log").string();
  std::vector<std::string> args = {binary,          "serve",   "--listen",      "127.0.0.1:0",
                                   "--port-file",   port_file.string(), "--state-dir", state_dir.string(),
                                   "--grace",       std::to_string(grace_s)};
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, log_.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  const int rc = posix_spawn(&pid_, binary.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    pid_ = -1;
    throw IoError("cannot start `" + binary + " serve`: " + std::strerror(rc));
  }
  for (int i = 0; i < 600 && !fs::exists(port_file); ++i) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      throw IoError("`pose serve` exited at start; see " + log_);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::ifstream(port_file) >> port_;
  if (port_ <= 0) throw IoError("`pose serve` did not report its port within 30 s; see " + log_);
}

ServerProcess::~ServerProcess() { (void)stop(); }

ClientOptions ServerProcess::clientOptions() const {
  ClientOptions c;
  c.target = target();
  return c;
}

int ServerProcess::kill() {
  if (pid_ <= 0) return 0;
  ::kill(pid_, SIGKILL);
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

int ServerProcess::stop() {
  if (pid_ <= 0) return 0;
  ::kill(pid_, SIGTERM);
  int status = 0;
  waitpid(pid_, &status, 0);
  pid_ = -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace pose::client
