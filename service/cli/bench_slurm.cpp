// `pose bench`'s Slurm backend: the suite's unfinished runs as one `sbatch --array` job (each
// task the local backend's `pose sim` command line), watched through squeue and the status
// file each task writes, until every task has ended; Ctrl-C cancels the array. Slurm does the
// scheduling; this only submits, watches and collects.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "cli/bench_slurm.hpp"
#include "pose/core/error.hpp"

namespace pose::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

// NOTE: a task that has left the queue is normally found ended by its status file. One that
// left without writing it (killed outright, node lost), or whose status says exit 0 while its
// metrics.json is not to be seen, is called failed only after this long, because on a shared
// filesystem (NFS attribute and lookup caching) a file written on a node can take up to a
// minute to appear on the submitting machine.
constexpr double kStatusGraceS = 60.0;

std::atomic<int> g_signal{0};
extern "C" void onSignal(int sig) { g_signal.store(sig); }

/// SIGINT and SIGTERM set g_signal while this lives (no SA_RESTART: sleeps and waits return).
class SignalGuard {
 public:
  SignalGuard() {
    g_signal.store(0);
    struct sigaction sa {};
    sa.sa_handler = onSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int_);
    sigaction(SIGTERM, &sa, &old_term_);
  }
  ~SignalGuard() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  SignalGuard(const SignalGuard&) = delete;
  SignalGuard& operator=(const SignalGuard&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

void writeFile(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  if (!(f << text)) throw IoError("pose bench: cannot write '" + p.string() + "'");
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

std::string jobName(const Job& j) {
  return fs::path(j.scene).stem().string() + " " + j.method + " seed " + std::to_string(j.seed);
}

/// The pose binary the tasks run: the option, else this executable.
std::string poseBinary(const BenchArgs& a) {
  if (!a.slurm.pose_binary.empty()) return a.slurm.pose_binary;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw IoError("pose bench: cannot find this executable (/proc/self/exe); give --pose-binary");
  return self.string();
}

/// The array tasks squeue still lists (array index → compact state: PD, R, CG, …); none when
/// squeue failed (then `ok` is false and nothing may be concluded from absence).
struct QueueView {
  bool ok = false;
  std::map<size_t, std::string> states;
  std::string error;
};

QueueView lookAtQueue(const std::string& job_id) {
  QueueView v;
  const ToolResult r = runTool({"squeue", "--noheader", "--array", "--jobs=" + job_id, "--format=%K %t"});
  if (r.exit_code != 0) {
    // A job the controller has already purged is no error: nothing of it is queued.
    v.ok = r.err.find("Invalid job id") != std::string::npos;
    v.error = trimmed(r.err);
    return v;
  }
  v.ok = true;
  std::istringstream in(r.out);
  std::string index, state;
  while (in >> index >> state) {
    // A pending array can still show as one range ("3-9%2") before the controller splits it.
    const size_t dash = index.find('-');
    try {
      if (dash == std::string::npos) {
        v.states[std::stoul(index)] = state;
      } else {
        const size_t end = std::stoul(index.substr(dash + 1));
        for (size_t i = std::stoul(index); i <= end; ++i) v.states[i] = state;
      }
    } catch (const std::exception&) {
      // An index squeue could not expand ("N/A"): ignored, the status files decide.
    }
  }
  return v;
}

/// The submitted job as job.json records it.
struct Submission {
  std::string job_id;
  std::vector<Job> tasks;
};

void writeSubmission(const fs::path& file, const Submission& s) {
  json tasks = json::array();
  for (const Job& j : s.tasks) {
    tasks.push_back({{"scene", j.scene}, {"method", j.method}, {"seed", j.seed}, {"dir", j.dir.string()}});
  }
  writeFile(file, json{{"job_id", s.job_id}, {"tasks", tasks}}.dump(1) + "\n");
}

std::optional<Submission> readSubmission(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  const json j = json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("job_id") || !j.contains("tasks")) {
    throw FormatError("pose bench: '" + file.string() + "' is not a job record (job_id, tasks); remove it");
  }
  Submission s;
  try {
    s.job_id = j["job_id"].get<std::string>();
    for (const json& t : j["tasks"]) {
      s.tasks.push_back({t["scene"].get<std::string>(), t["method"].get<std::string>(), t["seed"].get<uint64_t>(),
                         fs::path(t["dir"].get<std::string>())});
    }
  } catch (const json::exception& e) {
    throw FormatError("pose bench: '" + file.string() + "' is not a job record (" + e.what() + "); remove it");
  }
  return s;
}

/// Submits the script; the job id.
std::string submit(const fs::path& script) {
  const ToolResult r = runTool({"sbatch", "--parsable", script.string()});
  const std::string out = trimmed(r.out);
  if (r.exit_code != 0 || out.empty()) {
    throw Error("pose bench: sbatch refused " + script.string() + " (exit " + std::to_string(r.exit_code) +
                "): " + trimmed(r.err));
  }
  return out.substr(0, out.find(';'));  // "<id>;<cluster>" on a multi-cluster site
}

/// Where each task of a submission stands.
enum class TaskState { kPending, kRunning, kDone, kFailed };

struct TaskView {
  TaskState state = TaskState::kPending;
  std::optional<TaskStatus> status;
  std::optional<Clock::time_point> missing_since;  // gone from the queue without a status file
};

class ArrayWatch {
 public:
  /// `kept`: the suite's runs finished outside this job; `total`: the suite's runs.
  ArrayWatch(Submission s, const BenchArgs& a, size_t kept, size_t total)
      : s_(std::move(s)), a_(a), kept_(kept), total_(total), views_(s_.tasks.size()),
        tty_(isatty(fileno(stdout)) != 0), t0_(Clock::now()) {}

  /// Polls until every task has ended or a signal came; false on a signal.
  bool run() {
    while (true) {
      if (g_signal.load() != 0) return false;
      update();
      print();
      if (ended() == s_.tasks.size()) break;
      const auto until = Clock::now() + std::chrono::duration<double>(a_.slurm.poll_s);
      while (Clock::now() < until && g_signal.load() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (tty_) std::printf("\n");
    return true;
  }

  /// scancel, then a short wait for the tasks to leave the queue.
  void cancel() {
    if (tty_) std::printf("\n");
    const ToolResult r = runTool({"scancel", s_.job_id});
    if (r.exit_code != 0) {
      std::printf("pose bench: scancel %s failed: %s\n", s_.job_id.c_str(), trimmed(r.err).c_str());
      return;
    }
    const auto until = Clock::now() + std::chrono::seconds(30);
    while (Clock::now() < until) {
      const QueueView q = lookAtQueue(s_.job_id);
      if (q.ok && q.states.empty()) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    std::printf("pose bench: interrupted: cancelled Slurm job %s (scancel); finished runs are kept, run the same "
                "command again to resubmit the rest\n",
                s_.job_id.c_str());
  }

  BackendResult result() const {
    BackendResult r;
    r.wall_s = std::chrono::duration<double>(Clock::now() - t0_).count();
    std::set<std::string> hosts;
    for (size_t i = 0; i < views_.size(); ++i) {
      const TaskView& v = views_[i];
      if (v.state != TaskState::kDone && v.state != TaskState::kFailed) continue;
      ++r.ran;
      if (v.status) {
        r.run_wall_sum_s += v.status->wall_s;
        hosts.insert(v.status->host);
      }
      if (v.state == TaskState::kFailed) r.failures.push_back(failureLine(i));
    }
    std::string host_list;
    for (const std::string& h : hosts) host_list += (host_list.empty() ? "" : ",") + h;
    std::printf("pose bench: %zu tasks of Slurm job %s in %s wall (%.0f s per run on average, on %s)%s\n", r.ran,
                s_.job_id.c_str(), formatDuration(r.wall_s).c_str(),
                r.ran > 0 ? r.run_wall_sum_s / static_cast<double>(r.ran) : 0.0,
                host_list.empty() ? "no host" : host_list.c_str(),
                r.failures.empty() ? "" : (", " + std::to_string(r.failures.size()) + " failed").c_str());
    if (!r.failures.empty()) {
      std::printf("pose bench: failed tasks (the same command again resubmits only the unfinished runs):\n");
      for (const std::string& f : r.failures) std::printf("  %s\n", f.c_str());
    }
    return r;
  }

 private:
  fs::path slurmLog(size_t i) const {
    return slurmDir(a_) / "logs" / (s_.job_id + "_" + std::to_string(i) + ".log");
  }

  std::string failureLine(size_t i) const {
    const Job& j = s_.tasks[i];
    const TaskView& v = views_[i];
    const fs::path log = j.dir / "stdout.log";
    std::string why;
    if (!v.status) {
      why = "ended without a status file (killed by Slurm: cancelled, out of time or memory, or its node failed?)";
    } else if (v.status->exit_code == 0) {
      why = "exit 0 but no metrics.json";
    } else {
      why = "exit " + std::to_string(v.status->exit_code);
      if (v.status->exit_code > 128) why += " (signal " + std::to_string(v.status->exit_code - 128) + ")";
      const std::string err = lastLineStarting(log, "pose: ");
      if (!err.empty()) why += ": " + err;
    }
    return "task " + s_.job_id + "_" + std::to_string(i) + " " + jobName(j) + ": " + why + " — see " + log.string() +
           " and " + slurmLog(i).string();
  }

  void update() {
    const QueueView q = lookAtQueue(s_.job_id);
    if (!q.ok && q.error != last_error_) {
      if (tty_) std::printf("\n");
      std::printf("pose bench: squeue failed (%s); retrying\n", q.error.c_str());
      last_error_ = q.error;
    }
    for (size_t i = 0; i < views_.size(); ++i) {
      TaskView& v = views_[i];
      if (v.state == TaskState::kDone || v.state == TaskState::kFailed) continue;
      v.status = readTaskStatus(s_.tasks[i]);
      const bool metrics = fs::exists(s_.tasks[i].dir / "metrics.json");
      if (v.status && (v.status->exit_code != 0 || metrics)) {
        finish(i, metrics && v.status->exit_code == 0 ? TaskState::kDone : TaskState::kFailed);
        continue;
      }
      // Left to decide: no status yet, or exit 0 with metrics.json not (yet) visible here.
      const auto it = q.ok ? q.states.find(i) : q.states.end();
      if (!q.ok || it != q.states.end()) {
        if (q.ok) v.state = it->second == "PD" ? TaskState::kPending : TaskState::kRunning;
        v.missing_since.reset();
        continue;
      }
      if (!v.missing_since) v.missing_since = Clock::now();
      if (std::chrono::duration<double>(Clock::now() - *v.missing_since).count() >= kStatusGraceS) {
        finish(i, TaskState::kFailed);
      }
    }
  }

  void finish(size_t i, TaskState state) {
    views_[i].state = state;
    const Job& j = s_.tasks[i];
    if (state == TaskState::kDone) {
      const std::string end = lastLineStarting(j.dir / "stdout.log", "end: ");
      latest_ = "| " + jobName(j) + ": " + (end.size() > 5 ? end.substr(5) : end);
      if (latest_.size() > 90) latest_ = latest_.substr(0, 90) + "...";
      return;
    }
    latest_ = "| FAILED " + jobName(j);
    if (tty_) std::printf("\n");
    std::printf("pose bench: run failed: %s\n", failureLine(i).c_str());
  }

  size_t count(TaskState s) const {
    size_t n = 0;
    for (const TaskView& v : views_) n += v.state == s ? 1 : 0;
    return n;
  }
  size_t ended() const { return count(TaskState::kDone) + count(TaskState::kFailed); }

  /// "[####....] 5/8  pending 1  running 2  done 4  failed 1  elapsed  ETA  | latest"; off a
  /// terminal one line per change.
  void print() {
    const size_t pending = count(TaskState::kPending), running = count(TaskState::kRunning);
    const size_t done = count(TaskState::kDone), failed = count(TaskState::kFailed);
    const size_t total = total_, finished = kept_ + done + failed;
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0_).count();
    const size_t ended_now = done + failed;
    const double eta = ended_now > 0 ? elapsed / static_cast<double>(ended_now) *
                                           static_cast<double>(s_.tasks.size() - ended_now)
                                     : 0.0;
    char counts[160];
    std::snprintf(counts, sizeof counts, "pending %zu  running %zu  done %zu  failed %zu", pending, running, done,
                  failed);
    if (!tty_ && counts == last_counts_) return;
    last_counts_ = counts;
    const int width = 24;
    const int filled = total > 0 ? static_cast<int>(width * finished / total) : width;
    std::printf("%s[%s%s] %zu/%zu  %s  elapsed %s  ETA %s  %s%s", tty_ ? "\r\033[K" : "",
                std::string(filled, '#').c_str(), std::string(width - filled, '.').c_str(), finished, total, counts,
                formatDuration(elapsed).c_str(), ended_now > 0 ? formatDuration(eta).c_str() : "--",
                latest_.c_str(), tty_ ? "" : "\n");
    std::fflush(stdout);
  }

  Submission s_;
  const BenchArgs& a_;
  size_t kept_, total_;
  std::vector<TaskView> views_;
  bool tty_;
  Clock::time_point t0_;
  std::string latest_, last_counts_, last_error_;
};

/// Watches a submitted job to its end (kRan) or to a signal (cancelled: kInterrupted).
BackendResult watch(Submission s, size_t kept, size_t total, const BenchArgs& a) {
  ArrayWatch w(std::move(s), a, kept, total);
  if (!w.run()) {
    w.cancel();
    BackendResult r;
    r.outcome = BackendOutcome::kInterrupted;
    return r;
  }
  return w.result();
}

}  // namespace

BackendResult runSlurm(const std::vector<Job>& todo, size_t already_done, const BenchArgs& a) {
  const fs::path dir = slurmDir(a);
  fs::create_directories(dir / "logs");
  const fs::path record = dir / "job.json";
  const size_t total = already_done + todo.size();
  const SignalGuard guard;  // from here on Ctrl-C cancels what was submitted
  // An earlier call's job still queued or running (its terminal closed, say): watch it again
  // rather than submitting its runs twice.
  if (!a.slurm.dry_run) {
    if (std::optional<Submission> earlier = readSubmission(record)) {
      const QueueView q = lookAtQueue(earlier->job_id);
      if (!q.ok) throw Error("pose bench: cannot ask squeue about the earlier job " + earlier->job_id + ": " + q.error);
      if (!q.states.empty()) {
        std::printf("pose bench: Slurm job %s of this folder is still queued or running (%zu tasks); watching it "
                    "(scancel %s to stop it)\n",
                    earlier->job_id.c_str(), q.states.size(), earlier->job_id.c_str());
        size_t finished_since = 0;  // the earlier job's tasks that are among the finished runs
        for (const Job& j : earlier->tasks) finished_since += fs::exists(j.dir / "metrics.json") ? 1 : 0;
        const size_t kept = already_done > finished_since ? already_done - finished_since : 0;
        return watch(std::move(*earlier), kept, total, a);
      }
    }
  }
  if (todo.empty()) {
    std::fprintf(a.slurm.dry_run ? stderr : stdout, "pose bench: every run is finished; nothing to submit\n");
    BackendResult r;
    if (a.slurm.dry_run) r.outcome = BackendOutcome::kDryRun;
    return r;
  }
  const std::string script = slurmScript(todo, a, poseBinary(a));
  writeFile(dir / "runs.tsv", runListTsv(todo));
  writeFile(dir / "job.sbatch", script);
  if (a.slurm.dry_run) {
    std::printf("%s", script.c_str());
    std::fprintf(stderr,
                 "pose bench: dry run: wrote %s and runs.tsv (%zu tasks); submit with: sbatch %s — then the same "
                 "pose bench command without --dry-run collects the results\n",
                 (dir / "job.sbatch").c_str(), todo.size(), (dir / "job.sbatch").c_str());
    BackendResult r;
    r.outcome = BackendOutcome::kDryRun;
    return r;
  }
  for (const Job& j : todo) fs::remove(taskStatusPath(j));  // a status of an earlier try is not this one's
  Submission s{submit(dir / "job.sbatch"), todo};
  writeSubmission(record, s);
  std::printf("pose bench: submitted Slurm job %s: %zu array tasks%s (run list %s, task logs %s/)\n",
              s.job_id.c_str(), todo.size(),
              a.slurm.throttle > 0 ? (", at most " + std::to_string(a.slurm.throttle) + " at a time").c_str() : "",
              (dir / "runs.tsv").c_str(), (dir / "logs").c_str());
  return watch(std::move(s), already_done, total, a);
}

}  // namespace pose::cli
