// `pose bench --backend slurm` against a real Slurm: the private single-node cluster of the
// CTest fixture pose_slurm_cluster (tests/slurm/cluster.sh). A tiny suite (2 scenes × 2
// methods × 1 seed) through the job array gives the local backend's tables; resuming
// resubmits only the missing run; a failing task is reported with its log and exit code while
// the rest is aggregated; the dry run's script passes `sbatch --test-only`; SIGINT cancels
// the array.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/test_tmp.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Every test needs the fixture's cluster: SLURM_CONF names it for pose bench and sbatch.
class SlurmBackend : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(POSE_SLURM_CONF))
        << "the fixture cluster is not up (" << POSE_SLURM_CONF
        << " missing): run through ctest, which starts it (tests/slurm/cluster.sh start)";
    setenv("SLURM_CONF", POSE_SLURM_CONF, 1);
  }

  /// A fresh folder with the two small scenes of tests/slurm/data (a 12 × 12 m hall with a
  /// tower, a 10 × 14 m one with a press).
  fs::path suiteDir(const std::string& name) {
    const fs::path d = pose::test::freshTmpDir(name);
    for (const char* scene : {"hall_a.yaml", "hall_b.yaml"}) fs::copy_file(fs::path(POSE_SLURM_DATA) / scene, d / scene);
    return d;
  }

  /// The tiny suite's `pose bench` command line into `out` (more options appended).
  static std::string bench(const fs::path& d, const fs::path& out, const std::string& more) {
    return std::string(POSE_BINARY) + " bench --suite paper --scenes " + (d / "hall_a.yaml").string() + "," +
           (d / "hall_b.yaml").string() + " --methods sedem,pose-wo-vp --runs 1 --time-limit 30 --no-figures --out " +
           out.string() + " " + more;
  }

  /// Runs a shell command with its output into `log`; its exit status.
  static int run(const std::string& cmd, const fs::path& log) {
    const int status = std::system((cmd + " > " + log.string() + " 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  static std::string slurmBackend() { return "--backend slurm --slurm-poll 1"; }
};

/// The data lines of runs.tsv (the header aside).
std::vector<std::string> runList(const fs::path& out) {
  std::vector<std::string> lines;
  std::istringstream in(readFile(out / "slurm" / "runs.tsv"));
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != '#') lines.push_back(line);
  }
  return lines;
}

json withoutCompute(const fs::path& metrics) {
  json j = json::parse(readFile(metrics));
  j.erase("compute");
  return j;
}

/// suite.json with every mention of the output folder replaced (run folders are named in it).
std::string suiteJsonRelative(const fs::path& out) {
  std::string s = readFile(out / "suite.json");
  const std::string prefix = out.string();
  for (size_t at = s.find(prefix); at != std::string::npos; at = s.find(prefix, at)) s.replace(at, prefix.size(), "OUT");
  return s;
}

void expectSameTables(const fs::path& local, const fs::path& slurm) {
  for (const char* f : {"table1.json", "table2.json", "table1.md", "table2.md"}) {
    EXPECT_EQ(readFile(local / f), readFile(slurm / f)) << f;
    EXPECT_FALSE(readFile(slurm / f).empty()) << f;
  }
  EXPECT_EQ(suiteJsonRelative(local), suiteJsonRelative(slurm));
}

const std::vector<std::string> kRuns = {"hall_a/sedem", "hall_a/pose-wo-vp", "hall_b/sedem", "hall_b/pose-wo-vp"};

std::string jobId(const fs::path& out) { return json::parse(readFile(out / "slurm" / "job.json"))["job_id"]; }

