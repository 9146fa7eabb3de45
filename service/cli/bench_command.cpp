// `pose bench --suite paper`: the paper's experiment (Sec. V-B) as one command — every scene
// × method × seed as a `pose sim` child process (resumable, failures reported and skipped),
// then the aggregation into Tables I–II (pose/eval), the figures and the report.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "pose/core/error.hpp"
#include "pose/eval/suite.hpp"
#include "pose/methods/methods.hpp"

namespace pose::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

struct BenchArgs {
  std::string suite = "paper";
  int runs = 6;
  int jobs = 2;
  std::string out_dir = "out/bench";
  std::vector<std::string> scenes;   // default: warehouse, factory_a, factory_b
  std::vector<std::string> methods;  // default: the seven of Tables I–II
  double time_limit_s = 1200.0;
  double start_jitter_m = 2.0;
  bool no_figures = false;
  bool keep_clouds = false;  // runs skip their PLY/PCD clouds unless asked (~50 MB a warehouse run)
};

struct Job {
  std::string scene, method;
  uint64_t seed;
  fs::path dir;
};

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string lastLineStarting(const fs::path& log, const std::string& prefix) {
  std::ifstream in(log);
  std::string line, found;
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) == 0) found = line;
  }
  return found;
}

/// Starts `pose sim` for a job with stdout/stderr into the run folder.
pid_t spawn(const Job& j, const BenchArgs& a) {
  fs::create_directories(j.dir);
  std::vector<std::string> args = {"pose", "sim", "--scene", j.scene, "--method", j.method, "--seed",
                                   std::to_string(j.seed), "--out", j.dir.string(), "--time-limit",
                                   std::to_string(a.time_limit_s), "--start-jitter", std::to_string(a.start_jitter_m)};
  if (!a.keep_clouds) args.push_back("--no-clouds");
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

std::string fmtDuration(double s) {
  char b[32];
  if (s >= 3600) std::snprintf(b, sizeof b, "%dh%02dm", static_cast<int>(s / 3600), static_cast<int>(s / 60) % 60);
  else std::snprintf(b, sizeof b, "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  return b;
}

int runBench(BenchArgs a) {
  if (a.suite != "paper") throw InvalidArgument("pose bench: --suite '" + a.suite + "' is unknown (paper)");
  if (a.runs < 1) throw InvalidArgument("pose bench: --runs must be >= 1");
  if (a.jobs < 1) throw InvalidArgument("pose bench: --jobs must be >= 1");
  if (a.scenes.empty()) a.scenes = {"warehouse", "factory_a", "factory_b"};
  if (a.methods.empty()) a.methods = {"sedem", "sedem-5dof", "vlm-at-arrival", "pose", "pose-wo-vp", "pose-wo-ps", "pose-wo-aa"};
  const std::vector<std::string> known = methods::plannerMethods();
  for (const std::string& m : a.methods) {
    if (std::find(known.begin(), known.end(), m) == known.end()) {
      throw InvalidArgument("pose bench: method '" + m + "' is not a planner method");
    }
  }
  const fs::path out(a.out_dir);
  fs::create_directories(out / "runs");
  std::vector<Job> todo;
  size_t kept = 0;
  for (const std::string& scene : a.scenes) {
    const std::string scene_name = fs::path(scene).stem().string();
    for (const std::string& method : a.methods) {
      for (int k = 1; k <= a.runs; ++k) {
        Job j{scene, method, static_cast<uint64_t>(k), out / "runs" / scene_name / method / ("seed_" + std::to_string(k))};
        if (fs::exists(j.dir / "metrics.json")) {
          ++kept;  // resumable: a finished run is kept
        } else {
          todo.push_back(j);
        }
      }
    }
  }
  const size_t total = todo.size() + kept;
  std::printf("pose bench: suite %s, %zu scenes x %zu methods x %d seeds = %zu runs (%zu already done), %d at a time, "
              "into %s\n",
              a.suite.c_str(), a.scenes.size(), a.methods.size(), a.runs, total, kept, a.jobs, out.c_str());
  const bool tty = isatty(fileno(stdout)) != 0;
  const auto t0 = Clock::now();
  std::map<pid_t, std::pair<Job, Clock::time_point>> running;
  std::vector<std::string> failures;
  size_t next = 0, done = 0;
  double run_wall_sum = 0.0;
  std::string latest;
  auto progress = [&] {
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    const size_t finished = kept + done;
    const double eta = done > 0 ? elapsed / static_cast<double>(done) * static_cast<double>(todo.size() - done) : 0.0;
    const int width = 24;
    const int filled = total > 0 ? static_cast<int>(width * finished / total) : width;
    std::printf("%s[%s%s] %zu/%zu  elapsed %s  ETA %s  %s%s", tty ? "\r\033[K" : "", std::string(filled, '#').c_str(),
                std::string(width - filled, '.').c_str(), finished, total, fmtDuration(elapsed).c_str(),
                done > 0 ? fmtDuration(eta).c_str() : "--", latest.c_str(), tty ? "" : "\n");
    std::fflush(stdout);
  };
  progress();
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
    ++done;
    run_wall_sum += wall;
    const std::string name = fs::path(j.scene).stem().string() + " " + j.method + " seed " + std::to_string(j.seed);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(j.dir / "metrics.json")) {
      std::string end = lastLineStarting(j.dir / "stdout.log", "end: ");
      latest = "| " + name + ": " + (end.size() > 5 ? end.substr(5) : end);
      if (latest.size() > 110) latest = latest.substr(0, 110) + "...";
    } else {
      const std::string err = lastLineStarting(j.dir / "stdout.log", "pose: ");
      failures.push_back(name + (err.empty() ? " (exit " + std::to_string(WEXITSTATUS(status)) + ")" : ": " + err) +
                         " — see " + (j.dir / "stdout.log").string());
      latest = "| FAILED " + name;
      if (tty) std::printf("\n");
      std::printf("pose bench: run failed: %s\n", failures.back().c_str());
    }
    progress();
  }
  if (tty) std::printf("\n");
  const double wall_s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("pose bench: %zu runs in %s wall (%.0f s per run on average, %d at a time)%s\n", done,
              fmtDuration(wall_s).c_str(), done > 0 ? run_wall_sum / static_cast<double>(done) : 0.0, a.jobs,
              failures.empty() ? "" : (", " + std::to_string(failures.size()) + " failed").c_str());

  // Aggregate every finished run found (this invocation's and earlier ones').
  std::vector<eval::RunRecord> records;
  for (const std::string& scene : a.scenes) {
    for (const std::string& method : a.methods) {
      for (int k = 1; k <= a.runs; ++k) {
        const fs::path m = out / "runs" / fs::path(scene).stem() / method / ("seed_" + std::to_string(k)) / "metrics.json";
        if (fs::exists(m)) records.push_back(eval::loadRun(m.string()));
      }
    }
  }
  if (records.empty()) throw Error("pose bench: no finished run to aggregate");
  const std::string paper_path = std::string(POSE_SOURCE_DIR) + "/bench/paper/paper_results.json";
  const std::string paper_text = readAll(paper_path);
  std::string table1_paper, table2_paper, shop_paper, source;
  if (!paper_text.empty()) {
    const auto p = nlohmann::json::parse(paper_text);
    table1_paper = p["table1"].dump();
    table2_paper = p["table2"].dump();
    shop_paper = p["machine_shop"].dump();
    source = p["source"].get<std::string>();
  }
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
  auto write = [&](const fs::path& p, const std::string& text) {
    std::ofstream f(p);
    if (!(f << text)) throw IoError("pose bench: cannot write '" + p.string() + "'");
  };
  const std::vector<std::string> t1 = subset(eval::table1Methods()), t2 = subset(eval::table2Methods());
  const std::vector<std::string> m1 = {"auc_o", "t_eff_s", "l_eff_m", "n_post", "c_o", "c_s", "tokens_k"};
  const std::vector<std::string> m2 = {"auc_o", "t_eff_s", "n_post", "c_o"};
  write(out / "table1.md", eval::tableMarkdown("Table I: benchmark", scenes, t1, m1, table1_paper, source));
  write(out / "table1.json", eval::tableJson("Table I: benchmark", scenes, t1, m1, table1_paper));
  write(out / "table2.md", eval::tableMarkdown("Table II: ablation", scenes, t2, m2, table2_paper, source));
  write(out / "table2.json", eval::tableJson("Table II: ablation", scenes, t2, m2, table2_paper));
  write(out / "suite.json", eval::suiteJson(scenes, records));
  if (std::find(scene_names.begin(), scene_names.end(), "machine_shop") != scene_names.end()) {
    write(out / "machine_shop.md", eval::singleRunMarkdown("machine_shop", records, shop_paper));
    std::printf("%s\n", readAll(out / "machine_shop.md").c_str());
  }
  {
    std::ostringstream f;
    f << "{\"runs_total\": " << total << ", \"runs_this_call\": " << done << ", \"wall_s_this_call\": " << wall_s
      << ", \"jobs\": " << a.jobs << ", \"failed\": [";
    for (size_t i = 0; i < failures.size(); ++i) f << (i ? ", " : "") << nlohmann::json(failures[i]).dump();
    f << "], \"start_jitter_m\": " << a.start_jitter_m << ", \"time_limit_s\": " << a.time_limit_s << "}\n";
    write(out / "bench_run.json", f.str());
  }
  // The measured part of each table on the terminal (the paper comparison is in the files).
  auto measured = [](const std::string& md) { return md.substr(0, md.find("\n## Beside")); };
  std::printf("%s", measured(readAll(out / "table1.md")).c_str());
  if (!t2.empty()) std::printf("\n%s", measured(readAll(out / "table2.md")).c_str());
  if (!a.no_figures) {
    const std::string cmd = "/usr/bin/python3 '" + std::string(POSE_SOURCE_DIR) + "/bench/scripts/suite_report.py' '" +
                            out.string() + "' '" + paper_path + "'";
    if (std::system(cmd.c_str()) != 0) {
      std::printf("pose bench: figures/report not drawn (needs /usr/bin/python3 with python3-matplotlib); tables are in %s\n",
                  out.c_str());
    }
  }
  std::printf("pose bench: wrote %s/{table1,table2}.{md,json}, suite.json, fig_coverage.png, fig_trajectories.png, "
              "report.html, runs/\n",
              out.c_str());
  return failures.empty() ? 0 : 3;
}

}  // namespace

