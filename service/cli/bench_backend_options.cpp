// `pose bench --backend local|slurm` and the Slurm backend's options: registration and checks.
#include <CLI/CLI.hpp>

#include <filesystem>

#include "cli/bench_suite.hpp"
#include "pose/core/error.hpp"

namespace pose::cli {
namespace {

/// A value that goes into an #SBATCH line or the script: one line, and (unless a shell line)
/// without blanks, which sbatch would split.
void requireOneWord(const std::string& value, const std::string& option) {
  if (value.find_first_of(" \t\r\n") != std::string::npos) {
    throw InvalidArgument("pose bench: " + option + " '" + value + "' must be one word (no blanks or line breaks)");
  }
}

}  // namespace

void addBackendOptions(CLI::App* cmd, BenchArgs* a) {
  SlurmOptions* s = &a->slurm;
  cmd->add_option("--backend", a->backend, "where the runs go: local (child processes here) or slurm (one sbatch job array)")
      ->check(CLI::IsMember({"local", "slurm"}))
      ->capture_default_str();
  const std::string g = "Slurm backend (--backend slurm)";
  cmd->add_option("--partition", s->partition, "sbatch --partition (default: the cluster's)")->group(g);
  cmd->add_option("--slurm-time", s->time_per_run, "time limit of each run's task, sbatch --time (30:00, 2:00:00)")
      ->group(g);
  cmd->add_option("--slurm-mem", s->mem_per_run, "memory of each run's task, sbatch --mem (4G)")->group(g);
  cmd->add_option("--slurm-throttle", s->throttle, "at most N tasks at once (sbatch --array=...%N; 0: no limit)")
      ->group(g)
      ->capture_default_str();
  cmd->add_option("--sbatch-arg", s->sbatch_args,
                  "one more sbatch option, as an #SBATCH line (repeatable: --sbatch-arg=--account=lab)")
      ->group(g)
      ->allow_extra_args(false);
  cmd->add_option("--slurm-setup", s->setup, "a shell line each task runs first (repeatable: 'module load gcc')")
      ->group(g)
      ->allow_extra_args(false);
  cmd->add_option("--pose-binary", s->pose_binary, "absolute path of pose on the nodes (default: this binary)")
      ->group(g);
  cmd->add_option("--slurm-poll", s->poll_s, "seconds between looks at squeue and the tasks' status files")
      ->group(g)
      ->capture_default_str();
  cmd->add_flag("--dry-run", s->dry_run, "print the sbatch script (and write it with the run list), submit nothing")
      ->group(g);
}

void validateBackendOptions(const BenchArgs& a) {
  const SlurmOptions& s = a.slurm;
  const SlurmOptions defaults;
  if (a.backend != "slurm") {
    if (a.backend != "local") throw InvalidArgument("pose bench: --backend '" + a.backend + "' is unknown (local, slurm)");
    const char* given = !s.partition.empty()                  ? "--partition"
                        : !s.time_per_run.empty()             ? "--slurm-time"
                        : !s.mem_per_run.empty()              ? "--slurm-mem"
                        : s.throttle != defaults.throttle     ? "--slurm-throttle"
                        : !s.sbatch_args.empty()              ? "--sbatch-arg"
                        : !s.setup.empty()                    ? "--slurm-setup"
                        : !s.pose_binary.empty()              ? "--pose-binary"
                        : s.poll_s != defaults.poll_s         ? "--slurm-poll"
                        : s.dry_run                           ? "--dry-run"
                                                              : nullptr;
    if (given != nullptr) throw InvalidArgument(std::string("pose bench: ") + given + " needs --backend slurm");
    return;
  }
  requireOneWord(s.partition, "--partition");
  requireOneWord(s.time_per_run, "--slurm-time");
  requireOneWord(s.mem_per_run, "--slurm-mem");
  if (s.throttle < 0) throw InvalidArgument("pose bench: --slurm-throttle " + std::to_string(s.throttle) + " must be >= 0");
  if (!(s.poll_s > 0.0)) throw InvalidArgument("pose bench: --slurm-poll " + std::to_string(s.poll_s) + " must be > 0");
  for (const std::string& arg : s.sbatch_args) {
    if (arg.empty() || arg[0] != '-' || arg.find_first_of("\r\n") != std::string::npos) {
      throw InvalidArgument("pose bench: --sbatch-arg '" + arg + "' must be one sbatch option on one line (--account=lab)");
    }
  }
  for (const std::string& line : s.setup) {
    if (line.find_first_of("\r\n") != std::string::npos) {
      throw InvalidArgument("pose bench: --slurm-setup '" + line + "' must be one line");
    }
  }
  if (!s.pose_binary.empty() && s.pose_binary[0] != '/') {
    throw InvalidArgument("pose bench: --pose-binary '" + s.pose_binary + "' must be an absolute path (the nodes' view)");
  }
  requireOneWord(a.out_dir, "--out (it goes into the #SBATCH --output line)");
  requireOneWord(std::filesystem::current_path().string(), "the current folder (it goes into #SBATCH --chdir)");
}

}  // namespace pose::cli
