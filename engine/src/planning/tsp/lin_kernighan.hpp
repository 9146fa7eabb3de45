#pragma once
// Lin–Kernighan local search with sequential 3-opt basis moves (after Helsgaun's LKH,
// MOVE_TYPE = 3) on the closed symmetric problem, and the kicks of the iterated search
// (private to the tsp module; see tsp_solver.hpp for the method).
//
// The tour is an array with positions; a 2-opt flip reverses the shorter of the two
// paths, and every move is a sequence of flips, so a tentative chain is undone by
// replaying its flips backwards. An LK chain from t1: remove (t1, t2), then repeatedly the
// best sequential 3-opt step (t2 → t3 added, t3–t4 removed, t4 → t5 added, t5–t6 removed)
// whose partial gain stays positive, closing at t1 as soon as that gains; edges added by
// the chain are never removed by it, fixed edges never.
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "symmetric_reduction.hpp"

namespace pose::planning::internal {

struct LinKernighanOptions {
  int max_steps = 30;        ///< tentative 3-opt steps per chain (depth ≈ 3 × this)
  int wide_steps = 3;        ///< first steps of a chain that try whole candidate lists
  int deep_breadth = 3;      ///< candidates tried for t3 and t5 in the later steps
  int walk_kick_percent = 30; ///< share of kicks whose cut edges come from a candidate walk
  int long_kick_percent = 20; ///< share of kicks cutting edges drawn by cost² (between clusters)
  int segment_window = 50;    ///< tour positions spanned by the other (segment) kicks
  /// Asked every 256 chains of optimize(); true ends the descent early (the tour stays a
  /// valid one, its cost exact). Empty: never.
  std::function<bool()> should_stop = {};
};

class LinKernighan {
 public:
  /// `penalties`: node penalties π of the ascent (empty: none). The search runs on the
  /// transformed costs c(u, v) + π_u + π_v, as LKH's does: every tour costs 2 Σ π more, so
  /// move gains are unchanged, but the gain criterion prunes differently (better: it sees
  /// the Lagrangian costs, and ties on grid instances are broken).
  LinKernighan(const SymmetricProblem& problem, std::vector<std::vector<int>> candidates,
               std::vector<double> penalties, const LinKernighanOptions& options);

  /// Replaces the tour (a cyclic sequence of all nodes) and queues every node.
  void setTour(const std::vector<int>& tour);
  /// Replaces the tour with one already locally optimal; nothing is queued.
  void restore(const std::vector<int>& tour, double cost);
  /// LK chains from queued nodes until none improves (or options.should_stop says so).
  void optimize();
  /// Double bridge (segments A B C D → A D C B, no reversal, so valid for the 2n form): four
  /// non-fixed tour edges chosen either near each other in the candidate graph (a random
  /// walk from a random node; this cuts across clusters as well as within) or within a
  /// window of tour positions. Queues the eight end nodes. A no-op on tours with fewer than
  /// four non-fixed edges.
  void kick(uint64_t* rng);

  /// Cost of the current tour: exact after setTour and kick, then lowered by each move's
  /// computed gain (tests compare it with exactCost()).
  double cost() const { return cost_ - offset_; }
  const std::vector<int>& tour() const { return t_; }
  /// Sum of the tour's edge costs, from scratch (untransformed).
  double exactCost() const;

 private:
  double c(int u, int v) const { return p_.cost(u, v) + pi_[u] + pi_[v]; }
  double transformedCost() const;
  int succ(int v) const { const int k = pos_[v] + 1; return t_[k == n_ ? 0 : k]; }
  int pred(int v) const { const int k = pos_[v]; return t_[k == 0 ? n_ - 1 : k - 1]; }
  int SUC(int v) const { return reversed_ ? pred(v) : succ(v); }
  int PRED(int v) const { return reversed_ ? succ(v) : pred(v); }
  /// b on the path from a to c in SUC direction (inclusive).
  bool between(int a, int b, int c) const;
  bool removable(int u, int v) const;
  bool addedInChain(int u, int v) const;
  void markAdded(int u, int v);
  void push(int v);

  /// Reverses the tour path a … b (forwards), or the complement, whichever is shorter.
  void reversePath(int a, int b);
  /// Reverses the `len` tour positions from position i on (wrapping), keeping pos_ in step.
  void reverseSegment(int i, int len);
  /// 2-opt: removes (t1, t2) and (t3, t4), adds (t2, t3) and (t4, t1); t4 is the neighbour
  /// of t3 that makes this a tour (pred(t3) when t2 = succ(t1)). No-op when t3 is next to t2.
  void flip(int t1, int t2, int t3);
  void make3OptMove(int t1, int t2, int t3, int t4, int t5, int t6, int move_case);
  /// One step of the chain (Helsgaun's Best3OptMove): makes an improving 2- or 3-opt move
  /// and sets *gain > 0, or makes the best non-improving 3-opt step and returns its t6
  /// (the new t2; *g0 becomes its partial gain), or returns -1. `breadth`: how many
  /// candidates (that pass the gain criterion) are tried for t3 and for t5.
  int best3OptMove(int t1, int t2, double* g0, double* gain, int breadth);
  bool improveFrom(int t1);
  void undoChain();
  void applyDoubleBridge(int q0, int q1, int q2, int q3);
  bool walkCuts(uint64_t* rng, int cuts[4]);
  void segmentCuts(uint64_t* rng, int cuts[4]);
  bool longEdgeCuts(uint64_t* rng, int cuts[4]);
  int openEdges() const;

  const SymmetricProblem& p_;
  std::vector<std::vector<int>> cand_;
  std::vector<double> pi_;
  double offset_ = 0.0;  ///< 2 Σ π
  std::vector<double> min_cand_cost_;
  LinKernighanOptions options_;
  int n_;
  double eps_;
  int list_breadth_ = 1;  ///< longest candidate list but the hub's
  std::vector<int> t_, pos_;
  double cost_ = 0.0;  ///< transformed
  bool reversed_ = false;
  // The chain in progress.
  std::vector<std::pair<int, int>> flips_;   ///< (start position, length) of each reversal
  /// Edges added by the chain in progress, per node (valid while chain == chain_).
  struct AddedEdges {
    uint64_t chain = 0;
    int partner[2] = {-1, -1};
  };
  std::vector<AddedEdges> added_;
  uint64_t chain_ = 0;
  std::vector<int> touched_;
  // Nodes whose neighbourhood changed (don't-look bits off).
  std::vector<int> queue_;
  size_t queue_head_ = 0;
  std::vector<uint8_t> queued_;
  std::vector<int> scratch_;
  std::vector<double> cumulative_;
};

}  // namespace pose::planning::internal
