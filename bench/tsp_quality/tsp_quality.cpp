// Tour-solver quality report (markdown tables for docs/benchmarks.md):
//  - TSPLIB: gap to the proven optimum at each deadline, over several seeds;
//  - time to target: how long until a tour within --target-pct of the optimum;
//  - random open instances (Euclidean and asymmetric): a short run against a long one;
//  - the planner corpus (bench/data/planner_tsp_corpus.txt): the planner's budget, and other
//    iteration budgets, against a long solve of the same matrix and warm start.
//
//   build/bin/pose_tsp_quality --tsplib ../shared/data/tsplib [--time-ms 50,10] [--seeds 3]
//       [--corpus bench/data/planner_tsp_corpus.txt] [--sections tsplib,target,random,corpus]
#include <CLI/CLI.hpp>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "pose/core/error.hpp"
#include "pose/core/random.hpp"
#include "pose/planning/tsp/tsp_corpus.hpp"
#include "pose/planning/tsp/tsp_solver.hpp"
#include "pose/planning/tsp/tsplib.hpp"

namespace {

using pose::planning::CostMatrix;
using pose::planning::TourEnds;
using pose::planning::TspOptions;
using pose::planning::TspResult;
using pose::planning::solveTsp;
using pose::planning::solveTspExact;

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Instance {
  std::string name;
  double optimum;
  CostMatrix costs;
};

std::vector<Instance> readInstances(const std::string& dir) {
  const std::string path = dir + "/OPTIMA.txt";
  std::ifstream in(path);
  if (!in) throw pose::IoError("cannot open '" + path + "'");
  std::vector<Instance> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    Instance inst;
    if (!(fields >> inst.name >> inst.optimum)) continue;
    inst.costs = pose::planning::readTsplib(dir + "/" + inst.name + ".tsp").costs;
    out.push_back(std::move(inst));
  }
  return out;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(at)), hi = static_cast<size_t>(std::ceil(at));
  if (lo == hi || !std::isfinite(v[hi])) return v[hi];  // (inf: "not reached")
  return v[lo] + (v[hi] - v[lo]) * (at - static_cast<double>(lo));
}

double mean(const std::vector<double>& v) {
  return v.empty() ? NAN : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double gapPercent(double cost, double reference) { return 100.0 * (cost - reference) / reference; }

/// CPU time of this thread (ms): unlike wall time, not inflated when the machine is busy.
double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

/// Closed tours at one deadline, seeds 1..seeds: per instance the mean and worst gap.
void tsplibTable(const std::vector<Instance>& instances, double time_ms, int seeds) {
  std::printf("TSPLIB, closed tours, %g ms deadline, seeds 1..%d, one thread\n\n", time_ms, seeds);
  std::printf("| instance | n | optimum | best | mean gap %% | worst gap %% | kicks (mean) | CPU ms (mean) |\n"
              "|---|---:|---:|---:|---:|---:|---:|---:|\n");
  std::vector<double> all_gaps, instance_means, cpu_all;
  for (const Instance& inst : instances) {
    std::vector<double> gaps;
    double best = kInf, kicks = 0.0, cpu = 0.0;
    for (int seed = 1; seed <= seeds; ++seed) {
      const double cpu0 = threadCpuMs();
      const TspResult r = solveTsp(inst.costs, TourEnds::closed(0),
                                   {.time_limit_ms = time_ms, .seed = static_cast<uint64_t>(seed)});
      cpu += (threadCpuMs() - cpu0) / seeds;
      gaps.push_back(gapPercent(r.cost, inst.optimum));
      best = std::min(best, r.cost);
      kicks += static_cast<double>(r.iterations) / seeds;
    }
    all_gaps.insert(all_gaps.end(), gaps.begin(), gaps.end());
    instance_means.push_back(mean(gaps));
    cpu_all.push_back(cpu);
    std::printf("| %s | %d | %.0f | %.0f | %.3f | %.3f | %.0f | %.1f |\n", inst.name.c_str(), inst.costs.size(),
                inst.optimum, best, mean(gaps), *std::max_element(gaps.begin(), gaps.end()), kicks, cpu);
  }
  std::printf("\nat %g ms: mean gap %.3f %% (runs), median of instance means %.3f %%, worst run %.3f %%, "
              "%zu instances x %d seeds; the runs got %.0f %% of a CPU on average\n\n",
              time_ms, mean(all_gaps), quantile(instance_means, 0.5),
              *std::max_element(all_gaps.begin(), all_gaps.end()), instances.size(), seeds,
              100.0 * mean(cpu_all) / time_ms);
}

/// Time until the best tour is within target_pct of the optimum (capped), per instance the
/// median over the seeds; reported with the median over instances.
void timeToTarget(const std::vector<Instance>& instances, double target_pct, double cap_ms, int seeds) {
  std::printf("Time to a tour within %g %% of the optimum (cap %g ms), median of seeds 1..%d\n\n",
              target_pct, cap_ms, seeds);
  std::printf("| instance | n | ms to target | CPU ms to target | reached |\n|---|---:|---:|---:|---:|\n");
  std::vector<double> medians, cpu_medians;
  for (const Instance& inst : instances) {
    std::vector<double> times, cpu_times;
    int reached = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      const double cpu0 = threadCpuMs();
      const TspResult r = solveTsp(inst.costs, TourEnds::closed(0),
                                   {.time_limit_ms = cap_ms, .seed = static_cast<uint64_t>(seed),
                                    .target_cost = inst.optimum * (1.0 + target_pct / 100.0)});
      const double cpu = threadCpuMs() - cpu0;
      const bool ok = gapPercent(r.cost, inst.optimum) <= target_pct + 1e-12;
      reached += ok ? 1 : 0;
      times.push_back(ok ? r.elapsed_ms : kInf);
      cpu_times.push_back(ok ? cpu : kInf);
    }
    medians.push_back(quantile(times, 0.5));
    cpu_medians.push_back(quantile(cpu_times, 0.5));
    std::printf("| %s | %d | %.1f | %.1f | %d/%d |\n", inst.name.c_str(), inst.costs.size(), medians.back(),
                cpu_medians.back(), reached, seeds);
  }
  std::printf("\nmedian over instances: %.1f ms (%.1f ms of CPU) to within %g %%\n\n", quantile(medians, 0.5),
              quantile(cpu_medians, 0.5), target_pct);
}

