#include "pose/planning/tsp/tsp_solver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <string>
#include <thread>

#include "pose/core/error.hpp"
#include "pose/planning/tsp/tsplib.hpp"

namespace pose::planning {
namespace {

constexpr double kCostTolerance = 1e-9;

CostMatrix randomEuclidean(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 100.0);
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = u(rng);
    y[i] = u(rng);
  }
  return CostMatrix::fromFunction(n, [&](int i, int j) { return std::hypot(x[i] - x[j], y[i] - y[j]); });
}

/// Euclidean travel plus a direction-dependent turning term: asymmetric, like the planner's.
CostMatrix randomAsymmetric(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 100.0), extra(0.0, 30.0);
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = u(rng);
    y[i] = u(rng);
  }
  std::vector<double> turn(static_cast<size_t>(n) * static_cast<size_t>(n));
  for (double& t : turn) t = extra(rng);
  return CostMatrix::fromFunction(n, [&](int i, int j) {
    return std::hypot(x[i] - x[j], y[i] - y[j]) + turn[static_cast<size_t>(i) * static_cast<size_t>(n) + static_cast<size_t>(j)];
  });
}

/// Brute force over all orders (n <= 8): the reference for the Held–Karp reference.
double bruteForce(const CostMatrix& c, const TourEnds& ends) {
  const int n = c.size();
  std::vector<int> rest;
  for (int v = 0; v < n; ++v)
    if (v != ends.start) rest.push_back(v);
  double best = std::numeric_limits<double>::infinity();
  do {
    std::vector<int> order = {ends.start};
    order.insert(order.end(), rest.begin(), rest.end());
    if (ends.kind == TourKind::kOpenFixedEnd && order.back() != ends.end) continue;
    best = std::min(best, tourCost(c, order, ends.kind));
  } while (std::next_permutation(rest.begin(), rest.end()));
  return best;
}

void expectValidOrder(const std::vector<int>& order, int n, const TourEnds& ends) {
  ASSERT_EQ(static_cast<int>(order.size()), n);
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (int k = 0; k < n; ++k) ASSERT_EQ(sorted[k], k) << "not a permutation";
  EXPECT_EQ(order.front(), ends.start);
  if (ends.kind == TourKind::kOpenFixedEnd) {
    EXPECT_EQ(order.back(), ends.end);
  }
}

std::vector<TourEnds> allEnds(int n, std::mt19937_64& rng) {
  const int s = static_cast<int>(rng() % static_cast<uint64_t>(n));
  int e = static_cast<int>(rng() % static_cast<uint64_t>(n - 1));
  if (e >= s) ++e;
  return {TourEnds::closed(s), TourEnds::openFrom(s), TourEnds::openBetween(s, e)};
}

TEST(HeldKarp, EqualsBruteForce) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 2 + trial % 7;  // 2..8
    const CostMatrix c = trial % 2 ? randomAsymmetric(n, rng) : randomEuclidean(n, rng);
    for (const TourEnds& ends : allEnds(n, rng)) {
      const TspResult r = solveTspExact(c, ends);
      expectValidOrder(r.order, n, ends);
      EXPECT_NEAR(r.cost, bruteForce(c, ends), kCostTolerance);
      EXPECT_NEAR(r.cost, tourCost(c, r.order, ends.kind), kCostTolerance);
    }
  }
}

TEST(TspSolver, HeuristicMatchesHeldKarpOnSmallInstances) {
  // 300 instances × 3 tour kinds, n in 4..12, symmetric and asymmetric; exact solving is
  // switched off so the local search itself is checked.
  std::mt19937_64 rng(11);
  TspOptions heuristic{.time_limit_ms = std::numeric_limits<double>::infinity(),
                       .max_iterations = 100, .exact_max_nodes = 0};
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 4 + trial % 9;
    const CostMatrix c = trial % 2 ? randomAsymmetric(n, rng) : randomEuclidean(n, rng);
    for (const TourEnds& ends : allEnds(n, rng)) {
      heuristic.seed = static_cast<uint64_t>(trial);
      const TspResult r = solveTsp(c, ends, heuristic);
      const TspResult exact = solveTspExact(c, ends);
      expectValidOrder(r.order, n, ends);
      ASSERT_NEAR(r.cost, exact.cost, kCostTolerance)
          << "trial " << trial << " n " << n << " kind " << static_cast<int>(ends.kind);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 900);
}

