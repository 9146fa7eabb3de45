#pragma once
/// The paper's aggregation of benchmark runs (POSE Sec. V-B; DESIGN.md §6): per scene a
/// common horizon T = the longest effective time t_eff among all runs of all methods there;
/// AUC_o of a run = (1/T)∫₀ᵀ C_o(t) dt with the run held at its coverage at t_eff after it;
/// per method mean ± std (sample standard deviation, n − 1) over the valid runs, timeouts
/// included; coverage curves as mean ± std on a 1 s grid over [0, T]. The inputs are the
/// per-run metrics.json files the simulator writes.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace pose::eval {

/// What the aggregation reads of one run's metrics.json.
struct RunRecord {
  std::string scene, method, dir;
  uint64_t seed = 0;
  bool finished = false;
  std::string end_reason;
  double t_eff_s = 0.0, l_eff_m = 0.0, c_o = 0.0, c_s = 0.0, tokens_k = 0.0;
  int n_post = 0;
  bool uses_vlm = false;                 ///< metrics.json has a "vlm" block
  /// The scene's bound and C_o of the observable surface (NaN in runs written before them).
  double c_o_max = 0.0, c_o_observable = 0.0;
  /// The planner's own end (metrics.json "completion"; has_completion false in runs written
  /// before it and in runs stopped at the paper's rule, completion.end_reason "cutoff").
  bool has_completion = false, completion_reached = false;
  double done_t_s = 0.0, done_l_m = 0.0, done_c_o = 0.0, done_c_s = 0.0;
  int done_n_post = 0;
  std::vector<double> t_s, c_o_t, c_s_t;  ///< the time series
  std::vector<std::pair<std::string, double>> target_coverage;  ///< per target, when the run stopped
  /// C_o or C_s at time t: the sample at or before t up to t_eff, held at the t_eff value after.
  double objectCoverageAt(double t) const;
  double sceneCoverageAt(double t) const;
};

/// Reads a run; throws FormatError naming the file and the missing or malformed field,
/// IoError when it cannot be read.
RunRecord loadRun(const std::string& metrics_json_path);

/// (1/T)∫₀ᵀ C_o dt by the trapezoid rule on a 1 s grid (T > 0), C_o held after t_eff.
double aucOverHorizon(const RunRecord& run, double horizon_s);

struct Stat {
  double mean = 0.0, std = 0.0;
  size_t n = 0;
};
Stat stat(const std::vector<double>& values);

struct MethodSummary {
  std::string method;
  size_t runs = 0, finished = 0;
  Stat auc_o, t_eff_s, l_eff_m, n_post, c_o, c_s;
  std::optional<Stat> tokens_k;  ///< methods without VLM use: none ("--")
  std::optional<Stat> c_o_max, c_o_obs;  ///< none when a run predates them
  /// The planner's completion over all runs (reached or at the limit): share reached, time,
  /// distance, postures, C_o, C_s; none when a run predates it.
  std::optional<Stat> done_share, done_t_s, done_l_m, done_n_post, done_c_o, done_c_s;
  std::vector<double> mean_c_o, std_c_o, mean_c_s, std_c_s;  ///< on the scene's 1 s grid
  std::string median_run_dir;    ///< the run of median final C_o (lower median for even n)
  std::vector<uint64_t> seeds;
};

struct SceneSummary {
  std::string scene;
  double horizon_s = 0.0;  ///< T
  std::vector<double> grid_s;
  std::vector<MethodSummary> methods;  ///< in the order asked
  const MethodSummary* find(const std::string& method) const;
};

/// Summarises the runs of one scene for `methods` (runs of other methods still count for T).
/// Throws InvalidArgument when there is no run at all.
SceneSummary summarizeScene(const std::string& scene, const std::vector<RunRecord>& runs,
                            const std::vector<std::string>& methods);

/// The paper's two tables.
const std::vector<std::string>& table1Methods();  ///< sedem, sedem-5dof, vlm-at-arrival, pose
const std::vector<std::string>& table2Methods();  ///< pose, pose-wo-vp, pose-wo-ps, pose-wo-aa
/// Metric keys tableMarkdown/tableJson know: auc_o, t_eff_s, l_eff_m, n_post, c_o, c_s,
/// tokens_k (the paper's), c_o_max, c_o_obs (the bound, C_o of the observable surface) and
/// done_share, done_t_s, done_l_m, done_n_post, done_c_o, done_c_s (the planner's completion).

/// A table as Markdown: our values (mean ± std per method and scene), then beside the paper's
/// (`paper_json`: the paper data file's table object, may be empty) with the differences.
std::string tableMarkdown(const std::string& title, const std::vector<SceneSummary>& scenes,
                          const std::vector<std::string>& methods, const std::vector<std::string>& metrics,
                          const std::string& paper_json, const std::string& paper_source);
/// The same as JSON: {"title", "metrics", "scenes": {scene: {method: {metric: {mean, std, n,
/// paper: [mean, std] | null, diff: mean − paper mean | null}}}}}.
std::string tableJson(const std::string& title, const std::vector<SceneSummary>& scenes,
                      const std::vector<std::string>& methods, const std::vector<std::string>& metrics,
                      const std::string& paper_json);
/// Single runs against a single-run reference (the paper's machine-shop run: t_eff, L_eff,
/// N_post, targets reconstructed): one row per run of `scene`; a target counts as
/// reconstructed when at least `reconstructed_share` of its surface S_o* was.
std::string singleRunMarkdown(const std::string& scene, const std::vector<RunRecord>& runs,
                              const std::string& paper_entry_json, double reconstructed_share = 0.5);

/// Every scene with its curves, horizon and per-run records (for the figures and the report).
std::string suiteJson(const std::vector<SceneSummary>& scenes, const std::vector<RunRecord>& runs);

}  // namespace pose::eval
