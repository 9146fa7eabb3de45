// Tour solver speed: a fixed number of kicks (each followed by a Lin–Kernighan descent:
// deterministic work) on random instances, set-up (reduction, ascent, candidates, first
// descent) included; items = kicks.
#include <benchmark/benchmark.h>

#include <cmath>
#include <limits>

#include "pose/core/random.hpp"
#include "pose/planning/tsp/tsp_solver.hpp"

namespace pose::bench {
namespace {

planning::CostMatrix randomPoints(int n, bool asymmetric) {
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = 100.0 * uniformFromCounter(5, 0, static_cast<uint64_t>(i));
    y[i] = 100.0 * uniformFromCounter(5, 1, static_cast<uint64_t>(i));
  }
  return planning::CostMatrix::fromFunction(n, [&](int i, int j) {
    const double turn = asymmetric ? 30.0 * uniformFromCounter(5, 2, static_cast<uint64_t>(i * n + j)) : 0.0;
    return std::hypot(x[i] - x[j], y[i] - y[j]) + turn;
  });
}

void tsp(benchmark::State& state, planning::TourKind kind, bool asymmetric) {
  const int n = static_cast<int>(state.range(0));
  const planning::CostMatrix c = randomPoints(n, asymmetric);
  const planning::TourEnds ends{kind, 0, kind == planning::TourKind::kOpenFixedEnd ? n - 1 : -1};
  constexpr int64_t kRounds = 1000;
  double cost = 0.0;
  for (auto _ : state) {
    const planning::TspResult r = planning::solveTsp(
        c, ends, {.time_limit_ms = std::numeric_limits<double>::infinity(), .max_iterations = kRounds});
    cost = r.cost;
    // Not DoNotOptimize(cost): Google Benchmark 1.7's "+m,r" constraint garbles doubles.
    benchmark::DoNotOptimize(r.order.data());
  }
  state.SetItemsProcessed(state.iterations() * kRounds);
  state.counters["cost"] = cost;
}

BENCHMARK_CAPTURE(tsp, closed, planning::TourKind::kClosed, false)
    ->Name("BM_Tsp/closed_euclidean")->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(tsp, open, planning::TourKind::kOpenFreeEnd, false)
    ->Name("BM_Tsp/open_euclidean")->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(tsp, open_asym, planning::TourKind::kOpenFreeEnd, true)
    ->Name("BM_Tsp/open_asymmetric")->Arg(100)->Arg(200)->Unit(benchmark::kMillisecond);

/// Held–Karp at the size the solver hands to it by default (12) and at its limit (16).
void BM_TspExact(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const planning::CostMatrix c = randomPoints(n, true);
  for (auto _ : state) {
    const planning::TspResult r = planning::solveTspExact(c, planning::TourEnds::openFrom(0));
    benchmark::DoNotOptimize(r.order.data());
  }
}
BENCHMARK(BM_TspExact)->Name("BM_Tsp/held_karp")->Arg(12)->Arg(16)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace pose::bench