TEST_F(SlurmBackend, TinySuiteGivesTheLocalBackendsTablesAndResumesOnlyTheMissingRun) {
  const fs::path d = suiteDir("slurm_tiny");
  const fs::path local = d / "local", slurm = d / "slurm";
  ASSERT_EQ(run(bench(d, local, "--jobs 2"), d / "local.log"), 0) << readFile(d / "local.log");
  const std::string opts = slurmBackend() + " --partition pose --slurm-time 10:00 --slurm-mem 1G --slurm-throttle 2";
  ASSERT_EQ(run(bench(d, slurm, opts), d / "slurm.log"), 0) << readFile(d / "slurm.log");
  const std::string log = readFile(d / "slurm.log");
  EXPECT_NE(log.find("submitted Slurm job"), std::string::npos) << log;
  EXPECT_NE(log.find("4 array tasks, at most 2 at a time"), std::string::npos) << log;
  EXPECT_NE(log.find("done 4  failed 0"), std::string::npos) << log;
  expectSameTables(local, slurm);
  EXPECT_EQ(json::parse(readFile(slurm / "bench_run.json"))["backend"], "slurm");
  // The same runs: each run's metrics.json equals the local one (wall-clock figures aside),
  // and each task left its status file and its Slurm log.
  ASSERT_EQ(runList(slurm).size(), 4u);
  const std::string job = jobId(slurm);
  for (size_t i = 0; i < kRuns.size(); ++i) {
    const fs::path run_dir = slurm / "runs" / kRuns[i] / "seed_1";
    EXPECT_EQ(withoutCompute(local / "runs" / kRuns[i] / "seed_1" / "metrics.json"),
              withoutCompute(run_dir / "metrics.json"))
        << kRuns[i];
    const json status = json::parse(readFile(run_dir / "slurm_status.json"));
    EXPECT_EQ(status["exit_code"], 0) << kRuns[i];
    EXPECT_GT(status["wall_s"].get<double>(), 0.0) << kRuns[i];
    EXPECT_FALSE(status["host"].get<std::string>().empty()) << kRuns[i];
    EXPECT_NE(runList(slurm)[i].find(kRuns[i] + "/seed_1"), std::string::npos) << runList(slurm)[i];
    EXPECT_TRUE(fs::exists(slurm / "slurm" / "logs" / (job + "_" + std::to_string(i) + ".log"))) << i;
  }

  // Resume: one run folder gone → only that run is resubmitted, as a one-task array.
  fs::remove_all(slurm / "runs" / "hall_b" / "pose-wo-vp");
  ASSERT_EQ(run(bench(d, slurm, opts), d / "resume.log"), 0) << readFile(d / "resume.log");
  const std::string resume = readFile(d / "resume.log");
  EXPECT_NE(resume.find("(3 already done)"), std::string::npos) << resume;
  EXPECT_NE(resume.find(": 1 array tasks"), std::string::npos) << resume;
  const std::vector<std::string> again = runList(slurm);
  ASSERT_EQ(again.size(), 1u);
  EXPECT_NE(again[0].find("\tpose-wo-vp\t1\t"), std::string::npos) << again[0];
  EXPECT_NE(again[0].find("hall_b/pose-wo-vp/seed_1"), std::string::npos) << again[0];
  EXPECT_NE(readFile(slurm / "slurm" / "job.sbatch").find("#SBATCH --array=0-0%2\n"), std::string::npos);
  const std::string job2 = jobId(slurm);
  EXPECT_NE(job2, job);
  // The other runs were not touched: their status files still name the first job.
  EXPECT_EQ(json::parse(readFile(slurm / "runs" / "hall_a" / "sedem" / "seed_1" / "slurm_status.json"))["task"],
            job + "_0");
  EXPECT_EQ(json::parse(readFile(slurm / "runs" / "hall_b" / "pose-wo-vp" / "seed_1" / "slurm_status.json"))["task"],
            job2 + "_0");
  expectSameTables(local, slurm);
}

