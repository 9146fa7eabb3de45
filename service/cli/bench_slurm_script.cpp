// The Slurm backend's files: the array job's script, the run list, the tasks' status files,
// and running the Slurm client commands (sbatch, squeue, scancel) with their output captured.
#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli/bench_slurm.hpp"
#include "pose/core/error.hpp"

extern char** environ;

namespace pose::cli {

namespace fs = std::filesystem;

fs::path slurmDir(const BenchArgs& a) { return fs::absolute(fs::path(a.out_dir) / "slurm"); }

std::string shellQuote(const std::string& word) {
  std::string q = "'";
  for (const char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

namespace {

/// The task's part that is the same for every run: the run's log, the child, the status file.
/// NOTE: the child runs in the background so that the TERM trap (Slurm signals the batch
/// step on scancel and at its time limit, KillWait seconds before SIGKILL) runs at once and
/// passes the signal on; the status file then records 143 rather than nothing. It is written
/// to a temporary name and renamed, so a reader never sees half a file.
constexpr const char* kTaskBody = R"sh(mkdir -p "$run" || exit 1
rm -f "$run/slurm_status.json"
start=$(date +%s.%N)
"$pose" "$@" >"$run/stdout.log" 2>&1 &
child=$!
trap 'kill -TERM "$child" 2>/dev/null' TERM INT
rc=0
wait "$child" || rc=$?
while kill -0 "$child" 2>/dev/null; do rc=0; wait "$child" || rc=$?; done
wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.3f", b - a }')
printf '{"exit_code": %d, "wall_s": %s, "host": "%s", "task": "%s_%s"}\n' "$rc" "$wall" "$(hostname)" \
  "${SLURM_ARRAY_JOB_ID:-}" "${SLURM_ARRAY_TASK_ID:-}" >"$run/slurm_status.json.tmp"
mv -f "$run/slurm_status.json.tmp" "$run/slurm_status.json"
exit "$rc"
)sh";

}  // namespace

std::string slurmScript(const std::vector<Job>& tasks, const BenchArgs& a, const std::string& pose_binary) {
  const SlurmOptions& s = a.slurm;
  std::ostringstream f;
  f << "#!/bin/bash\n"
    << "#SBATCH --job-name=pose-bench\n"
    << "#SBATCH --array=0-" << (tasks.empty() ? 0 : tasks.size() - 1);
  if (s.throttle > 0) f << "%" << s.throttle;
  f << "\n#SBATCH --output=" << (slurmDir(a) / "logs" / "%A_%a.log").string() << "\n"
    << "#SBATCH --chdir=" << fs::current_path().string() << "\n";
  if (!s.partition.empty()) f << "#SBATCH --partition=" << s.partition << "\n";
  if (!s.time_per_run.empty()) f << "#SBATCH --time=" << s.time_per_run << "\n";
  if (!s.mem_per_run.empty()) f << "#SBATCH --mem=" << s.mem_per_run << "\n";
  for (const std::string& arg : s.sbatch_args) f << "#SBATCH " << arg << "\n";
  f << "#\n"
    << "# pose bench --backend slurm: " << tasks.size() << " runs of the suite, one array task each (the run list is\n"
    << "# runs.tsv beside this script). Each task runs `pose sim` into its run folder, its output into\n"
    << "# <run folder>/stdout.log, and writes <run folder>/slurm_status.json (exit code, wall time, host)\n"
    << "# when the run has ended. A run folder with metrics.json is finished.\n";
  for (const std::string& line : s.setup) f << line << "\n";
  f << "pose=" << shellQuote(pose_binary) << "\n"
    << "case \"${SLURM_ARRAY_TASK_ID:-}\" in\n";
  for (size_t i = 0; i < tasks.size(); ++i) {
    f << "  " << i << ") run=" << shellQuote(fs::absolute(tasks[i].dir).string()) << "\n     set --";
    for (const std::string& arg : jobArguments(tasks[i], a)) f << " " << shellQuote(arg);
    f << " ;;\n";
  }
  f << "  *) echo \"pose bench: no run for array task '${SLURM_ARRAY_TASK_ID:-}'\" >&2; exit 2 ;;\n"
    << "esac\n"
    << kTaskBody;
  return f.str();
}

std::string runListTsv(const std::vector<Job>& tasks) {
  std::ostringstream f;
  f << "# index\tscene\tmethod\tseed\trun folder\n";
  for (size_t i = 0; i < tasks.size(); ++i) {
    f << i << "\t" << tasks[i].scene << "\t" << tasks[i].method << "\t" << tasks[i].seed << "\t"
      << fs::absolute(tasks[i].dir).string() << "\n";
  }
  return f.str();
}

fs::path taskStatusPath(const Job& j) { return j.dir / "slurm_status.json"; }

std::optional<TaskStatus> readTaskStatus(const Job& j) {
  std::ifstream in(taskStatusPath(j));
  if (!in) return std::nullopt;
  const nlohmann::json s = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!s.is_object() || !s.contains("exit_code") || !s["exit_code"].is_number_integer()) return std::nullopt;
  TaskStatus t;
  t.exit_code = s["exit_code"].get<int>();
  t.wall_s = s.value("wall_s", 0.0);
  t.host = s.value("host", "");
  t.task = s.value("task", "");
  return t;
}

ToolResult runTool(const std::vector<std::string>& argv) {
  int out_pipe[2], err_pipe[2];
  if (pipe2(out_pipe, O_CLOEXEC) != 0) throw IoError("pose bench: pipe failed for '" + argv[0] + "'");
  if (pipe2(err_pipe, O_CLOEXEC) != 0) {
    close(out_pipe[0]);
    close(out_pipe[1]);
    throw IoError("pose bench: pipe failed for '" + argv[0] + "'");
  }
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&fa, out_pipe[1], 1);
  posix_spawn_file_actions_adddup2(&fa, err_pipe[1], 2);
  std::vector<std::string> args = argv;
  std::vector<char*> cargv;
  for (std::string& s : args) cargv.push_back(s.data());
  cargv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, cargv[0], &fa, nullptr, cargv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(out_pipe[1]);
  close(err_pipe[1]);
  if (rc != 0) {
    close(out_pipe[0]);
    close(err_pipe[0]);
    throw Error("pose bench: cannot run '" + argv[0] + "': " + std::strerror(rc) +
                (rc == ENOENT ? " (not on PATH; the Slurm backend needs Slurm's client commands where pose bench runs)"
                              : ""));
  }
  ToolResult r;
  pollfd fds[2] = {{out_pipe[0], POLLIN, 0}, {err_pipe[0], POLLIN, 0}};
  std::string* sinks[2] = {&r.out, &r.err};
  int open_fds = 2;
  while (open_fds > 0) {
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;  // Ctrl-C while squeue runs: read on, the caller checks its flag
      break;
    }
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || fds[k].revents == 0) continue;
      char buf[4096];
      const ssize_t n = read(fds[k].fd, buf, sizeof buf);
      if (n > 0) {
        sinks[k]->append(buf, static_cast<size_t>(n));
      } else if (n == 0 || errno != EINTR) {
        close(fds[k].fd);
        fds[k].fd = -1;
        --open_fds;
      }
    }
  }
  for (const pollfd& p : fds) {
    if (p.fd >= 0) close(p.fd);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

}  // namespace pose::cli