/// The closed tour cut at its start: drop the longer of the two start edges (for a
/// symmetric matrix either cut, read from the start, is an open path).
std::pair<std::vector<int>, double> cutAtStart(const CostMatrix& c, const TspResult& closed) {
  const int s = closed.order.front();
  const double into = c(closed.order.back(), s), out = c(s, closed.order[1]);
  std::vector<int> path = closed.order;
  if (out > into) std::reverse(path.begin() + 1, path.end());  // drop s -> order[1]
  return {path, closed.cost - std::max(into, out)};
}

TEST(TspSolver, OpenPathIsNeverWorseThanTheCutClosedTour) {
  // A closed tour cut at the start is a valid open path, so the open solve must do at least
  // as well: here on sizes where both runs converge within the budget.
  std::mt19937_64 rng(3);
  const TspOptions options{.time_limit_ms = std::numeric_limits<double>::infinity(),
                           .max_iterations = 500};
  for (int n : {15, 30, 45, 60}) {
    for (int rep = 0; rep < 4; ++rep) {
      const CostMatrix c = randomEuclidean(n, rng);
      const int s = static_cast<int>(rng() % static_cast<uint64_t>(n));
      const auto [path, cut] = cutAtStart(c, solveTsp(c, TourEnds::closed(s), options));
      EXPECT_NEAR(tourCost(c, path, TourKind::kOpenFreeEnd), cut, kCostTolerance);
      const TspResult open = solveTsp(c, TourEnds::openFrom(s), options);
      expectValidOrder(open.order, n, TourEnds::openFrom(s));
      EXPECT_LE(open.cost, cut + kCostTolerance) << "n " << n << " rep " << rep;
    }
  }
}

TEST(TspSolver, OpenPathWarmStartedFromTheCutClosedTourOnlyImproves) {
  // On larger instances the guarantee is structural: warm-started from the cut tour, the
  // open search never returns anything longer.
  std::mt19937_64 rng(4);
  for (int n : {120, 250}) {
    const CostMatrix c = randomEuclidean(n, rng);
    const TspResult closed = solveTsp(c, TourEnds::closed(0), {.time_limit_ms = 1e9, .max_iterations = 500});
    const auto [path, cut] = cutAtStart(c, closed);
    const TspResult open = solveTsp(c, TourEnds::openFrom(0),
                                    {.time_limit_ms = 1e9, .max_iterations = 500, .warm_start = path});
    EXPECT_LE(open.cost, cut + kCostTolerance) << "n " << n;
  }
}

TEST(TspSolver, FixedEndpointsAreRespectedOnLargeInstances) {
  std::mt19937_64 rng(5);
  for (int n : {20, 80, 200}) {
    const CostMatrix c = randomAsymmetric(n, rng);
    const TourEnds ends = TourEnds::openBetween(3, n - 2);
    const TspResult r = solveTsp(c, ends, {.time_limit_ms = 1e9, .max_iterations = 500});
    expectValidOrder(r.order, n, ends);
    EXPECT_NEAR(r.cost, tourCost(c, r.order, TourKind::kOpenFixedEnd), kCostTolerance);
  }
}

TEST(TspSolver, DeterministicForASeedAndIterationBudget) {
  std::mt19937_64 rng(9);
  const CostMatrix c = randomAsymmetric(150, rng);
  const TspOptions options{.time_limit_ms = std::numeric_limits<double>::infinity(),
                           .max_iterations = 400, .seed = 42};
  const TspResult a = solveTsp(c, TourEnds::openFrom(0), options);
  const TspResult b = solveTsp(c, TourEnds::openFrom(0), options);
  EXPECT_EQ(a.order, b.order);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.iterations, 400);
}

