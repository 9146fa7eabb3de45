// `pose bench --suite paper`: the paper's experiment (Sec. V-B) as one command — every scene
// × method × seed as a `pose sim` child process (resumable, failures reported and skipped),
// then the aggregation into Tables I–II (pose/eval), the figures and the report.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/bench_suite.hpp"
#include "cli/commands.hpp"
#include "pose/core/error.hpp"
#include "pose/eval/suite.hpp"
#include "pose/methods/registry.hpp"
#include "pose/sim/mission.hpp"

namespace pose::cli {
namespace {

namespace fs = std::filesystem;

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void writeFile(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  if (!(f << text)) throw IoError("pose bench: cannot write '" + p.string() + "'");
}

fs::path runDir(const BenchArgs& a, const std::string& scene, const std::string& method, int seed) {
  return fs::path(a.out_dir) / "runs" / fs::path(scene).stem() / method / ("seed_" + std::to_string(seed));
}

/// The paper's published values (bench/paper/paper_results.json), empty when missing.
struct PaperValues {
  std::string table1, table2, machine_shop, source;
  std::string path;
};

PaperValues paperValues() {
  PaperValues p;
  p.path = std::string(POSE_SOURCE_DIR) + "/bench/paper/paper_results.json";
  const std::string text = readAll(p.path);
  if (text.empty()) return p;
  const auto j = nlohmann::json::parse(text);
  p.table1 = j["table1"].dump();
  p.table2 = j["table2"].dump();
  p.machine_shop = j["machine_shop"].dump();
  p.source = j["source"].get<std::string>();
  return p;
}

/// Every finished run of the suite's jobs (this invocation's and earlier ones').
std::vector<eval::RunRecord> finishedRuns(const BenchArgs& a) {
  std::vector<eval::RunRecord> records;
  for (const std::string& scene : a.scenes) {
    for (const std::string& method : a.methods) {
      for (int k = 1; k <= a.runs; ++k) {
        const fs::path m = runDir(a, scene, method, k) / "metrics.json";
        if (fs::exists(m)) records.push_back(eval::loadRun(m.string()));
      }
    }
  }
  return records;
}

/// Tables I–II (the methods of each that the suite ran), suite.json and machine_shop.md.
/// False when the suite ran none of Table II's methods.
bool writeTables(const BenchArgs& a, const std::vector<eval::RunRecord>& records, const PaperValues& paper) {
  const fs::path out(a.out_dir);
  std::vector<eval::SceneSummary> scenes;  // in the order asked, by the name the runs report
  std::vector<std::string> scene_names;
  for (const auto& r : records) {
    if (std::find(scene_names.begin(), scene_names.end(), r.scene) == scene_names.end()) scene_names.push_back(r.scene);
  }
  for (const std::string& name : scene_names) scenes.push_back(eval::summarizeScene(name, records, a.methods));
  auto subset = [&](const std::vector<std::string>& wanted) {
    std::vector<std::string> out_m;
    for (const std::string& m : wanted) {
      if (std::find(a.methods.begin(), a.methods.end(), m) != a.methods.end()) out_m.push_back(m);
    }
    return out_m;
  };
  const std::vector<std::string> t1 = subset(eval::table1Methods()), t2 = subset(eval::table2Methods());
  const std::vector<std::string> m1 = {"auc_o", "t_eff_s", "l_eff_m", "n_post", "c_o", "c_s", "tokens_k",
                                       "c_o_max", "c_o_obs"};
  const std::vector<std::string> m2 = {"auc_o", "t_eff_s", "n_post", "c_o", "c_o_max", "c_o_obs"};
  // Both ends of every method's runs: the paper's cutoff (as in Tables I-II) beside the
  // planner's own completion.
  const std::vector<std::string> m3 = {"t_eff_s", "done_t_s", "l_eff_m", "done_l_m", "n_post", "done_n_post",
                                       "c_o", "done_c_o", "c_o_max", "done_share"};
  writeFile(out / "table3.md", eval::tableMarkdown("Table III: the paper's cutoff and the planner's completion",
                                                   scenes, a.methods, m3, "", ""));
  writeFile(out / "table3.json", eval::tableJson("Table III: the paper's cutoff and the planner's completion",
                                                 scenes, a.methods, m3, ""));
  writeFile(out / "table1.md", eval::tableMarkdown("Table I: benchmark", scenes, t1, m1, paper.table1, paper.source));
  writeFile(out / "table1.json", eval::tableJson("Table I: benchmark", scenes, t1, m1, paper.table1));
  writeFile(out / "table2.md", eval::tableMarkdown("Table II: ablation", scenes, t2, m2, paper.table2, paper.source));
  writeFile(out / "table2.json", eval::tableJson("Table II: ablation", scenes, t2, m2, paper.table2));
  writeFile(out / "suite.json", eval::suiteJson(scenes, records));
  if (std::find(scene_names.begin(), scene_names.end(), "machine_shop") != scene_names.end()) {
    writeFile(out / "machine_shop.md", eval::singleRunMarkdown("machine_shop", records, paper.machine_shop));
    std::printf("%s\n", readAll(out / "machine_shop.md").c_str());
  }
  return !t2.empty();
}

void writeRunSummary(const BenchArgs& a, const BackendResult& b, size_t total) {
  std::ostringstream f;
  f << "{\"runs_total\": " << total << ", \"runs_this_call\": " << b.ran << ", \"wall_s_this_call\": " << b.wall_s
    << ", \"backend\": \"" << a.backend << "\", \"jobs\": " << a.jobs << ", \"failed\": [";
  for (size_t i = 0; i < b.failures.size(); ++i) f << (i ? ", " : "") << nlohmann::json(b.failures[i]).dump();
  f << "], \"start_jitter_m\": " << a.start_jitter_m << ", \"time_limit_s\": " << a.time_limit_s << "}\n";
  writeFile(fs::path(a.out_dir) / "bench_run.json", f.str());
}

/// Fills the default scenes and methods and checks the arguments.
constexpr int kMaxRuns = 1000;  ///< seeds per scene and method

BenchArgs validated(BenchArgs a) {
  if (a.suite != "paper") throw InvalidArgument("pose bench: --suite '" + a.suite + "' is unknown (paper)");
  // Every run is planned up front (a job, a folder looked up): 10^8 seeds took gigabytes
  // before the first ran. The paper's suite has six.
  if (a.runs < 1 || a.runs > kMaxRuns) {
    throw InvalidArgument("pose bench: --runs " + std::to_string(a.runs) + " must lie in [1, " +
                          std::to_string(kMaxRuns) + "]");
  }
  if (a.jobs < 1) throw InvalidArgument("pose bench: --jobs must be >= 1");
  if (a.scenes.empty()) a.scenes = {"warehouse", "factory_a", "factory_b"};
  if (a.methods.empty()) a.methods = methods::methodNames();
  for (const std::string& m : a.methods) {
    try {
      (void)methods::methodSpec(m);
    } catch (const InvalidArgument& e) {
      throw InvalidArgument(std::string("pose bench: ") + e.what());
    }
  }
  sim::MissionOptions mission;  // the mission options every run is given: refused here, not run by run
  mission.time_limit_s = a.time_limit_s;
  mission.start_jitter_m = a.start_jitter_m;
  try {
    mission.validate();
  } catch (const InvalidArgument& e) {
    throw InvalidArgument(std::string("pose bench: ") + e.what());
  }
  if (!a.params_file.empty()) a.params_file = fs::absolute(a.params_file).string();
  validateBackendOptions(a);
  return a;
}

int runBench(const BenchArgs& given) {
  const BenchArgs a = validated(given);
  fs::create_directories(fs::path(a.out_dir) / "runs");
  std::vector<Job> todo, done;
  planJobs(a, &todo, &done);
  const size_t total = todo.size() + done.size();
  const bool slurm = a.backend == "slurm";
  std::fprintf(a.slurm.dry_run ? stderr : stdout,  // a dry run's stdout is the sbatch script alone
               "pose bench: suite %s, %zu scenes x %zu methods x %d seeds = %zu runs (%zu already done), %s, into %s\n",
               a.suite.c_str(), a.scenes.size(), a.methods.size(), a.runs, total, done.size(),
               slurm ? "on Slurm" : (std::to_string(a.jobs) + " at a time").c_str(), a.out_dir.c_str());
  const BackendResult backend = slurm ? runSlurm(todo, done.size(), a) : runLocal(todo, done.size(), a);
  if (backend.outcome == BackendOutcome::kDryRun) return 0;
  if (backend.outcome == BackendOutcome::kInterrupted) return 130;
  aggregateSuite(a, backend, total);
  return backend.failures.empty() ? 0 : 3;
}

}  // namespace

void planJobs(const BenchArgs& a, std::vector<Job>* todo, std::vector<Job>* done) {
  for (const std::string& scene : a.scenes) {
    for (const std::string& method : a.methods) {
      for (int k = 1; k <= a.runs; ++k) {
        Job j{scene, method, static_cast<uint64_t>(k), runDir(a, scene, method, k)};
        (fs::exists(j.dir / "metrics.json") ? done : todo)->push_back(j);  // resumable: a finished run is kept
      }
    }
  }
}

std::vector<std::string> jobArguments(const Job& j, const BenchArgs& a) {
  std::vector<std::string> args = {"sim", "--scene", j.scene, "--method", j.method, "--seed", std::to_string(j.seed),
                                   "--out", j.dir.string(), "--time-limit", std::to_string(a.time_limit_s),
                                   "--start-jitter", std::to_string(a.start_jitter_m)};
  if (!a.keep_clouds) args.push_back("--no-clouds");
  if (a.stop_at_cutoff) args.push_back("--stop-at-cutoff");
  if (!a.params_file.empty()) {
    args.push_back("--params");
    args.push_back(a.params_file);
  }
  return args;
}

void aggregateSuite(const BenchArgs& a, const BackendResult& backend, size_t total) {
  const fs::path out(a.out_dir);
  const std::vector<eval::RunRecord> records = finishedRuns(a);
  if (records.empty()) throw Error("pose bench: no finished run to aggregate");
  const PaperValues paper = paperValues();
  const bool table2 = writeTables(a, records, paper);
  writeRunSummary(a, backend, total);
  // The measured part of each table on the terminal (the paper comparison is in the files).
  auto measured = [](const std::string& md) { return md.substr(0, md.find("\n## Beside")); };
  std::printf("%s", measured(readAll(out / "table1.md")).c_str());
  if (table2) std::printf("\n%s", measured(readAll(out / "table2.md")).c_str());
  std::printf("\n%s", readAll(out / "table3.md").c_str());
  if (!a.no_figures) {
    const std::string cmd = "/usr/bin/python3 '" + std::string(POSE_SOURCE_DIR) + "/bench/scripts/suite_report.py' '" +
                            out.string() + "' '" + paper.path + "'";
    if (std::system(cmd.c_str()) != 0) {
      std::printf("pose bench: figures/report not drawn (needs /usr/bin/python3 with python3-matplotlib); tables are in %s\n",
                  out.c_str());
    }
  }
  std::printf("pose bench: wrote %s/{table1,table2,table3}.{md,json}, suite.json, fig_coverage.png, fig_trajectories.png, "
              "report.html, runs/\n",
              out.c_str());
}

CommandRunner addBenchCommand(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench", "Run the paper's benchmark suite (Tables I-II, figures, report)");
  cmd->add_option("--suite", a->suite, "suite: paper")->capture_default_str();
  cmd->add_option("--runs", a->runs, "seeds per scene and method (1..N; the same for every method)")->capture_default_str();
  cmd->add_option("--jobs", a->jobs, "missions run at a time (local backend)")->capture_default_str();
  cmd->add_option("--out", a->out_dir, "output folder (finished runs in it are kept and skipped)")->capture_default_str();
  cmd->add_option("--scenes", a->scenes, "scenes (default warehouse factory_a factory_b; also machine_shop or a scene file)")
      ->delimiter(',');
  cmd->add_option("--methods", a->methods, "methods (default all seven: " + methods::methodList() + ")")
      ->delimiter(',');
  cmd->add_option("--params", a->params_file, "parameter file passed to every run (pose sim --params)");
  cmd->add_option("--time-limit", a->time_limit_s, "mission time limit (s)")->capture_default_str();
  cmd->add_option("--start-jitter", a->start_jitter_m, "seeded start offset up to this distance (m)")->capture_default_str();
  cmd->add_flag("--no-figures", a->no_figures, "tables only (no matplotlib figures or report)");
  cmd->add_flag("--keep-clouds", a->keep_clouds, "runs also write their PLY/PCD clouds (tens of MB each)");
  cmd->add_flag("--stop-at-cutoff", a->stop_at_cutoff,
                "runs end at the paper's termination rule (faster; the tables' paper metrics are the same, the "
                "planner's completion is then not measured)");
  addBackendOptions(cmd, a.get());
  return [a] { return runBench(*a); };
}

}  // namespace pose::cli