TEST_F(SlurmBackend, FailedTaskIsReportedWithItsLogAndExitCodeAndTheRestIsAggregated) {
  const fs::path d = suiteDir("slurm_fail");
  // The nodes run this wrapper as `pose`: it turns hall_b's sedem run into a bad method name.
  const fs::path wrapper = d / "pose_wrapper.sh";
  std::ofstream(wrapper) << "#!/bin/bash\nargs=(\"$@\")\n"
                            "if [[ \" $* \" == *\"hall_b.yaml \"* && \" $* \" == *\" --method sedem \"* ]]; then\n"
                            "  for i in \"${!args[@]}\"; do [[ \"${args[$i]}\" == sedem ]] && args[$i]=no-such-method; done\n"
                            "fi\nexec " POSE_BINARY " \"${args[@]}\"\n";
  fs::permissions(wrapper, fs::perms::owner_all);
  const fs::path out = d / "out";
  ASSERT_EQ(run(bench(d, out, slurmBackend() + " --pose-binary " + wrapper.string()), d / "fail.log"), 3)
      << readFile(d / "fail.log");
  const std::string log = readFile(d / "fail.log");
  const fs::path bad_run = out / "runs" / "hall_b" / "sedem" / "seed_1";
  const std::string job = jobId(out);
  // Reported: the task, the exit code, the run's own error line and both logs.
  EXPECT_NE(log.find("failed tasks"), std::string::npos) << log;
  EXPECT_NE(log.find("task " + job + "_2 hall_b sedem seed 1: exit 1: pose: error: method 'no-such-method'"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find((bad_run / "stdout.log").string()), std::string::npos) << log;
  EXPECT_NE(log.find((out / "slurm" / "logs" / (job + "_2.log")).string()), std::string::npos) << log;
  EXPECT_NE(readFile(bad_run / "stdout.log").find("no-such-method"), std::string::npos);
  EXPECT_EQ(json::parse(readFile(bad_run / "slurm_status.json"))["exit_code"], 1);
  EXPECT_FALSE(fs::exists(bad_run / "metrics.json"));
  // The rest is aggregated: three runs in the tables, the failure in bench_run.json.
  const json t1 = json::parse(readFile(out / "table1.json")), t2 = json::parse(readFile(out / "table2.json"));
  EXPECT_EQ(t1["scenes"]["hall_a"]["sedem"]["runs"], 1);
  EXPECT_EQ(t1["scenes"]["hall_b"]["sedem"]["runs"], 0);
  EXPECT_EQ(t2["scenes"]["hall_a"]["pose-wo-vp"]["runs"], 1);
  EXPECT_EQ(t2["scenes"]["hall_b"]["pose-wo-vp"]["runs"], 1);
  EXPECT_EQ(json::parse(readFile(out / "bench_run.json"))["failed"].size(), 1u);

  // A rerun (the real binary now) resubmits the failed run only.
  ASSERT_EQ(run(bench(d, out, slurmBackend()), d / "rerun.log"), 0) << readFile(d / "rerun.log");
  EXPECT_NE(readFile(d / "rerun.log").find("(3 already done)"), std::string::npos) << readFile(d / "rerun.log");
  ASSERT_EQ(runList(out).size(), 1u);
  EXPECT_NE(runList(out)[0].find("hall_b/sedem/seed_1"), std::string::npos) << runList(out)[0];
  EXPECT_EQ(json::parse(readFile(out / "table1.json"))["scenes"]["hall_b"]["sedem"]["runs"], 1);
}

TEST_F(SlurmBackend, DryRunPrintsAScriptThatSbatchTestOnlyAccepts) {
  const fs::path d = suiteDir("slurm_dry");
  const fs::path out = d / "out";
  const std::string opts = slurmBackend() +
                           " --dry-run --partition pose --slurm-time 5:00 --slurm-mem 512M --slurm-throttle 3"
                           " --sbatch-arg=--comment=pose-test --sbatch-arg=--cpus-per-task=1"
                           " --slurm-setup 'export POSE_TEST_SETUP=1'";
  const fs::path script = d / "job.sbatch";
  ASSERT_EQ(std::system((bench(d, out, opts) + " > " + script.string() + " 2> " + (d / "dry.err").string()).c_str()),
            0)
      << readFile(d / "dry.err");
  const std::string s = readFile(script);
  EXPECT_EQ(s.rfind("#!/bin/bash\n", 0), 0u) << s;  // stdout is the script alone
  for (const char* line : {"#SBATCH --array=0-3%3\n", "#SBATCH --partition=pose\n", "#SBATCH --time=5:00\n",
                           "#SBATCH --mem=512M\n", "#SBATCH --comment=pose-test\n", "#SBATCH --cpus-per-task=1\n",
                           "export POSE_TEST_SETUP=1\n", "'--method' 'pose-wo-vp'"}) {
    EXPECT_NE(s.find(line), std::string::npos) << line << "\n" << s;
  }
  EXPECT_EQ(s, readFile(out / "slurm" / "job.sbatch"));  // written beside the run list
  EXPECT_EQ(runList(out).size(), 4u);
  EXPECT_FALSE(fs::exists(out / "slurm" / "job.json"));  // nothing submitted
  EXPECT_NE(readFile(d / "dry.err").find("sbatch " + (out / "slurm" / "job.sbatch").string()), std::string::npos);
  EXPECT_EQ(run("sbatch --test-only " + script.string(), d / "test_only.log"), 0) << readFile(d / "test_only.log");
  // And the check can fail: the same script for a partition the cluster lacks is refused.
  std::string other = s;
  other.replace(other.find("--partition=pose"), 16, "--partition=none");
  std::ofstream(d / "other.sbatch") << other;
  EXPECT_NE(run("sbatch --test-only " + (d / "other.sbatch").string(), d / "other.log"), 0) << readFile(d / "other.log");
}

/// The array tasks squeue lists for a job ("<index> <state>" lines).
std::string queued(const std::string& job) {
  std::string out;
  FILE* p = popen(("squeue --noheader --array --jobs=" + job + " --format='%K %t' 2>/dev/null").c_str(), "r");
  if (p == nullptr) return out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, p) != nullptr) out += buf;
  pclose(p);
  return out;
}

