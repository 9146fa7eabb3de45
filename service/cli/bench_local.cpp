// `pose bench`'s local backend: the suite's jobs as `pose sim` children on this machine,
// `--jobs` at a time, with a progress line and an ETA.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "cli/bench_suite.hpp"
#include "pose/core/error.hpp"

namespace pose::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// Starts `pose sim` for a job with stdout/stderr into the run folder.
pid_t spawn(const Job& j, const BenchArgs& a) {
  fs::create_directories(j.dir);
  std::vector<std::string> args = jobArguments(j, a);
  args.insert(args.begin(), "pose");
  const pid_t pid = fork();
  if (pid < 0) throw IoError("pose bench: fork failed");
  if (pid == 0) {
    const std::string log = (j.dir / "stdout.log").string();
    FILE* f = std::freopen(log.c_str(), "w", stdout);
    if (f != nullptr) dup2(fileno(stdout), fileno(stderr));
    std::vector<char*> argv;
    for (std::string& s : args) argv.push_back(s.data());
    argv.push_back(nullptr);
    execv("/proc/self/exe", argv.data());
    std::_Exit(127);
  }
  return pid;
}

/// The progress line: bar, finished/total, elapsed, ETA, the latest run's end line.
class Progress {
 public:
  Progress(size_t total, size_t already_done, size_t todo)
      : total_(total), kept_(already_done), todo_(todo), tty_(isatty(fileno(stdout)) != 0), t0_(Clock::now()) {}
  void print(size_t done, const std::string& latest) const {
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0_).count();
    const size_t finished = kept_ + done;
    const double eta = done > 0 ? elapsed / static_cast<double>(done) * static_cast<double>(todo_ - done) : 0.0;
    const int width = 24;
    const int filled = total_ > 0 ? static_cast<int>(width * finished / total_) : width;
    std::printf("%s[%s%s] %zu/%zu  elapsed %s  ETA %s  %s%s", tty_ ? "\r\033[K" : "", std::string(filled, '#').c_str(),
                std::string(width - filled, '.').c_str(), finished, total_, formatDuration(elapsed).c_str(),
                done > 0 ? formatDuration(eta).c_str() : "--", latest.c_str(), tty_ ? "" : "\n");
    std::fflush(stdout);
  }
  bool tty() const { return tty_; }
  double elapsed() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }

 private:
  size_t total_, kept_, todo_;
  bool tty_;
  Clock::time_point t0_;
};

}  // namespace

std::string lastLineStarting(const fs::path& log, const std::string& prefix) {
  std::ifstream in(log);
  std::string line, found;
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) == 0) found = line;
  }
  return found;
}

std::string formatDuration(double s) {
  char b[32];
  if (s >= 3600) std::snprintf(b, sizeof b, "%dh%02dm", static_cast<int>(s / 3600), static_cast<int>(s / 60) % 60);
  else std::snprintf(b, sizeof b, "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  return b;
}

BackendResult runLocal(const std::vector<Job>& todo, size_t already_done, const BenchArgs& a) {
  const Progress progress(todo.size() + already_done, already_done, todo.size());
  std::map<pid_t, std::pair<Job, Clock::time_point>> running;
  BackendResult result;
  size_t next = 0;
  std::string latest;
  progress.print(0, latest);
  while (next < todo.size() || !running.empty()) {
    while (next < todo.size() && static_cast<int>(running.size()) < a.jobs) {
      const Job& j = todo[next++];
      running.emplace(spawn(j, a), std::make_pair(j, Clock::now()));
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) break;
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const Job j = it->second.first;
    const double wall = std::chrono::duration<double>(Clock::now() - it->second.second).count();
    running.erase(it);
    ++result.ran;
    result.run_wall_sum_s += wall;
    const std::string name = fs::path(j.scene).stem().string() + " " + j.method + " seed " + std::to_string(j.seed);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(j.dir / "metrics.json")) {
      std::string end = lastLineStarting(j.dir / "stdout.log", "end: ");
      latest = "| " + name + ": " + (end.size() > 5 ? end.substr(5) : end);
      if (latest.size() > 110) latest = latest.substr(0, 110) + "...";
    } else {
      const std::string err = lastLineStarting(j.dir / "stdout.log", "pose: ");
      result.failures.push_back(name +
                                (err.empty() ? " (exit " + std::to_string(WEXITSTATUS(status)) + ")" : ": " + err) +
                                " — see " + (j.dir / "stdout.log").string());
      latest = "| FAILED " + name;
      if (progress.tty()) std::printf("\n");
      std::printf("pose bench: run failed: %s\n", result.failures.back().c_str());
    }
    progress.print(result.ran, latest);
  }
  if (progress.tty()) std::printf("\n");
  result.wall_s = progress.elapsed();
  std::printf("pose bench: %zu runs in %s wall (%.0f s per run on average, %d at a time)%s\n", result.ran,
              formatDuration(result.wall_s).c_str(),
              result.ran > 0 ? result.run_wall_sum_s / static_cast<double>(result.ran) : 0.0, a.jobs,
              result.failures.empty() ? "" : (", " + std::to_string(result.failures.size()) + " failed").c_str());
  return result;
}

}  // namespace pose::cli
