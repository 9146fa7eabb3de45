#include "pose/planning/tsp/tsp_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "pose/core/error.hpp"
#include "tour_search.hpp"

namespace pose::planning {
namespace {

using Clock = std::chrono::steady_clock;

/// Closed-ATSP matrix equivalent to the requested tour kind (see tsp_solver.hpp).
std::vector<double> closedEquivalent(const CostMatrix& costs, const TourEnds& ends) {
  const int n = costs.size();
  std::vector<double> m = costs.rowMajor();
  auto at = [&](int i, int j) -> double& {
    return m[static_cast<size_t>(i) * static_cast<size_t>(n) + static_cast<size_t>(j)];
  };
  if (ends.kind == TourKind::kOpenFreeEnd) {
    for (int i = 0; i < n; ++i) at(i, ends.start) = 0.0;  // returning to start is free
  } else if (ends.kind == TourKind::kOpenFixedEnd) {
    // Any tour avoiding end -> start pays at least `big`, more than every path costs.
    const double big = (costs.maxCost() + 1.0) * static_cast<double>(n + 1);
    for (int i = 0; i < n; ++i) at(i, ends.start) = big;
    for (int j = 0; j < n; ++j) at(ends.end, j) = big;
    at(ends.end, ends.start) = 0.0;
  }
  return m;
}

/// The k cheapest partners of each node, by min(cost(i, j), cost(j, i)); ties by index.
std::vector<std::vector<int>> neighbourLists(const CostMatrix& costs, int k) {
  const int n = costs.size();
  k = std::clamp(k, 1, n - 1);
  std::vector<std::vector<int>> lists(n);
  std::vector<int> others;
  for (int i = 0; i < n; ++i) {
    others.clear();
    for (int j = 0; j < n; ++j)
      if (j != i) others.push_back(j);
    auto key = [&](int j) { return std::min(costs(i, j), costs(j, i)); };
    std::partial_sort(others.begin(), others.begin() + k, others.end(), [&](int a, int b) {
      const double ka = key(a), kb = key(b);
      return ka != kb ? ka < kb : a < b;
    });
    lists[i].assign(others.begin(), others.begin() + k);
  }
  return lists;
}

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

TspResult solveTsp(const CostMatrix& costs, const TourEnds& ends, const TspOptions& options) {
  const auto t0 = Clock::now();
  const int n = costs.size();
  validateEnds(ends, n);
  requireArgument(!std::isnan(options.time_limit_ms) && options.time_limit_ms >= 0.0,
                  "TspOptions", "time_limit_ms", options.time_limit_ms, "must be >= 0");
  requireArgument(options.neighbours >= 1, "TspOptions", "neighbours", options.neighbours,
                  "must be >= 1");
  std::vector<int> start_order;
  if (!options.warm_start.empty()) start_order = checkedWarmStart(options.warm_start, ends, n);

  auto elapsedMs = [&] {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  };
  if (n <= std::min(options.exact_max_nodes, kMaxExactNodes) || n <= 3) {
    TspResult exact = solveTspExact(costs, ends);
    exact.elapsed_ms = elapsedMs();
    return exact;
  }

  const std::vector<double> closed = closedEquivalent(costs, ends);
  internal::TourSearch search(n, closed, neighbourLists(costs, options.neighbours));
  search.setTour(start_order.empty() ? nearestNeighbourOrder(costs, ends) : start_order);
  search.localSearch();
  std::vector<int> best = search.tour();
  double best_cost = search.cost();

  uint64_t rng = options.seed;
  const int window = std::clamp(n / 4, 8, 50);
  const bool has_deadline = std::isfinite(options.time_limit_ms);
  int64_t iterations = 0;
  // Accept a kicked tour when it is not worse than the best (equal lets the search drift
  // on plateaus). Threshold acceptance (up to 0.1 of a mean edge worse, with returns to the
  // best) was measured on the quality report and did not help.
  while (options.max_iterations < 0 || iterations < options.max_iterations) {
    if (has_deadline && elapsedMs() >= options.time_limit_ms) break;
    if (options.should_stop && options.should_stop()) break;
    search.kick(&rng, window);
    search.localSearch();
    ++iterations;
    if (search.cost() <= best_cost + 1e-9) {
      best_cost = search.cost();
      best = search.tour();
    } else {
      search.restore(best);
    }
  }

  TspResult result;
  result.order = std::move(best);
  result.cost = tourCost(costs, result.order, ends.kind);
  result.iterations = iterations;
  result.elapsed_ms = elapsedMs();
  if (ends.kind == TourKind::kOpenFixedEnd && result.order.back() != ends.end) {
    throw std::logic_error("solveTsp: fixed end lost (encoding bug)");
  }
  return result;
}

}  // namespace pose::planning
