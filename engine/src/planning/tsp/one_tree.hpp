#pragma once
// Minimum 1-trees of the symmetric problem under node penalties π, the inner step of the
// Held–Karp ascent behind the alpha candidates (private to the tsp module).
#include <cstdint>
#include <vector>

#include "symmetric_reduction.hpp"

namespace pose::planning::internal {

/// 1-trees over the candidate weights w0(u, v) (single precision: they only rank edges and
/// steer the ascent), with fixed edges far below every other edge (they are in every tour,
/// so in every tree) and forbidden edges +inf. The 1-tree is a minimum spanning tree of
/// nodes 1 … N−1 plus node 0's two cheapest edges.
class OneTreeSolver {
 public:
  explicit OneTreeSolver(const SymmetricProblem& p);

  int size() const { return n_; }
  float w0(int u, int v) const { return w0_[static_cast<size_t>(u) * static_cast<size_t>(n_) + static_cast<size_t>(v)]; }
  /// An edge that may become a candidate: neither forbidden nor fixed.
  bool usable(float w) const;

  /// Exact 1-tree on the complete graph (Prim, O(N²)). Returns the Held–Karp bound: the real
  /// 1-tree weight minus 2 Σ π. Afterwards parent/order/edge describe a spanning tree of
  /// all nodes (node 0 hangs by its cheaper 1-tree edge, last in the order).
  double solve(const std::vector<float>& pi);
  /// The same on a sparse graph — the `k` cheapest edges of each node by w0, the fixed
  /// edges and the edges of the last solve()'s tree — built by the first call (Prim with an
  /// indexed heap, O(E log N)). Its bound is at least the exact one (a subgraph's tree).
  double solveSparse(const std::vector<float>& pi, int k);

  const std::vector<int>& parent() const { return parent_; }
  const std::vector<int>& order() const { return order_; }
  /// Weight of (v, parent(v)) as the tree saw it (w0 + π).
  const std::vector<float>& edge() const { return edge_; }
  const std::vector<int>& degree() const { return degree_; }

 private:
  void buildSparse(int k);
  void addNodeZero(const std::vector<float>& pi, const int* neighbours, const float* weights, int count);
  void countEdge(int a, int b, float w, bool fixed, const std::vector<float>& pi);
  double bound(const std::vector<float>& pi) const;

  int n_;
  std::vector<float> w0_;
  float fixed_weight_;
  double fixed_real_ = 0.0;
  std::vector<int> parent_, order_, degree_;
  std::vector<float> edge_, key_;
  std::vector<int> remaining_;
  double weight_ = 0.0, fixed_pi_ = 0.0;  // of the 1-tree being built
  // Sparse graph (CSR) and the indexed heap's storage for solveSparse.
  std::vector<int> offset_, to_;
  std::vector<float> weight_of_;
  std::vector<int> heap_, where_;
  std::vector<uint8_t> done_, parent_fixed_;
};

}  // namespace pose::planning::internal