TEST_F(SlurmBackend, SigintCancelsTheArray) {
  const fs::path d = suiteDir("slurm_sigint");
  const fs::path out = d / "out";
  // Missions long enough to be cancelled while running.
  std::string cmd = bench(d, out, slurmBackend());
  cmd.replace(cmd.find("--time-limit 30"), 15, "--time-limit 900");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const int fd = open((d / "bench.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 1);
    dup2(fd, 2);
    execl("/bin/sh", "sh", "-c", ("exec " + cmd).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait for the submission, then for a task to run (the cluster may be busy with other tests).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  std::string job;
  while (std::chrono::steady_clock::now() < deadline) {
    if (job.empty() && fs::exists(out / "slurm" / "job.json")) job = jobId(out);
    if (!job.empty() && queued(job).find(" R") != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
  }
  ASSERT_FALSE(job.empty()) << readFile(d / "bench.log");
  ASSERT_NE(queued(job).find(" R"), std::string::npos) << "no task of job " << job << " started in 300 s";
  std::this_thread::sleep_for(std::chrono::seconds(2));
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << readFile(d / "bench.log");
  EXPECT_EQ(WEXITSTATUS(status), 130) << readFile(d / "bench.log");
  const std::string log = readFile(d / "bench.log");
  EXPECT_NE(log.find("cancelled Slurm job " + job + " (scancel)"), std::string::npos) << log;
  EXPECT_EQ(queued(job), "") << "job " << job << " is still queued";
  EXPECT_FALSE(fs::exists(out / "table1.json"));  // nothing aggregated
  // A task that was running wrote its status: killed by SIGTERM (143). One that finished
  // in the two seconds before the signal exited 0 with its metrics (a race, not an error).
  int cancelled = 0;
  for (const std::string& r : kRuns) {
    const fs::path st = out / "runs" / r / "seed_1" / "slurm_status.json";
    if (!fs::exists(st)) continue;
    const int code = json::parse(readFile(st))["exit_code"].get<int>();
    if (code == 0) {
      EXPECT_TRUE(fs::exists(out / "runs" / r / "seed_1" / "metrics.json")) << r << " exited 0 without metrics";
      continue;
    }
    EXPECT_EQ(code, 143) << r;
    ++cancelled;
  }
  EXPECT_GE(cancelled, 1);
}

TEST_F(SlurmBackend, BadOptionsAreNamed) {
  const fs::path d = suiteDir("slurm_options");
  const fs::path out = d / "out";
  EXPECT_EQ(run(bench(d, out, "--partition pose"), d / "a.log"), 1);
  EXPECT_NE(readFile(d / "a.log").find("--partition needs --backend slurm"), std::string::npos) << readFile(d / "a.log");
  EXPECT_EQ(run(bench(d, out, slurmBackend() + " --pose-binary bin/pose"), d / "b.log"), 1);
  EXPECT_NE(readFile(d / "b.log").find("--pose-binary 'bin/pose' must be an absolute path"), std::string::npos)
      << readFile(d / "b.log");
  EXPECT_EQ(run(bench(d, out, slurmBackend() + " --slurm-time '10 min'"), d / "c.log"), 1);
  EXPECT_NE(readFile(d / "c.log").find("--slurm-time '10 min' must be one word"), std::string::npos)
      << readFile(d / "c.log");
  // Slurm's own refusal is passed on: a time limit sbatch cannot read.
  EXPECT_EQ(run(bench(d, out, slurmBackend() + " --slurm-time soon"), d / "e.log"), 1);
  EXPECT_NE(readFile(d / "e.log").find("sbatch refused"), std::string::npos) << readFile(d / "e.log");
  EXPECT_NE(readFile(d / "e.log").find("time"), std::string::npos) << readFile(d / "e.log");
  // No sbatch on PATH: said so, not a crash.
  EXPECT_EQ(run("PATH=/nonexistent " + bench(d, out, slurmBackend()), d / "d.log"), 1);
  EXPECT_NE(readFile(d / "d.log").find("cannot run 'sbatch'"), std::string::npos) << readFile(d / "d.log");
}

}  // namespace
