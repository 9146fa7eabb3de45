#pragma once
// The parts of `pose bench --backend slurm` (runSlurm in bench_suite.hpp puts them together):
// the array job's script, the files it leaves in the output folder, the status file each task
// writes, and running the Slurm client commands.
//
// Files, all under out_dir/slurm/ but the status files:
//   runs.tsv      the run list of the latest submission: array index, scene, method, seed, folder
//   job.sbatch    the script submitted (what --dry-run prints)
//   job.json      the submitted job: its id and its tasks (a later call attaches to it while it runs)
//   logs/         one Slurm log per task, <job id>_<index>.log (what the script printed outside the run)
//   <run folder>/slurm_status.json   written by the task when its run ended: exit code, wall time, host
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cli/bench_suite.hpp"

namespace pose::cli {

/// out_dir/slurm.
std::filesystem::path slurmDir(const BenchArgs& a);

/// A word quoted for a POSIX shell: '…' with each embedded ' written as '\''.
std::string shellQuote(const std::string& word);

/// The sbatch script of one array job over `tasks` (array index i runs tasks[i]): #SBATCH lines
/// from the options, the setup lines, then the task's `pose sim` command line (jobArguments,
/// the local backend's) with its output into <run folder>/stdout.log, and its status file.
/// `pose_binary` is the executable the nodes run.
std::string slurmScript(const std::vector<Job>& tasks, const BenchArgs& a, const std::string& pose_binary);

/// The run list: a header line, then "index<TAB>scene<TAB>method<TAB>seed<TAB>run folder" per task.
std::string runListTsv(const std::vector<Job>& tasks);

/// What a task's script writes into its run folder when the run has ended.
struct TaskStatus {
  int exit_code = -1;  ///< the `pose sim` child's exit status (128 + signal when killed)
  double wall_s = 0.0;
  std::string host;    ///< the node's host name
  std::string task;    ///< <job id>_<array index>
};

/// <run folder>/slurm_status.json.
std::filesystem::path taskStatusPath(const Job& j);

/// The task's status, or none while it has not written one (or wrote one that does not parse).
std::optional<TaskStatus> readTaskStatus(const Job& j);

/// A finished command: exit status (128 + signal when killed) and what it printed.
struct ToolResult {
  int exit_code = 0;
  std::string out, err;
};

/// Runs a command (argv[0] searched on PATH) to its end, capturing stdout and stderr; stdin is
/// /dev/null. Throws Error naming the tool when it cannot be started.
ToolResult runTool(const std::vector<std::string>& argv);

}  // namespace pose::cli
