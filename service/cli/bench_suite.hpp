#pragma once
// `pose bench`: the paper's experiment as jobs (scene × method × seed, each a `pose sim`
// child writing its own run folder), a backend that runs them (the local process pool, or a
// Slurm job array over the same jobs and the same child command), and the aggregation of
// every finished run folder into Tables I–II, the figures and the report.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace pose::cli {

/// The Slurm backend's settings (`pose bench --backend slurm`); empty strings leave the
/// cluster's defaults.
struct SlurmOptions {
  std::string partition;                 ///< sbatch --partition
  std::string time_per_run;              ///< sbatch --time of each array task ("30:00", "1-00:00:00")
  std::string mem_per_run;               ///< sbatch --mem of each array task ("4G")
  int throttle = 0;                      ///< at most this many tasks at once (--array=…%N); 0: no limit
  std::vector<std::string> sbatch_args;  ///< further sbatch options, one #SBATCH line each ("--account=lab")
  std::vector<std::string> setup;        ///< shell lines each task runs before its run ("module load gcc")
  std::string pose_binary;               ///< absolute path of `pose` as the nodes see it; empty: this binary
  double poll_s = 10.0;                  ///< seconds between two looks at squeue and the status files
  bool dry_run = false;                  ///< print the sbatch script (and write the run list), submit nothing
};

struct BenchArgs {
  std::string suite = "paper";
  int runs = 6;
  int jobs = 2;
  std::string out_dir = "out/bench";
  std::vector<std::string> scenes;   // default: warehouse, factory_a, factory_b
  std::vector<std::string> methods;  // default: the seven of Tables I–II (methods::allMethods)
  double time_limit_s = 1200.0;
  double start_jitter_m = 2.0;
  std::string params_file;   // passed to every run (pose sim --params)
  bool no_figures = false;
  bool keep_clouds = false;  // runs skip their PLY/PCD clouds unless asked (~50 MB a warehouse run)
  bool stop_at_cutoff = false;  // runs end at the paper's rule (pose sim --stop-at-cutoff)
  std::string backend = "local";  // local | slurm
  SlurmOptions slurm;             // --backend slurm only
};

/// One mission of the suite and the folder it writes (metrics.json last: done).
struct Job {
  std::string scene, method;
  uint64_t seed;
  std::filesystem::path dir;
};

/// The suite's jobs in scene, method, seed order; `done` gets the jobs whose folder already
/// holds metrics.json (resumable), `todo` the rest.
void planJobs(const BenchArgs& a, std::vector<Job>* todo, std::vector<Job>* done);

/// The `pose sim` command line of a job (argv without the program path).
std::vector<std::string> jobArguments(const Job& job, const BenchArgs& a);

/// How a backend call ended: its jobs ran (aggregate them), it only printed what it would
/// submit, or it was interrupted (Ctrl-C) and cancelled what it had started.
enum class BackendOutcome { kRan, kDryRun, kInterrupted };

/// What a backend reports of the jobs it ran.
struct BackendResult {
  BackendOutcome outcome = BackendOutcome::kRan;
  size_t ran = 0;                     ///< jobs this call ran (finished or failed)
  std::vector<std::string> failures;  ///< one line per failed job, naming its log
  double wall_s = 0.0;
  double run_wall_sum_s = 0.0;
};

/// The local backend: `a.jobs` children at a time, progress with an ETA on stdout.
BackendResult runLocal(const std::vector<Job>& todo, size_t already_done, const BenchArgs& a);

/// The Slurm backend: the run list and one `sbatch --array` job over `todo` (files in
/// out_dir/slurm/), watched with squeue and the tasks' status files until every task ended,
/// with progress and an ETA; SIGINT/SIGTERM cancel the array (scancel). With dry_run it
/// prints the sbatch script instead of submitting it. Throws Error when sbatch refuses.
BackendResult runSlurm(const std::vector<Job>& todo, size_t already_done, const BenchArgs& a);

/// Registers --backend and the Slurm backend's options on `pose bench`.
void addBackendOptions(CLI::App* cmd, BenchArgs* a);

/// Checks the backend options (InvalidArgument naming the option); Slurm options need
/// --backend slurm.
void validateBackendOptions(const BenchArgs& a);

/// "4m05s" or "1h02m".
std::string formatDuration(double seconds);

/// The last line of `log` that starts with `prefix` ("" when none): a run's "end: " or
/// "pose: " line, read by both backends.
std::string lastLineStarting(const std::filesystem::path& log, const std::string& prefix);

/// Aggregates every finished run of the suite's jobs into out_dir: table1/2/3.{md,json},
/// suite.json, bench_run.json, machine_shop.md (when run) and, unless no_figures, the
/// figures and report.html. Throws Error when no run has finished.
void aggregateSuite(const BenchArgs& a, const BackendResult& backend, size_t total);

}  // namespace pose::cli