/// Random instance in a 100 × 100 square; asymmetric adds a per-pair turning cost in [0, 30).
CostMatrix randomInstance(int n, bool asymmetric, uint64_t seed) {
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = 100.0 * pose::uniformFromCounter(seed, 0, static_cast<uint64_t>(i));
    y[i] = 100.0 * pose::uniformFromCounter(seed, 1, static_cast<uint64_t>(i));
  }
  return CostMatrix::fromFunction(n, [&](int i, int j) {
    const double turn =
        asymmetric ? 30.0 * pose::uniformFromCounter(seed, 2, static_cast<uint64_t>(i * n + j)) : 0.0;
    return std::hypot(x[i] - x[j], y[i] - y[j]) + turn;
  });
}

void randomTable(double time_ms, double reference_s, int seeds) {
  std::printf("Random open instances: %g ms runs (seeds 1..%d) vs the best of a %g s run (seed 99)\n\n",
              time_ms, seeds, reference_s);
  std::printf("| instance | n | reference | mean of %g ms runs | mean gap %% | worst gap %% | CPU ms (mean) |\n"
              "|---|---:|---:|---:|---:|---:|---:|\n", time_ms);
  for (int n : {100, 200}) {
    for (bool asymmetric : {false, true}) {
      const CostMatrix c = randomInstance(n, asymmetric, static_cast<uint64_t>(n) + asymmetric);
      const TourEnds ends = TourEnds::openFrom(0);
      double reference = solveTsp(c, ends, {.time_limit_ms = reference_s * 1000.0, .seed = 99}).cost;
      std::vector<double> costs;
      double cpu = 0.0;
      for (int seed = 1; seed <= seeds; ++seed) {
        const double cpu0 = threadCpuMs();
        costs.push_back(solveTsp(c, ends, {.time_limit_ms = time_ms, .seed = static_cast<uint64_t>(seed)}).cost);
        cpu += (threadCpuMs() - cpu0) / seeds;
      }
      reference = std::min(reference, *std::min_element(costs.begin(), costs.end()));
      std::vector<double> gaps;
      for (double cost : costs) gaps.push_back(gapPercent(cost, reference));
      std::printf("| %s open %d | %d | %.2f | %.2f | %.3f | %.3f | %.1f |\n", asymmetric ? "asymmetric" : "euclidean",
                  n, n, reference, mean(costs), mean(gaps), *std::max_element(gaps.begin(), gaps.end()), cpu);
    }
  }
  std::printf("\n");
}

