#pragma once
// Candidate edges for the Lin–Kernighan search: alpha-nearness (Helsgaun 2000) from a
// minimum 1-tree, after a short Held–Karp subgradient ascent on node penalties π (private
// to the tsp module).
#include <functional>
#include <vector>

#include "symmetric_reduction.hpp"

namespace pose::planning::internal {

struct CandidateOptions {
  int per_node = 7;             ///< candidates per node (the hub is added on top)
  int ascent_iterations = 30;   ///< subgradient steps; 0 = alpha from the plain 1-tree
  int ascent_neighbours = 10;   ///< cheapest edges per node in the ascent's sparse graph
  /// Asked before each ascent step; true ends the ascent early (a deadline). Empty: never.
  std::function<bool()> stop_ascent = {};
};

struct CandidateSet {
  /// lists[u]: candidate partners of u, best (smallest α, then cost) first.
  std::vector<std::vector<int>> lists;
  /// The ascent's node penalties π (the search runs on c(u, v) + π_u + π_v).
  std::vector<double> penalties;
  /// Held–Karp lower bound of the closed symmetric problem at the ascent's best penalties
  /// (the exact 1-tree weight minus 2 Σ π); a check on the ascent, reported by tests.
  double lower_bound = 0.0;
};

/// `upper_bound`: the cost of a known tour of `problem` (Polyak step sizes need one).
CandidateSet alphaCandidates(const SymmetricProblem& problem, double upper_bound,
                             const CandidateOptions& options);

}  // namespace pose::planning::internal
