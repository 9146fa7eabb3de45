#pragma once
// Every tour form reduced to one closed symmetric TSP with fixed edges (private to the tsp
// module; see tsp_solver.hpp for the method):
//
// - symmetric costs, closed tour: the matrix itself (N = n);
// - symmetric, fixed end: the matrix with the edge end–start fixed (N = n);
// - symmetric, free end: a dummy node D (index n) joined to every node at cost 0, its edge to
//   the start fixed (N = n + 1); the dummy's other tour edge marks the last node;
// - asymmetric (any kind): the 2n-node transformation (Jonker & Volgenant 1983, as LKH does):
//   node i becomes in_i = 2i and out_i = 2i + 1 joined by a fixed edge, edge out_i–in_j costs
//   c(i, j), in–in and out–out edges are forbidden. A free end makes every edge out_i–in_start
//   cost 0 (returning is free); a fixed end fixes out_end–in_start and forbids the other
//   edges into in_start and out of out_end.
//
// Fixed edges are never removed by a move and forbidden edges never become candidates, so
// every tour the search sees maps back to a valid order.
#include <array>
#include <cstdint>
#include <vector>

#include "pose/planning/tsp/cost_matrix.hpp"
#include "pose/planning/tsp/tsp_solver.hpp"

namespace pose::planning::internal {

class SymmetricProblem {
 public:
  SymmetricProblem(const CostMatrix& costs, const TourEnds& ends);

  int size() const { return size_; }
  double cost(int u, int v) const {
    return cost_[static_cast<size_t>(u) * static_cast<size_t>(size_) + static_cast<size_t>(v)];
  }
  /// Edge cost used to rank candidates: as cost(), except that a hub edge (free end) is
  /// priced as the original edge into the start, so the free edges do not make every node
  /// look close to the hub.
  double candidateCost(int u, int v) const;
  bool forbidden(int u, int v) const { return cost(u, v) >= forbidden_cost_; }
  bool isFixed(int u, int v) const { return fixed_[u][0] == v || fixed_[u][1] == v; }
  const std::array<int, 2>& fixedPartners(int u) const { return fixed_[u]; }
  /// The node whose edges are free (dummy D, or in_start of an asymmetric free end); -1 if
  /// none. Every other node gets it as an extra candidate so the end can move anywhere.
  int hub() const { return hub_; }
  /// True for the 2n-node form of an asymmetric matrix.
  bool twinForm() const { return form_ == Form::kTwin; }
  /// Largest cost an allowed edge can have; forbidden edges cost more.
  double forbiddenCost() const { return forbidden_cost_; }

  /// The original tour cost of a symmetric tour cost (a fixed end's closing edge removed).
  double toOriginalCost(double symmetric_cost) const { return symmetric_cost - closing_cost_; }

  /// The symmetric tour of an order (order[0] == start; a fixed end last).
  std::vector<int> toTour(const std::vector<int>& order) const;
  /// The order of a symmetric tour (a cyclic sequence of all N nodes, any rotation or
  /// direction): starts at the start, ends at the fixed end where there is one.
  std::vector<int> toOrder(const std::vector<int>& tour) const;

 private:
  enum class Form : uint8_t { kPlain, kDummy, kTwin };
  void fix(int u, int v);
  double& at(int u, int v) {
    return cost_[static_cast<size_t>(u) * static_cast<size_t>(size_) + static_cast<size_t>(v)];
  }

  const CostMatrix& original_;
  TourEnds ends_;
  Form form_ = Form::kPlain;
  int n_ = 0;
  int size_ = 0;
  int hub_ = -1;
  double forbidden_cost_ = 0.0;
  double closing_cost_ = 0.0;  ///< cost of the fixed end–start edge in the plain form
  std::vector<double> cost_;
  std::vector<std::array<int, 2>> fixed_;
};

}  // namespace pose::planning::internal