/// The planner corpus: every budget (iterations, the planner's seed and warm start) against
/// the best of a reference_ms solve from the same warm start and the budget runs.
void corpusTable(const std::string& path, const std::vector<int64_t>& budgets, double reference_ms) {
  const std::vector<pose::planning::TspProblem> corpus = pose::planning::readTspCorpus(path);
  std::vector<const pose::planning::TspProblem*> heuristic;
  for (const auto& p : corpus)
    if (p.costs.size() > TspOptions{}.exact_max_nodes) heuristic.push_back(&p);
  std::vector<int> sizes;
  for (const auto* p : heuristic) sizes.push_back(p->costs.size());
  std::sort(sizes.begin(), sizes.end());
  std::printf("Planner corpus %s: %zu problems, %zu above the exact-solver size (n %d..%d, median %d); "
              "gaps vs the best of a %g ms solve and all budget runs\n\n",
              path.c_str(), corpus.size(), heuristic.size(), sizes.empty() ? 0 : sizes.front(),
              sizes.empty() ? 0 : sizes.back(), sizes.empty() ? 0 : sizes[sizes.size() / 2], reference_ms);
  std::vector<double> reference;
  std::vector<std::vector<double>> costs(budgets.size()), times(budgets.size()), cpu(budgets.size());
  int exact_checked = 0, exact_equal = 0;
  for (const auto* p : heuristic) {
    const TspOptions base{.seed = p->seed, .warm_start = p->warm_start};
    TspOptions long_run = base;
    long_run.time_limit_ms = reference_ms;
    double best = solveTsp(p->costs, p->ends, long_run).cost;
    for (size_t b = 0; b < budgets.size(); ++b) {
      TspOptions o = base;
      o.time_limit_ms = kInf;
      o.max_iterations = budgets[b];
      const double cpu0 = threadCpuMs();
      const TspResult r = solveTsp(p->costs, p->ends, o);
      cpu[b].push_back(threadCpuMs() - cpu0);
      costs[b].push_back(r.cost);
      times[b].push_back(r.elapsed_ms);
      best = std::min(best, r.cost);
    }
    if (p->costs.size() <= pose::planning::kMaxExactNodes) {  // is the reference optimal?
      ++exact_checked;
      exact_equal += solveTspExact(p->costs, p->ends).cost >= best - 1e-9 * best ? 1 : 0;
    }
    reference.push_back(best);
  }
  std::printf("The reference is the Held–Karp optimum for %d of the %d problems with n <= %d.\n\n", exact_equal,
              exact_checked, pose::planning::kMaxExactNodes);
  std::printf("| iterations | median gap %% | mean gap %% | p95 gap %% | worst gap %% | at reference | "
              "median ms | p95 ms | max ms | median CPU ms | p95 CPU ms | max CPU ms |\n"
              "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (size_t b = 0; b < budgets.size(); ++b) {
    std::vector<double> gaps;
    int exact = 0;
    for (size_t k = 0; k < reference.size(); ++k) {
      gaps.push_back(gapPercent(costs[b][k], reference[k]));
      exact += gaps.back() <= 1e-9 ? 1 : 0;
    }
    std::printf("| %lld | %.3f | %.3f | %.3f | %.3f | %d/%zu | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |\n",
                static_cast<long long>(budgets[b]), quantile(gaps, 0.5), mean(gaps), quantile(gaps, 0.95),
                gaps.empty() ? NAN : *std::max_element(gaps.begin(), gaps.end()), exact, gaps.size(),
                quantile(times[b], 0.5), quantile(times[b], 0.95),
                times[b].empty() ? NAN : *std::max_element(times[b].begin(), times[b].end()),
                quantile(cpu[b], 0.5), quantile(cpu[b], 0.95),
                cpu[b].empty() ? NAN : *std::max_element(cpu[b].begin(), cpu[b].end()));
  }
  std::printf("\n");
}

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Tour-solver quality report"};
  std::string dir, corpus, sections = "tsplib,target,random,corpus", time_list = "50,10", budget_list = "0,25,50,100,200,400";
  double random_time_ms = 10.0, reference_s = 10.0, target_pct = 0.1, target_cap_ms = 1000.0, corpus_reference_ms = 1000.0;
  int seeds = 3;
  app.add_option("--tsplib", dir, "folder with *.tsp and OPTIMA.txt");
  app.add_option("--corpus", corpus, "planner corpus (POSE-TSP-CORPUS file)");
  app.add_option("--sections", sections, "comma list of tsplib, target, random, corpus")->capture_default_str();
  app.add_option("--time-ms", time_list, "TSPLIB deadlines (comma list)")->capture_default_str();
  app.add_option("--seeds", seeds, "runs per instance (seeds 1..N)")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--target-pct", target_pct, "time-to-target gap")->capture_default_str();
  app.add_option("--target-cap-ms", target_cap_ms, "time-to-target deadline")->capture_default_str();
  app.add_option("--random-time-ms", random_time_ms, "deadline per random instance")->capture_default_str();
  app.add_option("--reference-s", reference_s, "reference run per random instance")->capture_default_str();
  app.add_option("--corpus-budgets", budget_list, "iteration budgets (comma list)")->capture_default_str();
  app.add_option("--corpus-reference-ms", corpus_reference_ms, "reference solve per corpus problem")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  try {
    const std::vector<std::string> want = splitList(sections);
    auto wanted = [&](const char* s) { return std::find(want.begin(), want.end(), s) != want.end(); };
    if (!dir.empty() && (wanted("tsplib") || wanted("target"))) {
      const std::vector<Instance> instances = readInstances(dir);
      if (wanted("tsplib"))
        for (const std::string& t : splitList(time_list)) tsplibTable(instances, std::stod(t), seeds);
      if (wanted("target")) timeToTarget(instances, target_pct, target_cap_ms, seeds);
    }
    if (wanted("random")) randomTable(random_time_ms, reference_s, seeds);
    if (!corpus.empty() && wanted("corpus")) {
      std::vector<int64_t> budgets;
      for (const std::string& b : splitList(budget_list)) budgets.push_back(std::stoll(b));
      corpusTable(corpus, budgets, corpus_reference_ms);
    }
  } catch (const pose::Error& e) {
    std::fprintf(stderr, "pose_tsp_quality: %s\n", e.what());
    return 1;
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "pose_tsp_quality: bad number in a list option (%s)\n", e.what());
    return 1;
  }
  return 0;
}
