// White-box checks of the tour solver's private parts (engine/src/planning/tsp): the
// symmetric reduction, the alpha candidates and the Lin–Kernighan moves and kicks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "candidates.hpp"
#include "lin_kernighan.hpp"
#include "symmetric_reduction.hpp"
#include "tsp_random.hpp"

namespace pose::planning::internal {
namespace {

/// Relative tolerance on tracked tour costs (sums of ~1e3 doubles).
constexpr double kRelativeCostTolerance = 1e-9;

/// Points in clusters of ~10 (the planner's shape), with a random per-pair term when
/// asymmetric.
CostMatrix clustered(int n, bool asymmetric, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> centre(0.0, 100.0), spread(-3.0, 3.0), extra(0.0, 5.0);
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    if (i % 10 == 0) {
      x[i] = centre(rng);
      y[i] = centre(rng);
    } else {
      x[i] = x[i - i % 10] + spread(rng);
      y[i] = y[i - i % 10] + spread(rng);
    }
  }
  std::vector<double> turn(static_cast<size_t>(n) * static_cast<size_t>(n), 0.0);
  if (asymmetric) {
    for (double& t : turn) t = extra(rng);
  }
  return CostMatrix::fromFunction(n, [&](int i, int j) {
    return std::hypot(x[i] - x[j], y[i] - y[j]) + turn[static_cast<size_t>(i) * static_cast<size_t>(n) + static_cast<size_t>(j)];
  });
}

/// A valid tour of the reduced problem: a permutation whose fixed edges are all tour edges
/// and which uses no forbidden edge.
void expectValidSymmetricTour(const SymmetricProblem& p, const std::vector<int>& tour) {
  const int n = p.size();
  ASSERT_EQ(static_cast<int>(tour.size()), n);
  std::vector<int> sorted = tour, pos(n);
  std::sort(sorted.begin(), sorted.end());
  for (int k = 0; k < n; ++k) ASSERT_EQ(sorted[k], k) << "not a permutation";
  for (int k = 0; k < n; ++k) pos[tour[k]] = k;
  for (int u = 0; u < n; ++u) {
    for (const int v : p.fixedPartners(u)) {
      if (v < 0) continue;
      const int d = std::abs(pos[u] - pos[v]);
      EXPECT_TRUE(d == 1 || d == n - 1) << "fixed edge " << u << "-" << v << " lost";
    }
  }
  for (int k = 0; k < n; ++k) EXPECT_FALSE(p.forbidden(tour[k], tour[(k + 1) % n])) << "forbidden edge used";
}

struct Case {
  bool asymmetric;
  TourEnds ends;
};

std::vector<Case> allCases(int n) {
  std::vector<Case> out;
  for (bool asym : {false, true}) {
    out.push_back({asym, TourEnds::closed(1)});
    out.push_back({asym, TourEnds::openFrom(2)});
    out.push_back({asym, TourEnds::openBetween(3, n - 1)});
  }
  return out;
}

TEST(TspLinKernighan, MovesKeepToursValidAndGainsExact) {
  // Every move's computed gain is what the tour really lost: the tracked cost equals the
  // recomputed one after each local search and each kick, over all six forms.
  std::mt19937_64 rng(21);
  int searched = 0;
  for (int n : {13, 40, 97}) {
    for (const Case& k : allCases(n)) {
      const CostMatrix c = clustered(n, k.asymmetric, rng);
      const SymmetricProblem p(c, k.ends);
      std::vector<int> order(n);
      for (int i = 0; i < n; ++i) order[i] = i;
      std::swap(order[0], order[k.ends.start]);
      if (k.ends.kind == TourKind::kOpenFixedEnd) std::swap(order[n - 1], *std::find(order.begin(), order.end(), k.ends.end));
      std::shuffle(order.begin() + 1, order.end() - 1, rng);
      const std::vector<int> first = p.toTour(order);
      expectValidSymmetricTour(p, first);
      CandidateSet cand = alphaCandidates(p, 1e9, {.per_node = 5, .ascent_iterations = 20});
      LinKernighan lk(p, std::move(cand.lists), cand.penalties, {});
      lk.setTour(first);
      uint64_t seed = 5;
      for (int round = 0; round < 40; ++round) {
        lk.optimize();
        const double exact = lk.exactCost();
        ASSERT_NEAR(lk.cost(), exact, kRelativeCostTolerance * exact) << "n " << n << " round " << round;
        expectValidSymmetricTour(p, lk.tour());
        const std::vector<int> back = p.toOrder(lk.tour());
        EXPECT_EQ(back.front(), k.ends.start);
        if (k.ends.kind == TourKind::kOpenFixedEnd) {
          EXPECT_EQ(back.back(), k.ends.end);
        }
        lk.kick(&seed);
        ASSERT_NEAR(lk.cost(), lk.exactCost(), kRelativeCostTolerance * exact);
        expectValidSymmetricTour(p, lk.tour());
      }
      ++searched;
    }
  }
  EXPECT_EQ(searched, 18);
}

TEST(TspLinKernighan, ReductionPreservesTourCosts) {
  // The symmetric tour of an order costs what the order costs in its own tour kind.
  std::mt19937_64 rng(22);
  for (int n : {5, 30}) {
    for (const Case& k : allCases(n)) {
      const CostMatrix c = clustered(n, k.asymmetric, rng);
      const SymmetricProblem p(c, k.ends);
      std::vector<int> order(n);
      for (int i = 0; i < n; ++i) order[i] = i;
      std::swap(order[0], order[k.ends.start]);
      if (k.ends.kind == TourKind::kOpenFixedEnd) std::swap(order[n - 1], *std::find(order.begin(), order.end(), k.ends.end));
      std::shuffle(order.begin() + 1, order.end() - 1, rng);
      const std::vector<int> tour = p.toTour(order);
      double sym = 0.0;
      for (size_t i = 0; i < tour.size(); ++i) sym += p.cost(tour[i], tour[(i + 1) % tour.size()]);
      double expected = tourCost(c, order, k.ends.kind);
      if (k.ends.kind == TourKind::kOpenFixedEnd && !k.asymmetric) expected += c(k.ends.end, k.ends.start);
      EXPECT_NEAR(sym, expected, 1e-9 * expected);
      EXPECT_EQ(p.toOrder(tour), order);
      // Any rotation and the mirror image map back to the same order.
      std::vector<int> turned = tour;
      std::rotate(turned.begin(), turned.begin() + 3, turned.end());
      std::reverse(turned.begin(), turned.end());
      std::vector<int> mirrored = order;  // a closed symmetric tour may come back either way
      std::reverse(mirrored.begin() + 1, mirrored.end());
      const std::vector<int> back = p.toOrder(turned);
      if (k.ends.kind == TourKind::kClosed && !k.asymmetric) {
        EXPECT_TRUE(back == order || back == mirrored);
      } else {
        EXPECT_EQ(back, order);
      }
    }
  }
}

TEST(TspLinKernighan, AscentBoundIsBelowTheOptimumAndCandidatesAreAllowed) {
  std::mt19937_64 rng(23);
  for (bool asym : {false, true}) {
    const int n = 11;  // small enough for Held–Karp
    const CostMatrix c = clustered(n, asym, rng);
    const TourEnds ends = TourEnds::closed(0);
    const SymmetricProblem p(c, ends);
    const double optimum = solveTspExact(c, ends).cost;
    const CandidateSet cand = alphaCandidates(p, 2.0 * optimum, {.per_node = 5, .ascent_iterations = 50});
    EXPECT_LE(cand.lower_bound, optimum * (1.0 + 1e-9));
    EXPECT_GT(cand.lower_bound, 0.8 * optimum) << "ascent bound too weak";
    for (int u = 0; u < p.size(); ++u) {
      EXPECT_FALSE(cand.lists[u].empty());
      for (const int v : cand.lists[u]) {
        EXPECT_NE(u, v);
        EXPECT_FALSE(p.forbidden(u, v));
        EXPECT_FALSE(p.isFixed(u, v));
      }
    }
  }
}

}  // namespace
}  // namespace pose::planning::internal
