#include "candidates.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "one_tree.hpp"

namespace pose::planning::internal {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

/// Held–Karp subgradient ascent with Polyak steps t = λ (U − L) / |d|², the direction
/// d = 0.7 g + 0.3 g_prev (LKH's damping), g = degree − 2; λ halves after three steps
/// without a better bound. The first tree is exact, the others are
/// taken on the sparse graph of the k cheapest edges per node plus that tree (LKH also
/// ascends on a sparse graph); the penalties of the best bound are returned.
std::vector<float> ascend(OneTreeSolver& tree, double upper_bound, const CandidateOptions& options) {
  const int n = tree.size();
  std::vector<float> pi(n, 0.0f), best_pi = pi;
  std::vector<double> last_g(n, 0.0), dir(n);
  // λ0 = 0.5 and patience 3 were the best of {0.25, 0.5, 1, 2} × {3, 5, 10} on the TSPLIB
  // bounds after 30 steps (the upper bound is a nearest-neighbour or warm-start tour).
  constexpr int kPatience = 3;
  double current = tree.solve(pi), best = current, lambda = 0.5;
  int stale = 0;
  for (int it = 0; it < options.ascent_iterations; ++it) {
    if (options.stop_ascent && options.stop_ascent()) break;
    double norm = 0.0;
    for (int v = 0; v < n; ++v) {
      const double g = tree.degree()[v] - 2.0;
      dir[v] = 0.7 * g + 0.3 * last_g[v];
      last_g[v] = g;
      norm += dir[v] * dir[v];
    }
    if (norm == 0.0 || upper_bound <= current) break;  // the 1-tree is a tour: bound tight
    const double step = lambda * (upper_bound - current) / norm;
    for (int v = 0; v < n; ++v) pi[v] += static_cast<float>(step * dir[v]);
    current = tree.solveSparse(pi, options.ascent_neighbours);
    if (current > best) {
      best = current;
      best_pi = pi;
      stale = 0;
    } else if (++stale >= kPatience) {
      lambda *= 0.5;
      stale = 0;
    }
  }
  return best_pi;
}

/// Appends `b` to the sorted shortlist (key, node) of at most `want` entries.
void shortlist(std::vector<std::pair<std::pair<float, float>, int>>* list, std::pair<float, float> key, int b,
               int want) {
  if (static_cast<int>(list->size()) == want && !(key < list->back().first)) return;
  auto at = std::upper_bound(list->begin(), list->end(), key,
                             [](const std::pair<float, float>& k, const auto& e) { return k < e.first; });
  list->insert(at, {key, b});
  if (static_cast<int>(list->size()) > want) list->pop_back();
}

}  // namespace

CandidateSet alphaCandidates(const SymmetricProblem& p, double upper_bound, const CandidateOptions& options) {
  const int n = p.size();
  CandidateSet out;
  if (n < 4) {  // every other node (the solver never asks: it solves small n exactly)
    out.lists.assign(n, {});
    for (int u = 0; u < n; ++u)
      for (int v = 0; v < n; ++v)
        if (u != v && !p.isFixed(u, v) && !p.forbidden(u, v)) out.lists[u].push_back(v);
    return out;
  }
  OneTreeSolver tree(p);
  const std::vector<float> pi = ascend(tree, upper_bound, options);
  out.lower_bound = tree.solve(pi);
  out.penalties.assign(pi.begin(), pi.end());
  const int k = std::clamp(options.per_node, 1, std::max(1, n - 1));
  out.lists.assign(n, {});
  // α(a, b) = w(a, b) − β(a, b), β the heaviest edge on the tree path a … b (Helsgaun's O(N²)
  // walk in Prim order: a node's parent is always settled before it).
  const std::vector<int>& parent = tree.parent();
  const std::vector<float>& edge = tree.edge();
  std::vector<float> beta(n);
  std::vector<int> mark(n, -1);
  std::vector<std::pair<std::pair<float, float>, int>> best;
  for (const int a : tree.order()) {
    beta[a] = -kInf;
    for (int b = a; parent[b] >= 0; b = parent[b]) {
      beta[parent[b]] = std::max(beta[b], edge[b]);
      mark[parent[b]] = a;
    }
    best.clear();
    const int want = a == p.hub() ? n : k;  // the hub keeps every partner, best first
    for (const int b : tree.order()) {
      if (b == a) continue;
      if (mark[b] != a) beta[b] = std::max(beta[parent[b]], edge[b]);
      const float w0 = tree.w0(a, b);
      if (!tree.usable(w0) || b == p.hub()) continue;
      const float w = w0 + pi[a] + pi[b];
      shortlist(&best, {w - beta[b], w}, b, want);
    }
    for (const auto& e : best) out.lists[a].push_back(e.second);
  }
  // The hub's edges are free: every node may end the path, so the hub is everyone's (last)
  // candidate.
  if (const int h = p.hub(); h >= 0) {
    for (const int b : out.lists[h]) out.lists[b].push_back(h);
  }
  return out;
}

}  // namespace pose::planning::internal