TEST(TspSolver, WarmStartIsUsedAndNeverMadeWorse) {
  std::mt19937_64 rng(13);
  const CostMatrix c = randomEuclidean(120, rng);
  const TspResult first = solveTsp(c, TourEnds::openFrom(0), {.time_limit_ms = 1e9, .max_iterations = 300});
  // Zero kicks: the result is the warm start after one LK descent.
  const TspResult again = solveTsp(c, TourEnds::openFrom(0),
                                   {.time_limit_ms = 1e9, .max_iterations = 0, .warm_start = first.order});
  EXPECT_LE(again.cost, first.cost + kCostTolerance);
  EXPECT_EQ(again.order, first.order);  // a local optimum stays put
}

TEST(TspSolver, AnytimeWithAZeroDeadline) {
  std::mt19937_64 rng(17);
  const CostMatrix c = randomEuclidean(200, rng);
  const TspResult r = solveTsp(c, TourEnds::closed(0), {.time_limit_ms = 0.0});
  expectValidOrder(r.order, 200, TourEnds::closed(0));
  EXPECT_EQ(r.iterations, 0);  // one local search, no kicks
}

TEST(TspSolver, TrivialSizes) {
  EXPECT_TRUE(solveTsp(CostMatrix(0, {}), TourEnds::closed(0)).order.empty());
  const TspResult one = solveTsp(CostMatrix(1, {0.0}), TourEnds::openFrom(0));
  EXPECT_EQ(one.order, std::vector<int>{0});
  EXPECT_EQ(one.cost, 0.0);
  const CostMatrix two = CostMatrix::fromRows(std::vector<std::vector<double>>{{0, 3}, {5, 0}});
  EXPECT_EQ(solveTsp(two, TourEnds::closed(1)).cost, 8.0);
  EXPECT_EQ(solveTsp(two, TourEnds::openFrom(1)).cost, 5.0);
  EXPECT_EQ(solveTsp(two, TourEnds::openBetween(0, 1)).order, (std::vector<int>{0, 1}));
}

TEST(TspSolver, AsymmetricHeuristicMatchesBruteForce) {
  // The 2n-node reduction and its moves against the plainest reference there is: every
  // order, for asymmetric instances up to 9 nodes, all three tour kinds.
  std::mt19937_64 rng(19);
  const TspOptions heuristic{.time_limit_ms = std::numeric_limits<double>::infinity(),
                             .max_iterations = 100, .exact_max_nodes = 0};
  int checked = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const int n = 4 + trial % 6;  // 4..9
    const CostMatrix c = randomAsymmetric(n, rng);
    ASSERT_FALSE(c.isSymmetric());
    for (const TourEnds& ends : allEnds(n, rng)) {
      const TspResult r = solveTsp(c, ends, heuristic);
      expectValidOrder(r.order, n, ends);
      EXPECT_NEAR(r.cost, bruteForce(c, ends), kCostTolerance) << "trial " << trial << " kind "
                                                                << static_cast<int>(ends.kind);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 72);
}

TEST(TspSolver, TsplibToursAreValidAndNearOptimalInEveryKind) {
  // Real instances (one uniform, one clustered drilling problem): valid tours of every kind,
  // and the closed tour at most 1 % above the proven optimum within a fixed budget.
  for (const auto& [name, optimum] : {std::pair{"berlin52", 7542.0}, std::pair{"pr76", 108159.0}}) {
    const TsplibInstance inst = readTsplib(std::string(POSE_TSP_TEST_DATA) + "/" + name + ".tsp");
    const int n = inst.dimension;
    const TspOptions budget{.time_limit_ms = std::numeric_limits<double>::infinity(), .max_iterations = 300};
    for (const TourEnds& ends : {TourEnds::closed(7), TourEnds::openFrom(7), TourEnds::openBetween(7, n - 3)}) {
      const TspResult r = solveTsp(inst.costs, ends, budget);
      expectValidOrder(r.order, n, ends);
      EXPECT_NEAR(r.cost, tourCost(inst.costs, r.order, ends.kind), kCostTolerance);
      if (ends.kind == TourKind::kClosed) {
        EXPECT_LE(r.cost, 1.01 * optimum) << name;
        EXPECT_GE(r.cost, optimum) << name;
      }
    }
  }
}

