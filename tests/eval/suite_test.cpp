// The paper's aggregation (common horizon, held coverage, mean ± std) on hand-made runs, and
// a tiny `pose bench` suite end to end checked against numbers computed here from its
// per-run files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "pose/core/error.hpp"
#include "pose/eval/suite.hpp"

#include "common/test_tmp.hpp"
namespace pose::eval {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path tmpDir(const std::string& name) { return test::freshTmpDir(name); }

/// A run whose C_o rises by `slope` per second up to t_eff, sampled every second to t_end.
fs::path writeRun(const fs::path& dir, const std::string& method, int seed, double t_eff, double t_end, double slope,
                  bool vlm = false) {
  fs::create_directories(dir);
  json j = {{"scene", "hall"}, {"method", method}, {"seed", seed}, {"finished", true}, {"end_reason", "coverage"},
            {"t_eff_s", t_eff}, {"l_eff_m", 10.0 * seed}, {"n_post", seed}, {"c_o", slope * t_eff},
            {"c_s", 0.95}, {"tokens_k", vlm ? 2.0 * seed : 0.0}, {"auc_o_own", 0.0}};
  if (vlm) j["vlm"] = {{"provider", "offline rules (not a model)"}};
  json ts = json::array();
  for (int t = 0; t <= static_cast<int>(t_end); ++t) {
    ts.push_back({{"t", t}, {"c_o", slope * t}, {"c_s", std::min(0.95, 0.1 * t)}, {"dist_m", t}, {"n_post", 0}});
  }
  j["timeseries"] = ts;
  std::ofstream(dir / "metrics.json") << j.dump();
  return dir / "metrics.json";
}

TEST(SuiteAggregation, CommonHorizonHeldCoverageAndSampleStd) {
  const fs::path d = tmpDir("suite_unit");
  std::vector<RunRecord> runs;
  // Method a: C_o = 0.01 t until t_eff 40 (then held at 0.40) and 0.02 t until 20 (held 0.40).
  runs.push_back(loadRun(writeRun(d / "a1", "a", 1, 40, 70, 0.01).string()));
  runs.push_back(loadRun(writeRun(d / "a2", "a", 2, 20, 50, 0.02).string()));
  // Method b: one long run, t_eff 80 (sets T), C_o = 0.005 t.
  runs.push_back(loadRun(writeRun(d / "b1", "b", 1, 80, 110, 0.005, true).string()));
  const SceneSummary s = summarizeScene("hall", runs, {"a", "b"});
  EXPECT_DOUBLE_EQ(s.horizon_s, 80.0);
  // By hand: run a1 = ∫0^40 0.01 t dt + 0.4 · 40 = 8 + 16 = 24 → 24 / 80 = 0.3;
  //          run a2 = ∫0^20 0.02 t dt + 0.4 · 60 = 4 + 24 = 28 → 0.35; b1 = 0.005 · 80² / 2 / 80 = 0.2.
  EXPECT_NEAR(aucOverHorizon(runs[0], 80.0), 0.30, 1e-12);
  EXPECT_NEAR(aucOverHorizon(runs[1], 80.0), 0.35, 1e-12);
  EXPECT_NEAR(aucOverHorizon(runs[2], 80.0), 0.20, 1e-12);
  const MethodSummary* a = s.find("a");
  ASSERT_NE(a, nullptr);
  EXPECT_EQ(a->runs, 2u);
  EXPECT_NEAR(a->auc_o.mean, 0.325, 1e-12);
  EXPECT_NEAR(a->auc_o.std, std::sqrt(2 * 0.025 * 0.025), 1e-12);  // sample std, n − 1
  EXPECT_NEAR(a->t_eff_s.mean, 30.0, 1e-12);
  EXPECT_NEAR(a->t_eff_s.std, std::sqrt(200.0), 1e-12);
  EXPECT_FALSE(a->tokens_k);  // no VLM use: "--"
  ASSERT_TRUE(s.find("b")->tokens_k);
  EXPECT_DOUBLE_EQ(s.find("b")->tokens_k->mean, 2.0);
  // Curves hold each run's t_eff value: at t = 60 both a runs are at 0.40.
  EXPECT_NEAR(a->mean_c_o[60], 0.40, 1e-12);
  EXPECT_NEAR(a->std_c_o[60], 0.0, 1e-12);
  EXPECT_EQ(a->mean_c_o.size(), s.grid_s.size());
  // Tables carry the paper's value beside ours.
  const std::string paper = R"({"hall": {"a": {"auc_o": [0.3, 0.01]}}})";
  const json t = json::parse(tableJson("t", {s}, {"a", "b"}, {"auc_o", "tokens_k"}, paper));
  EXPECT_NEAR(t["scenes"]["hall"]["a"]["auc_o"]["diff"].get<double>(), 0.025, 1e-12);
  EXPECT_TRUE(t["scenes"]["hall"]["a"]["tokens_k"]["mean"].is_null());
  EXPECT_NE(tableMarkdown("t", {s}, {"a", "b"}, {"auc_o"}, paper, "src").find(" / 0.30 (+0.0"), std::string::npos);
}

TEST(SuiteAggregation, BothEndsOfTheRunsInTheirOwnColumns) {
  const fs::path d = tmpDir("suite_ends");
  auto withEnd = [](const fs::path& m, const std::string& reason, double t_s, double c_o) {
    json j = json::parse(std::ifstream(m));
    j["c_o_max"] = 0.9;
    j["c_o_observable"] = 0.5;
    j["completion"] = {{"reached", reason == "exploration_complete"}, {"end_reason", reason}, {"t_s", t_s},
                       {"l_m", 2 * t_s}, {"n_post", 7}, {"c_o", c_o}, {"c_s", 0.97}};
    std::ofstream(m) << j.dump();
    return loadRun(m.string());
  };
  std::vector<RunRecord> runs;
  runs.push_back(withEnd(writeRun(d / "a1", "a", 1, 40, 70, 0.01), "exploration_complete", 100, 0.6));
  runs.push_back(withEnd(writeRun(d / "a2", "a", 2, 20, 50, 0.02), "time_limit", 200, 0.5));
  // A run stopped at the paper's rule measured no completion: its method gets none.
  runs.push_back(withEnd(writeRun(d / "b1", "b", 1, 80, 110, 0.005), "cutoff", 110, 0.4));
  EXPECT_FALSE(runs[2].has_completion);
  const SceneSummary s = summarizeScene("hall", runs, {"a", "b"});
  const MethodSummary* a = s.find("a");
  ASSERT_NE(a, nullptr);
  ASSERT_TRUE(a->done_t_s && a->done_c_o && a->done_share && a->c_o_max);
  EXPECT_DOUBLE_EQ(a->done_t_s->mean, 150.0);
  EXPECT_DOUBLE_EQ(a->done_c_o->mean, 0.55);
  EXPECT_DOUBLE_EQ(a->done_share->mean, 0.5);  // one of two reached its completion
  EXPECT_DOUBLE_EQ(a->c_o_max->mean, 0.9);
  EXPECT_DOUBLE_EQ(a->t_eff_s.mean, 30.0);     // the paper's cutoff as before
  EXPECT_FALSE(s.find("b")->done_t_s);
  const json t = json::parse(tableJson("t", {s}, {"a", "b"}, {"t_eff_s", "done_t_s", "done_c_o"}, ""));
  EXPECT_DOUBLE_EQ(t["scenes"]["hall"]["a"]["done_t_s"]["mean"].get<double>(), 150.0);
  EXPECT_TRUE(t["scenes"]["hall"]["b"]["done_t_s"]["mean"].is_null());
}

TEST(SuiteAggregation, SingleRunsBesideTheRealRobotRun) {
  const fs::path d = tmpDir("suite_shop");
  const fs::path m = writeRun(d / "r", "pose", 1, 200, 230, 0.004);
  json j = json::parse(std::ifstream(m));
  j["scene"] = "machine_shop";
  j["targets"] = {{{"name", "lathe"}, {"coverage_at_end", 0.8}}, {{"name", "saw"}, {"coverage_at_end", 0.3}}};
  std::ofstream(m) << j.dump();
  const std::string md = singleRunMarkdown("machine_shop", {loadRun(m.string())},
                                           R"({"pose": {"t_eff_s": 209.7, "l_eff_m": 44.9, "n_post": 5, "targets_reconstructed": 5}})");
  EXPECT_NE(md.find("| pose seed 1 | 200.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("1 of 2"), std::string::npos) << md;  // the saw is below half its surface
  EXPECT_NE(md.find("| paper (pose, real robot) | 209.7 | 44.9 | 5 |"), std::string::npos) << md;
}

TEST(SuiteAggregation, BadRunFilesAreNamed) {
  const fs::path d = tmpDir("suite_bad");
  std::ofstream(d / "metrics.json") << R"({"scene": "hall", "method": "a"})";
  try {
    (void)loadRun((d / "metrics.json").string());
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("metrics.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'seed'"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)loadRun((d / "none.json").string()), IoError);
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

json withoutCompute(const fs::path& metrics) {
  json j = json::parse(readFile(metrics));
  j.erase("compute");
  return j;
}

// The issue's check: a tiny suite end to end (one scene, two methods, two seeds, a short time
// limit), its tables recomputed here from the per-run files.
TEST(SuiteEndToEnd, TinySuiteTablesMatchTheRunFiles) {
  const fs::path d = tmpDir("suite_tiny");
  std::ofstream(d / "hall.yaml")
      << "name: hall\nsize: [12, 12]\nheight: 5\nstarts: [{x: 2, y: 6}]\nobjects:\n"
         "  - name: tower\n    id: 1\n    class: machine\n    target: true\n    pose: {x: 6, y: 6}\n"
         "    parts:\n      - {name: base, box: [2, 1, 1], at: [0, 0, 0.5]}\n"
         "      - {name: column, box: [0.5, 0.5, 3.5], at: [0.5, 0, 1.75]}\n";
  const fs::path out = d / "suite";
  const std::string cmd = std::string(POSE_BINARY) + " bench --suite paper --scenes " + (d / "hall.yaml").string() +
                          " --methods sedem,pose-wo-vp --runs 2 --jobs 2 --time-limit 120 --out " + out.string() +
                          " > " + (d / "bench.log").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << readFile(d / "bench.log");
  for (const char* f : {"table1.md", "table1.json", "table2.md", "table2.json", "table3.md", "table3.json",
                        "suite.json", "fig_coverage.png",
                        "fig_trajectories.png", "report.html"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f << "\n" << readFile(d / "bench.log");
  }
  // The suite's runs skip the heavy clouds (and do not claim them); metrics.json marks them complete.
  EXPECT_FALSE(fs::exists(out / "runs" / "hall" / "sedem" / "seed_1" / "objects.ply"));
  const std::string run_log = readFile(out / "runs" / "hall" / "sedem" / "seed_1" / "stdout.log");
  EXPECT_EQ(run_log.find("occupied_voxels.ply"), std::string::npos) << run_log;
  EXPECT_TRUE(fs::exists(out / "runs" / "hall" / "sedem" / "seed_1" / "trajectory.json"));
  // By hand from the run files.
  struct R {
    json m;
    double t_eff;
  };
  std::map<std::string, std::vector<R>> runs;
  double T = 0.0;
  for (const char* method : {"sedem", "pose-wo-vp"}) {
    for (int seed : {1, 2}) {
      const json m = json::parse(readFile(out / "runs" / "hall" / method / ("seed_" + std::to_string(seed)) / "metrics.json"));
      runs[method].push_back({m, m["t_eff_s"].get<double>()});
      T = std::max(T, m["t_eff_s"].get<double>());
    }
  }
  const json t1 = json::parse(readFile(out / "table1.json"));
  const json t2 = json::parse(readFile(out / "table2.json"));
  const json t3 = json::parse(readFile(out / "table3.json"));  // both ends, every method
  EXPECT_DOUBLE_EQ(t1["scenes"]["hall"]["horizon_s"].get<double>(), T);
  for (const auto& [method, rs] : runs) {
    std::vector<double> auc, teff, co, done_t, done_co;
    for (const R& r : rs) {
      done_t.push_back(r.m["completion"]["t_s"].get<double>());
      done_co.push_back(r.m["completion"]["c_o"].get<double>());
      // The planner's end comes at most one plateau window before t_eff (the window's start):
      // a planner that ends first stands still until the rule fires.
      EXPECT_GE(done_t.back(), r.t_eff - 30.0 - 1e-9) << method;
      // C_o(t): the sample at or before t, held at its t_eff value; trapezoids on 1 s steps.
      auto at = [&](double t) {
        double v = 0.0;
        for (const json& s : r.m["timeseries"]) {
          if (s["t"].get<double>() <= std::min(t, r.t_eff) + 1e-9) v = s["c_o"].get<double>();
        }
        return v;
      };
      double area = 0.0;
      for (double t = 0.0; t < T - 1e-9; t += 1.0) {
        const double t1s = std::min(t + 1.0, T);
        area += 0.5 * (at(t) + at(t1s)) * (t1s - t);
      }
      auc.push_back(area / T);
      teff.push_back(r.t_eff);
      co.push_back(r.m["c_o"].get<double>());
    }
    auto mean = [](const std::vector<double>& v) { return (v[0] + v[1]) / 2.0; };
    auto sd = [&](const std::vector<double>& v) { return std::abs(v[0] - v[1]) / std::sqrt(2.0); };
    const json& table = method == "sedem" ? t1 : t2;
    const json& row = table["scenes"]["hall"][method];
    EXPECT_EQ(row["runs"].get<int>(), 2);
    EXPECT_NEAR(row["auc_o"]["mean"].get<double>(), mean(auc), 1e-9) << method;
    EXPECT_NEAR(row["auc_o"]["std"].get<double>(), sd(auc), 1e-9) << method;
    EXPECT_NEAR(row["t_eff_s"]["mean"].get<double>(), mean(teff), 1e-9) << method;
    EXPECT_NEAR(row["c_o"]["mean"].get<double>(), mean(co), 1e-9) << method;
    const json& ends = t3["scenes"]["hall"][method];
    EXPECT_NEAR(ends["t_eff_s"]["mean"].get<double>(), mean(teff), 1e-9) << method;
    EXPECT_NEAR(ends["done_t_s"]["mean"].get<double>(), mean(done_t), 1e-9) << method;
    EXPECT_NEAR(ends["done_c_o"]["mean"].get<double>(), mean(done_co), 1e-9) << method;
  }
  // Resumable: a second call keeps all four runs and runs none.
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_NE(readFile(d / "bench.log").find("(4 already done)"), std::string::npos) << readFile(d / "bench.log");
  // Determinism: rerunning one run gives the same metrics.json (wall-clock figures aside).
  const fs::path again = d / "again";
  const std::string rerun = std::string(POSE_BINARY) + " sim --scene " + (d / "hall.yaml").string() +
                            " --method pose-wo-vp --seed 2 --time-limit 120 --start-jitter 2 --out " + again.string() +
                            " > /dev/null 2>&1";
  ASSERT_EQ(std::system(rerun.c_str()), 0);
  EXPECT_EQ(withoutCompute(again / "metrics.json"), withoutCompute(out / "runs" / "hall" / "pose-wo-vp" / "seed_2" / "metrics.json"));
}

// Options under which a mission would not end, or a suite not start (10^8 seeds planned up
// front), are refused up front, naming the field: by `pose bench` before any run starts, by
// `pose sim` before the ground truth.
TEST(SuiteEndToEnd, AMissionThatWouldNotEndIsRefusedBeforeAnyRun) {
  const fs::path d = tmpDir("suite_refused");
  const std::string bench = std::string(POSE_BINARY) + " bench --scenes factory_a --methods sedem --runs 1 " +
                            "--time-limit 1e300 --out " + (d / "suite").string() + " > " + (d / "bench.log").string() +
                            " 2>&1";
  EXPECT_NE(std::system(bench.c_str()), 0);
  EXPECT_NE(readFile(d / "bench.log").find("pose bench: MissionOptions: time_limit_s"), std::string::npos)
      << readFile(d / "bench.log");
  EXPECT_FALSE(fs::exists(d / "suite" / "runs"));
  const std::string many = std::string(POSE_BINARY) + " bench --scenes factory_a --methods sedem --runs 100000000 " +
                           "--out " + (d / "many").string() + " > " + (d / "many.log").string() + " 2>&1";
  EXPECT_NE(std::system(many.c_str()), 0);
  EXPECT_NE(readFile(d / "many.log").find("--runs 100000000 must lie in [1, 1000]"), std::string::npos)
      << readFile(d / "many.log");
  const std::string sim = std::string(POSE_BINARY) + " sim --scene factory_a --method sedem --scan-rate 1e9 --out " +
                          (d / "sim").string() + " > " + (d / "sim.log").string() + " 2>&1";
  EXPECT_NE(std::system(sim.c_str()), 0);
  const std::string log = readFile(d / "sim.log");
  EXPECT_NE(log.find("parameter 'lidar.scan_rate_hz' (command line) = 1e+09 must lie in [0.01, 100]"), std::string::npos) << log;
  EXPECT_EQ(log.find("ground truth:"), std::string::npos) << log;
}

}  // namespace
}  // namespace pose::eval
