#pragma once
/// Tour solver for the planner's viewpoint ordering (POSE Sec. IV-E, after SEDEM): open or
/// closed, symmetric or asymmetric, anytime, deterministic for a seed, warm-startable.
///
/// Planner-facing API:
///
///   TspResult r = solveTsp(costs, TourEnds::openFrom(robot_node), {.time_limit_ms = 20,
///                          .warm_start = previous_order});
///   r.order  // visiting order, r.order[0] == robot_node
///   r.cost   // sum of cost(order[k], order[k+1]) (+ the return edge for a closed tour)
///
/// Method: for n <= TspOptions::exact_max_nodes the Held–Karp dynamic programme (optimal).
/// Otherwise iterated local search on the tour array — nearest-neighbour (or warm) start,
/// 2-opt, Or-opt (segments of 1–3, both orientations) and Or-3opt segment exchange
/// (orientation-preserving, the asymmetric workhorse) over neighbour lists with don't-look
/// bits and gain pruning, then local double-bridge kicks accepted when not worse — until
/// the iteration budget or the deadline. Every form is solved as a closed asymmetric tour:
/// a free end becomes a zero-cost return column (the FUEL/LKH encoding), a fixed end a
/// forced return edge end → start. Moves keep the start node at array position 0, so a
/// reversed segment never contains it and asymmetric costs are exact (prefix sums of the
/// forward and backward segment costs).
///
/// Determinism: the result is a pure function of (costs, ends, options) when the run is
/// ended by max_iterations; a deadline that cuts it makes it depend on machine speed.
#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "pose/planning/tsp/cost_matrix.hpp"

namespace pose::planning {

/// Which tour is wanted.
enum class TourKind : uint8_t {
  kClosed,        ///< cycle through all nodes, returning to start
  kOpenFreeEnd,   ///< path from start through all nodes, ending anywhere
  kOpenFixedEnd,  ///< path from start through all nodes, ending at `end`
};

struct TourEnds {
  TourKind kind = TourKind::kClosed;
  int start = 0;  ///< first node of the order (for a closed tour, only where it is cut)
  int end = -1;   ///< last node; used only by kOpenFixedEnd
  static TourEnds closed(int start = 0) { return {TourKind::kClosed, start, -1}; }
  static TourEnds openFrom(int start) { return {TourKind::kOpenFreeEnd, start, -1}; }
  static TourEnds openBetween(int start, int end) { return {TourKind::kOpenFixedEnd, start, end}; }
};

struct TspOptions {
  /// Wall-clock budget; the best tour so far is returned when it expires. At least one
  /// full local search always runs. Infinity = no deadline.
  double time_limit_ms = 50.0;
  /// Perturbation rounds after the first local search; -1 = no limit (deadline only).
  int64_t max_iterations = -1;
  uint64_t seed = 1;
  /// Previous order to start from (a permutation of 0..n-1; for open tours it must start at
  /// `start`, for a fixed end also end at `end`). Empty = nearest-neighbour start.
  std::vector<int> warm_start = {};
  /// Instances with at most this many nodes are solved exactly (Held–Karp, O(2^n n^2)).
  int exact_max_nodes = 12;
  /// Candidate neighbours per node for 2-opt / Or-opt.
  int neighbours = 10;
  /// Asked between perturbation rounds (with the deadline); true stops the search with the
  /// best tour so far, e.g. when the caller has gone away. Empty: never.
  std::function<bool()> should_stop = {};
};

struct TspResult {
  std::vector<int> order;     ///< visiting order; order[0] == ends.start
  double cost = 0.0;          ///< cost of `order` under the tour kind
  int64_t iterations = 0;     ///< perturbation rounds done
  double elapsed_ms = 0.0;    ///< wall-clock time spent
  bool proven_optimal = false;///< solved exactly
};

/// Solves the tour problem. Throws InvalidArgument for a start/end outside [0, n), a fixed
/// end equal to the start (n > 1), or a malformed warm start, naming the bad value.
/// n = 0 gives an empty order, n = 1 the single node, both with cost 0.
TspResult solveTsp(const CostMatrix& costs, const TourEnds& ends, const TspOptions& options = {});

/// Held–Karp exact solution (also used by solveTsp for tiny n). Throws InvalidArgument for
/// n > kMaxExactNodes.
inline constexpr int kMaxExactNodes = 16;
TspResult solveTspExact(const CostMatrix& costs, const TourEnds& ends);

/// Cost of `order` under `ends.kind` (closed adds the return edge). No validation.
double tourCost(const CostMatrix& costs, const std::vector<int>& order, TourKind kind);

/// Throws InvalidArgument unless `ends` is valid for an n-node problem.
void validateEnds(const TourEnds& ends, int n);

}  // namespace pose::planning