TEST(TspSolver, SameTourOnEveryRunAndThreadCount) {
  // The fixed-iteration mode is a pure function of its inputs: the same tour from one
  // thread, and from four threads solving the same problem at once.
  std::mt19937_64 rng(29);
  const CostMatrix sym = randomEuclidean(120, rng), asym = randomAsymmetric(90, rng);
  const TspOptions options{.time_limit_ms = std::numeric_limits<double>::infinity(), .max_iterations = 150,
                           .seed = 77};
  for (const CostMatrix* c : {&sym, &asym}) {
    for (const TourEnds& ends : {TourEnds::closed(3), TourEnds::openFrom(3), TourEnds::openBetween(3, 40)}) {
      const TspResult first = solveTsp(*c, ends, options);
      std::vector<TspResult> parallel(4);
      std::vector<std::thread> threads;
      for (auto& slot : parallel) threads.emplace_back([&, out = &slot] { *out = solveTsp(*c, ends, options); });
      for (auto& t : threads) t.join();
      for (const TspResult& r : parallel) {
        EXPECT_EQ(r.order, first.order);
        EXPECT_EQ(r.cost, first.cost);
        EXPECT_EQ(r.iterations, 150);
      }
      TspOptions other_seed = options;
      other_seed.seed = 78;
      EXPECT_EQ(solveTsp(*c, ends, other_seed).iterations, 150);
    }
  }
}

TEST(TspSolver, StopsAtTheTargetCost) {
  std::mt19937_64 rng(31);
  const CostMatrix c = randomEuclidean(150, rng);
  const TspOptions long_run{.time_limit_ms = std::numeric_limits<double>::infinity(), .max_iterations = 2000};
  const double good = solveTsp(c, TourEnds::closed(0), long_run).cost;
  TspOptions target = long_run;
  target.target_cost = good * 1.05;  // the first local search already gets there
  const TspResult r = solveTsp(c, TourEnds::closed(0), target);
  EXPECT_LE(r.cost, good * 1.05);
  EXPECT_LT(r.iterations, 2000);
}

TEST(TspSolver, BadInputGivesClearErrors) {
  auto message = [](auto&& fn) {
    try {
      fn();
    } catch (const InvalidArgument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  using Rows = std::vector<std::vector<double>>;
  EXPECT_NE(message([] { CostMatrix::fromRows(Rows{{0, 1}, {1}}); }).find("row 1"), std::string::npos);
  EXPECT_NE(message([] { CostMatrix::fromRows(Rows{{0, NAN}, {1, 0}}); }).find("cost(0, 1)"), std::string::npos);
  EXPECT_NE(message([] { CostMatrix::fromRows(Rows{{0, 1}, {-2, 0}}); }).find("cost(1, 0) = -2"), std::string::npos);
  const CostMatrix c = CostMatrix::fromRows(Rows{{0, 1, 2}, {1, 0, 1}, {2, 1, 0}});
  EXPECT_NE(message([&] { solveTsp(c, TourEnds::openFrom(3)); }).find("start = 3"), std::string::npos);
  EXPECT_NE(message([&] { solveTsp(c, TourEnds::openBetween(1, 1)); }).find("end = start"), std::string::npos);
  EXPECT_NE(message([&] { solveTsp(c, TourEnds::closed(0), {.warm_start = {0, 1, 1}}); }).find("appears twice"),
            std::string::npos);
  EXPECT_NE(message([&] { solveTsp(c, TourEnds::openFrom(0), {.warm_start = {1, 0, 2}}); }).find("starts at 1"),
            std::string::npos);
  EXPECT_NE(message([&] { solveTsp(c, TourEnds::closed(0), {.time_limit_ms = -1}); }).find("time_limit_ms"),
            std::string::npos);
  EXPECT_NE(message([&] { solveTsp(c, TourEnds::closed(0), {.ascent_iterations = -2}); }).find("ascent_iterations"),
            std::string::npos);
}

}  // namespace
}  // namespace pose::planning
