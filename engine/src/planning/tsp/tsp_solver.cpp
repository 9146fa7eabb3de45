#include "pose/planning/tsp/tsp_solver.hpp"

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "pose/core/error.hpp"
#include "candidates.hpp"
#include "lin_kernighan.hpp"
#include "symmetric_reduction.hpp"

namespace pose::planning {
namespace {

using Clock = std::chrono::steady_clock;

/// Nearest-neighbour order from the start (the fixed end, if any, kept for last).
std::vector<int> nearestNeighbourOrder(const CostMatrix& costs, const TourEnds& ends) {
  const int n = costs.size();
  std::vector<uint8_t> used(n, 0);
  std::vector<int> order = {ends.start};
  used[ends.start] = 1;
  const bool fixed_end = ends.kind == TourKind::kOpenFixedEnd;
  if (fixed_end) used[ends.end] = 1;
  for (int step = 1; step < n - (fixed_end ? 1 : 0); ++step) {
    const int from = order.back();
    int best = -1;
    for (int j = 0; j < n; ++j)
      if (!used[j] && (best < 0 || costs(from, j) < costs(from, best))) best = j;
    if (best < 0) break;  // cannot happen (a node is left each step); keeps GCC's flow analysis quiet
    used[best] = 1;
    order.push_back(best);
  }
  if (fixed_end) order.push_back(ends.end);
  return order;
}

std::vector<int> checkedWarmStart(const std::vector<int>& warm, const TourEnds& ends, int n) {
  std::ostringstream why;
  std::vector<uint8_t> seen(n, 0);
  if (static_cast<int>(warm.size()) != n) {
    why << "has " << warm.size() << " nodes, the problem " << n;
  } else {
    for (size_t k = 0; k < warm.size() && why.str().empty(); ++k) {
      const int v = warm[k];
      if (v < 0 || v >= n) why << "entry " << k << " = " << v << " is not a node index";
      else if (seen[v]++) why << "node " << v << " appears twice";
    }
  }
  std::vector<int> order = warm;
  if (why.str().empty()) {
    if (ends.kind == TourKind::kClosed) {
      std::rotate(order.begin(), std::find(order.begin(), order.end(), ends.start), order.end());
    } else if (order.front() != ends.start) {
      why << "starts at " << order.front() << ", not at the start node " << ends.start;
    } else if (ends.kind == TourKind::kOpenFixedEnd && order.back() != ends.end) {
      why << "ends at " << order.back() << ", not at the end node " << ends.end;
    }
  }
  if (!why.str().empty()) throw InvalidArgument("TspOptions: warm_start " + why.str());
  return order;
}

}  // namespace

void validateEnds(const TourEnds& ends, int n) {
  if (n == 0) return;
  if (ends.start < 0 || ends.start >= n) {
    throw InvalidArgument("TourEnds: start = " + std::to_string(ends.start) + " (must lie in [0, " +
                          std::to_string(n) + "))");
  }
  if (ends.kind == TourKind::kOpenFixedEnd) {
    if (ends.end < 0 || ends.end >= n) {
      throw InvalidArgument("TourEnds: end = " + std::to_string(ends.end) + " (must lie in [0, " +
                            std::to_string(n) + "))");
    }
    if (ends.end == ends.start && n > 1) {
      throw InvalidArgument("TourEnds: end = start = " + std::to_string(ends.end) +
                            " (an open path through " + std::to_string(n) +
                            " nodes needs two different end nodes)");
    }
  }
}

double tourCost(const CostMatrix& costs, const std::vector<int>& order, TourKind kind) {
  double sum = 0.0;
  for (size_t k = 1; k < order.size(); ++k) sum += costs(order[k - 1], order[k]);
  if (kind == TourKind::kClosed && order.size() > 1) sum += costs(order.back(), order.front());
  return sum;
}

namespace {

/// Iterated Lin–Kernighan on the symmetric reduction: candidates, one LK descent from the
/// start order, then kick + LK rounds (a kicked tour is kept when not worse than the best;
/// equal lets the search drift on plateaus) until the budget, deadline or target.
std::vector<int> iteratedLinKernighan(const CostMatrix& costs, const TourEnds& ends, const TspOptions& options,
                                      const std::vector<int>& start_order, const std::function<double()>& elapsed_ms,
                                      int64_t* iterations) {
  const internal::SymmetricProblem problem(costs, ends);
  const std::vector<int> first_tour = problem.toTour(start_order);
  double first_cost = 0.0;
  for (size_t k = 0; k < first_tour.size(); ++k)
    first_cost += problem.cost(first_tour[k], first_tour[(k + 1) % first_tour.size()]);
  const bool has_deadline = std::isfinite(options.time_limit_ms);
  // Under a deadline the ascent gets at most half of it (the kicks need the rest); a
  // fixed-iteration run never reads the clock.
  internal::CandidateOptions candidate_options{.per_node = options.neighbours,
                                               .ascent_iterations = options.ascent_iterations};
  if (has_deadline) candidate_options.stop_ascent = [&] { return elapsed_ms() > 0.5 * options.time_limit_ms; };
  internal::CandidateSet candidates = internal::alphaCandidates(problem, first_cost, candidate_options);
  internal::LinKernighan search(problem, std::move(candidates.lists), std::move(candidates.penalties), {});
  search.setTour(first_tour);
  search.optimize();
  std::vector<int> best = search.tour();
  double best_cost = search.cost();
  uint64_t rng = options.seed;
  const double tolerance = 1e-12 * std::max(1.0, std::abs(best_cost));
  *iterations = 0;
  while (options.max_iterations < 0 || *iterations < options.max_iterations) {
    if (has_deadline && elapsed_ms() >= options.time_limit_ms) break;
    if (problem.toOriginalCost(best_cost) <= options.target_cost) break;
    search.kick(&rng);
    search.optimize();
    ++*iterations;
    if (search.cost() <= best_cost + tolerance) {
      best_cost = search.cost();
      best = search.tour();
    } else {
      search.restore(best, best_cost);
    }
  }
  return problem.toOrder(best);
}

}  // namespace

TspResult solveTsp(const CostMatrix& costs, const TourEnds& ends, const TspOptions& options) {
  const auto t0 = Clock::now();
  const int n = costs.size();
  validateEnds(ends, n);
  requireArgument(!std::isnan(options.time_limit_ms) && options.time_limit_ms >= 0.0,
                  "TspOptions", "time_limit_ms", options.time_limit_ms, "must be >= 0");
  requireArgument(options.neighbours >= 1, "TspOptions", "neighbours", options.neighbours,
                  "must be >= 1");
  requireArgument(options.ascent_iterations >= 0, "TspOptions", "ascent_iterations",
                  static_cast<double>(options.ascent_iterations), "must be >= 0");
  std::vector<int> start_order;
  if (!options.warm_start.empty()) start_order = checkedWarmStart(options.warm_start, ends, n);

  const std::function<double()> elapsed_ms = [&] {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  };
  if (n <= std::min(options.exact_max_nodes, kMaxExactNodes) || n <= 3) {
    TspResult exact = solveTspExact(costs, ends);
    exact.elapsed_ms = elapsed_ms();
    return exact;
  }
  if (start_order.empty()) start_order = nearestNeighbourOrder(costs, ends);
  TspResult result;
  result.order = iteratedLinKernighan(costs, ends, options, start_order, elapsed_ms, &result.iterations);
  result.cost = tourCost(costs, result.order, ends.kind);
  result.elapsed_ms = elapsed_ms();
  if (ends.kind == TourKind::kOpenFixedEnd && result.order.back() != ends.end) {
    throw std::logic_error("solveTsp: fixed end lost (encoding bug)");
  }
  return result;
}

}  // namespace pose::planning
