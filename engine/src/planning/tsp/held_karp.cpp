// Held–Karp dynamic programme (Bellman 1962; Held & Karp 1962): exact for small n, the
// reference the heuristic is tested against.
#include <limits>

#include "pose/core/error.hpp"
#include "pose/planning/tsp/tsp_solver.hpp"

namespace pose::planning {

TspResult solveTspExact(const CostMatrix& costs, const TourEnds& ends) {
  const int n = costs.size();
  validateEnds(ends, n);
  if (n > kMaxExactNodes) {
    throw InvalidArgument("solveTspExact: " + std::to_string(n) + " nodes (at most " +
                          std::to_string(kMaxExactNodes) + " for the exact solver)");
  }
  TspResult result;
  result.proven_optimal = true;
  if (n == 0) return result;
  if (n == 1) {
    result.order = {ends.start};
    return result;
  }
  // others[k]: the nodes except the start; dp over subsets of them.
  std::vector<int> others;
  for (int v = 0; v < n; ++v)
    if (v != ends.start) others.push_back(v);
  const int m = n - 1;
  const size_t subsets = size_t{1} << m;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // dp[mask * m + k]: cheapest path start -> ... -> others[k] visiting exactly `mask`.
  std::vector<double> dp(subsets * static_cast<size_t>(m), kInf);
  std::vector<int8_t> parent(subsets * static_cast<size_t>(m), -1);
  for (int k = 0; k < m; ++k) dp[(size_t{1} << k) * m + k] = costs(ends.start, others[k]);
  for (size_t mask = 1; mask < subsets; ++mask) {
    for (int k = 0; k < m; ++k) {
      if (!(mask & (size_t{1} << k))) continue;
      const double base = dp[mask * m + k];
      if (base == kInf) continue;
      for (int j = 0; j < m; ++j) {
        if (mask & (size_t{1} << j)) continue;
        const size_t next = mask | (size_t{1} << j);
        const double c = base + costs(others[k], others[j]);
        if (c < dp[next * m + j]) {
          dp[next * m + j] = c;
          parent[next * m + j] = static_cast<int8_t>(k);
        }
      }
    }
  }
  const size_t full = subsets - 1;
  int last = -1;
  double best = kInf;
  for (int k = 0; k < m; ++k) {
    if (ends.kind == TourKind::kOpenFixedEnd && others[k] != ends.end) continue;
    double c = dp[full * m + k];
    if (ends.kind == TourKind::kClosed) c += costs(others[k], ends.start);
    if (c < best) {
      best = c;
      last = k;
    }
  }
  std::vector<int> reversed;
  size_t mask = full;
  for (int k = last; k >= 0;) {
    reversed.push_back(others[k]);
    const int p = parent[mask * m + k];
    mask &= ~(size_t{1} << k);
    k = p;
  }
  result.order.push_back(ends.start);
  result.order.insert(result.order.end(), reversed.rbegin(), reversed.rend());
  result.cost = tourCost(costs, result.order, ends.kind);
  return result;
}

}  // namespace pose::planning
