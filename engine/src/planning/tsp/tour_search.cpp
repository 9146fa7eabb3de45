#include "tour_search.hpp"

#include <algorithm>

#include "pose/core/random.hpp"

namespace pose::planning::internal {
namespace {
// Improvements below this are rounding noise (costs are O(1e0..1e6)).
constexpr double kEps = 1e-9;
}  // namespace

uint64_t nextRandom(uint64_t* state) {
  *state += 0x9e3779b97f4a7c15ULL;
  return mix64(*state);
}

TourSearch::TourSearch(int n, const std::vector<double>& costs,
                       std::vector<std::vector<int>> neighbours)
    : n_(n), costs_(costs), neighbours_(std::move(neighbours)), pos_(n), fwd_(n), bwd_(n),
      queued_(n, 0) {}

void TourSearch::setTour(const std::vector<int>& tour) {
  t_ = tour;
  rebuild(0, n_ - 1);
  queue_.clear();
  queue_head_ = 0;
  std::fill(queued_.begin(), queued_.end(), 0);
  for (int v : t_) push(v);
}

void TourSearch::restore(const std::vector<int>& tour) {
  t_ = tour;
  rebuild(0, n_ - 1);
  for (size_t k = queue_head_; k < queue_.size(); ++k) queued_[queue_[k]] = 0;
  queue_.clear();
  queue_head_ = 0;
}

void TourSearch::rebuild(int lo, int hi) {
  for (int k = lo; k <= hi; ++k) pos_[t_[k]] = k;
  // Prefix sums change from lo on (a move shifts all later ones).
  if (lo == 0) fwd_[0] = bwd_[0] = 0.0;
  for (int k = std::max(lo, 1); k < n_; ++k) {
    fwd_[k] = fwd_[k - 1] + c(t_[k - 1], t_[k]);
    bwd_[k] = bwd_[k - 1] + c(t_[k], t_[k - 1]);
  }
  total_ = fwd_[n_ - 1] + c(t_[n_ - 1], t_[0]);
}

void TourSearch::push(int node) {
  if (queued_[node]) return;
  queued_[node] = 1;
  queue_.push_back(node);
}

// 2-opt on positions i < j (j >= i + 2): edges (t_i, t_i+1), (t_j, t_j+1) become
// (t_i, t_j), (t_i+1, t_j+1); positions i+1..j are reversed (never position 0).
double TourSearch::twoOptDelta(int i, int j) const {
  const int a = t_[i], b = t_[i + 1], cc = t_[j], d = at(j + 1);
  return c(a, cc) + c(b, d) - c(a, b) - c(cc, d) + backwardCost(i + 1, j) - forwardCost(i + 1, j);
}

void TourSearch::applyTwoOpt(int i, int j) {
  push(t_[i]);
  push(t_[i + 1]);
  push(t_[j]);
  push(at(j + 1));
  std::reverse(t_.begin() + i + 1, t_.begin() + j + 1);
  rebuild(i + 1, j);
}

bool TourSearch::improveTwoOpt(int a) {
  const int pa = pos_[a];
  const double succ_edge = c(a, at(pa + 1)), pred_edge = c(t_[pa == 0 ? n_ - 1 : pa - 1], a);
  const double longest = std::max(succ_edge, pred_edge);
  for (const int other : neighbours_[a]) {
    // Neighbour-list pruning: a new edge at least as long as both of a's tour edges cannot
    // start an improving move (exact for symmetric costs), nor can any later neighbour.
    if (key(a, other) >= longest) break;
    const int lo = std::min(pa, pos_[other]), hi = std::max(pa, pos_[other]);
    // The two 2-opt moves that make {a, other} a tour edge.
    if (hi - lo >= 2 && twoOptDelta(lo, hi) < -kEps) {
      applyTwoOpt(lo, hi);
      return true;
    }
    if (lo >= 1 && hi - lo >= 2 && twoOptDelta(lo - 1, hi - 1) < -kEps) {
      applyTwoOpt(lo - 1, hi - 1);
      return true;
    }
  }
  return false;
}

// Or-opt: move the segment at positions l..r (1..3 nodes, not position 0) between the
// nodes at positions g and g+1, forwards or reversed.
bool TourSearch::improveOrOpt(int a) {
  const int pa = pos_[a];
  for (int len = 1; len <= 3; ++len) {
    for (int side = 0; side < 2; ++side) {  // segment starting at a, or ending at a
      const int l = side == 0 ? pa : pa - len + 1;
      const int r = l + len - 1;
      if (l < 1 || r > n_ - 1 || (side == 1 && len == 1)) continue;
      const int f = t_[l], e = t_[r], p = t_[l - 1], nx = at(r + 1);
      const double removed = c(p, f) + c(e, nx) - c(p, nx);
      const double reversal = backwardCost(l, r) - forwardCost(l, r);
      for (const int other : neighbours_[a]) {
        const int po = pos_[other];
        // Only the two placements that make {a, other} a tour edge: a segment starting at
        // a goes forwards after `other` or reversed before it; one ending at a, the mirror.
        for (const bool reverse : {false, true}) {
          int g = (side == 0) != reverse ? po : po - 1;
          if (g < 0) g = n_ - 1;
          if (g >= l - 1 && g <= r) continue;
          const int x = t_[g], y = at(g + 1);
          const double delta = reverse ? c(x, e) + c(f, y) - c(x, y) + reversal - removed
                                       : c(x, f) + c(e, y) - c(x, y) - removed;
          if (delta >= -kEps) continue;
          for (int v : {p, nx, x, y, f, e}) push(v);
          if (g > r) {
            std::rotate(t_.begin() + l, t_.begin() + r + 1, t_.begin() + g + 1);
            if (reverse) std::reverse(t_.begin() + g - len + 1, t_.begin() + g + 1);
          } else {
            std::rotate(t_.begin() + g + 1, t_.begin() + l, t_.begin() + r + 1);
            if (reverse) std::reverse(t_.begin() + g + 1, t_.begin() + g + 1 + len);
          }
          rebuild(std::min(l, g + 1), std::max(r, g));
          return true;
        }
      }
    }
  }
  return false;
}

// Or-3opt segment exchange (sequential 3-opt without reversal, the ATSP workhorse): swap
// the adjacent segments [p1, p2) and [p2, p3), 1 <= p1 < p2 < p3 <= n. New edges
// t[p1-1] -> t[p2], t[p3-1] -> t[p1], t[p2-1] -> t[p3]; orientation is kept, so the delta
// is exact for asymmetric costs. `a` takes the role of t[p1-1] or of t[p3-1]; the third
// cut comes from a neighbour list.
double TourSearch::swapDelta(int p1, int p2, int p3) const {
  const int a = t_[p1 - 1], b = t_[p1], cc = t_[p2 - 1], d = t_[p2], e = t_[p3 - 1], f = at(p3);
  return c(a, d) + c(e, b) + c(cc, f) - c(a, b) - c(cc, d) - c(e, f);
}

bool TourSearch::improveSegmentSwap(int a) {
  // LK-style gain pruning: the new edge a -> x must be shorter than a's removed out-edge
  // (gain g1 > 0), and the second new edge shorter than its removed edge plus g1.
  const int pa = pos_[a];
  const double a_out = c(a, at(pa + 1));
  for (const int x : neighbours_[a]) {
    const double g1 = a_out - c(a, x);
    if (g1 <= 0.0) continue;
    const int px = pos_[x];
    if (px > pa + 1) {  // a = t[p1-1], x = t[p2]; t[p3] from the neighbours of t[p2-1]
      const int p1 = pa + 1, p2 = px, b = t_[p2 - 1];
      const double limit = g1 + c(b, x);
      for (const int y : neighbours_[b]) {
        if (c(b, y) >= limit) continue;
        const int p3 = pos_[y] == 0 ? n_ : pos_[y];
        if (p3 <= p2 || swapDelta(p1, p2, p3) >= -kEps) continue;
        applySwap(p1, p2, p3);
        return true;
      }
    } else if (px >= 1 && px < pa) {  // a = t[p3-1], x = t[p1]; t[p2] from t[p1-1]'s list
      const int p1 = px, p3 = pa + 1, b = t_[p1 - 1];
      const double limit = g1 + c(b, x);
      for (const int y : neighbours_[b]) {
        if (c(b, y) >= limit) continue;
        const int p2 = pos_[y];
        if (p2 <= p1 || p2 >= p3 || swapDelta(p1, p2, p3) >= -kEps) continue;
        applySwap(p1, p2, p3);
        return true;
      }
    }
  }
  return false;
}

void TourSearch::applySwap(int p1, int p2, int p3) {
  for (int v : {t_[p1 - 1], t_[p1], t_[p2 - 1], t_[p2], t_[p3 - 1], at(p3)}) push(v);
  std::rotate(t_.begin() + p1, t_.begin() + p2, t_.begin() + p3);
  rebuild(p1, p3 - 1);
}

void TourSearch::localSearch() {
  while (queue_head_ < queue_.size()) {
    const int a = queue_[queue_head_++];
    queued_[a] = 0;
    if (improveTwoOpt(a) || improveOrOpt(a) || improveSegmentSwap(a)) push(a);
    if (queue_head_ > 4096 && queue_head_ * 2 > queue_.size()) {  // compact the queue
      queue_.erase(queue_.begin(), queue_.begin() + static_cast<std::ptrdiff_t>(queue_head_));
      queue_head_ = 0;
    }
  }
  queue_.clear();
  queue_head_ = 0;
}

void TourSearch::kick(uint64_t* rng, int window) {
  // Swap the adjacent segments [p1, p2) and [p2, p3) with 1 <= p1 < p2 < p3 <= n and
  // p3 - p1 <= window: a double bridge that keeps orientation (asymmetric costs unchanged
  // inside the segments) and stays local, so the repair is cheap.
  if (n_ < 4) return;
  auto below = [rng](int bound) { return static_cast<int>(nextRandom(rng) % static_cast<uint64_t>(bound)); };
  const int p1 = 1 + below(n_ - 2);
  const int max_span = std::max(2, std::min(window, n_ - p1));
  const int p3 = p1 + 2 + below(max_span - 1);
  const int p2 = p1 + 1 + below(p3 - p1 - 1);
  applySwap(p1, p2, p3);
}

}  // namespace pose::planning::internal
