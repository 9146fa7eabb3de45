#pragma once
// Iterated local search on a closed asymmetric tour kept as an array with node t[0] fixed
// at position 0 (private to the tsp module; see tsp_solver.hpp for the method).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pose::planning::internal {

class TourSearch {
 public:
  /// costs: n × n row-major closed-ATSP matrix; neighbours[i]: candidate nodes of i.
  TourSearch(int n, const std::vector<double>& costs, std::vector<std::vector<int>> neighbours);

  /// Replaces the tour (a permutation; tour[0] stays at position 0) and queues every node.
  void setTour(const std::vector<int>& tour);
  /// Replaces the tour with one already locally optimal (nothing is queued).
  void restore(const std::vector<int>& tour);
  /// First-improvement 2-opt + Or-opt until no queued node has an improving move.
  void localSearch();
  /// Local double bridge: swaps two adjacent segments in a window of about `window`
  /// positions chosen by `rng`, and queues the six nodes at the changed edges.
  void kick(uint64_t* rng, int window);

  double cost() const { return total_; }
  const std::vector<int>& tour() const { return t_; }

 private:
  double c(int from, int to) const {
    return costs_[static_cast<size_t>(from) * static_cast<size_t>(n_) + static_cast<size_t>(to)];
  }
  /// Neighbour-list order key of a pair (the lists are sorted by it).
  double key(int u, int v) const { return std::min(c(u, v), c(v, u)); }
  int at(int position) const { return t_[position == n_ ? 0 : position]; }
  /// Cost of walking positions l..r forwards / backwards (1 <= l <= r <= n-1).
  double forwardCost(int l, int r) const { return fwd_[r] - fwd_[l]; }
  double backwardCost(int l, int r) const { return bwd_[r] - bwd_[l]; }
  /// After positions lo..hi changed: positions there, prefix sums from lo, total.
  void rebuild(int lo, int hi);
  void push(int node);
  bool improveTwoOpt(int a);
  bool improveOrOpt(int a);
  bool improveSegmentSwap(int a);
  double swapDelta(int p1, int p2, int p3) const;
  void applySwap(int p1, int p2, int p3);
  double twoOptDelta(int i, int j) const;
  void applyTwoOpt(int i, int j);

  int n_;
  const std::vector<double>& costs_;
  std::vector<std::vector<int>> neighbours_;
  std::vector<int> t_, pos_;
  std::vector<double> fwd_, bwd_;
  double total_ = 0.0;
  std::vector<int> queue_;
  size_t queue_head_ = 0;
  std::vector<uint8_t> queued_;
};

/// Next value of a SplitMix64 stream.
uint64_t nextRandom(uint64_t* state);

}  // namespace pose::planning::internal