CommandRunner addBenchCommand(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  CLI::App* cmd = app.add_subcommand("bench", "Run the paper's benchmark suite (Tables I-II, figures, report)");
  cmd->add_option("--suite", a->suite, "suite: paper")->capture_default_str();
  cmd->add_option("--runs", a->runs, "seeds per scene and method (1..N; the same for every method)")->capture_default_str();
  cmd->add_option("--jobs", a->jobs, "missions run at a time")->capture_default_str();
  cmd->add_option("--out", a->out_dir, "output folder (finished runs in it are kept and skipped)")->capture_default_str();
  cmd->add_option("--scenes", a->scenes, "scenes (default warehouse factory_a factory_b; also machine_shop or a scene file)")
      ->delimiter(',');
  cmd->add_option("--methods", a->methods, "methods (default all seven)")->delimiter(',');
  cmd->add_option("--time-limit", a->time_limit_s, "mission time limit (s)")->capture_default_str();
  cmd->add_option("--start-jitter", a->start_jitter_m, "seeded start offset up to this distance (m)")->capture_default_str();
  cmd->add_flag("--no-figures", a->no_figures, "tables only (no matplotlib figures or report)");
  cmd->add_flag("--keep-clouds", a->keep_clouds, "runs also write their PLY/PCD clouds (tens of MB each)");
  return [a] { return runBench(*a); };
}

}  // namespace pose::cli
