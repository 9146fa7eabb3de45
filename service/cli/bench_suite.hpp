#pragma once
// `pose bench`: the paper's experiment as jobs (scene × method × seed, each a `pose sim`
// child writing its own run folder), a backend that runs them (local process pool; a
// cluster scheduler is another backend over the same jobs), and the aggregation of every
// finished run folder into Tables I–II, the figures and the report.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace pose::cli {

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

/// What a backend reports of the jobs it ran.
struct BackendResult {
  size_t ran = 0;                     ///< jobs this call ran (finished or failed)
  std::vector<std::string> failures;  ///< one line per failed job, naming its log
  double wall_s = 0.0;
  double run_wall_sum_s = 0.0;
};

/// The local backend: `a.jobs` children at a time, progress with an ETA on stdout.
BackendResult runLocal(const std::vector<Job>& todo, size_t already_done, const BenchArgs& a);

/// Aggregates every finished run of the suite's jobs into out_dir: table1/2/3.{md,json},
/// suite.json, bench_run.json, machine_shop.md (when run) and, unless no_figures, the
/// figures and report.html. Throws Error when no run has finished.
void aggregateSuite(const BenchArgs& a, const BackendResult& backend, size_t total);

}  // namespace pose::cli
