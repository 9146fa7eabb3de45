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
/// Otherwise iterated Lin–Kernighan (LKH-style, Helsgaun 2000) on a closed symmetric
/// problem every tour form is reduced to: symmetric costs stay as they are (a fixed end adds
/// the fixed edge end–start, a free end a zero-cost dummy node fixed next to the start);
/// asymmetric costs use the 2n-node transformation (node i → in_i, out_i joined by a fixed
/// edge; out_i–in_j costs c(i, j); a free end makes the edges into in_start free). Candidate
/// edges: the `neighbours` alpha-nearest from a minimum 1-tree after a short Held–Karp
/// subgradient ascent; the search runs on the ascent's penalised costs. The LK move is a
/// chain of sequential 3-opt steps (Helsgaun's Best3OptMove cases, made of array flips and
/// undone when the chain does not gain); fixed edges are never removed, so every tour maps
/// back. Between LK descents, double-bridge kicks (segments A B C D → A D C B, orientation
/// kept, so valid in the 2n form) whose cut edges come from a random walk on the candidate
/// graph, from edges drawn by cost² (the links between clusters), or from a window of tour
/// positions; a kicked tour is kept when not worse than the best.
///
/// Determinism: the result is a pure function of (costs, ends, options) when the run is
/// ended by max_iterations (no clock is read then, and nothing depends on the thread); a
/// deadline that cuts it makes it depend on machine speed.
#include <cstdint>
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
  /// Kicks (each followed by an LK descent) after the first descent; -1 = no limit (deadline
  /// only).
  int64_t max_iterations = -1;
  uint64_t seed = 1;
  /// Stop as soon as a tour costs at most this (for time-to-quality measurements);
  /// -infinity = never.
  double target_cost = -std::numeric_limits<double>::infinity();
  /// Previous order to start from (a permutation of 0..n-1; for open tours it must start at
  /// `start`, for a fixed end also end at `end`). Empty = nearest-neighbour start.
  std::vector<int> warm_start = {};
  /// Instances with at most this many nodes are solved exactly (Held–Karp, O(2^n n^2)).
  int exact_max_nodes = 12;
  /// Alpha-nearest candidate edges per node for the Lin–Kernighan moves.
  int neighbours = 7;
  /// Subgradient-ascent steps before the alpha values are taken (0: plain 1-tree).
  int ascent_iterations = 30;
};

struct TspResult {
  std::vector<int> order;     ///< visiting order; order[0] == ends.start
  double cost = 0.0;          ///< cost of `order` under the tour kind
  int64_t iterations = 0;     ///< kicks done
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
