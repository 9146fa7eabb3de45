// Tour-solver quality report: gap to the proven optimum on TSPLIB instances, and gap of a
// short run to a long run of the same solver on random open / asymmetric instances.
// Prints markdown tables (pasted into docs/benchmarks.md).
//
//   build/bin/pose_tsp_quality --tsplib ../shared/data/tsplib [--time-ms 50]
//                              [--random-time-ms 10] [--reference-s 10]
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "pose/core/error.hpp"
#include "pose/core/random.hpp"
#include "pose/planning/tsp/tsp_solver.hpp"
#include "pose/planning/tsp/tsplib.hpp"

namespace {

using pose::planning::CostMatrix;
using pose::planning::TourEnds;
using pose::planning::TspOptions;
using pose::planning::solveTsp;

struct Optimum {
  std::string name;
  double length;
};

std::vector<Optimum> readOptima(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw pose::IoError("cannot open '" + path + "'");
  std::vector<Optimum> out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    Optimum o;
    if (fields >> o.name >> o.length) out.push_back(o);
  }
  return out;
}

/// Random instance in a 100 × 100 square; asymmetric adds a per-pair turning cost in [0, 30).
CostMatrix randomInstance(int n, bool asymmetric, uint64_t seed) {
  std::vector<double> x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x[i] = 100.0 * pose::uniformFromCounter(seed, 0, static_cast<uint64_t>(i));
    y[i] = 100.0 * pose::uniformFromCounter(seed, 1, static_cast<uint64_t>(i));
  }
  return CostMatrix::fromFunction(n, [&](int i, int j) {
    const double turn =
        asymmetric ? 30.0 * pose::uniformFromCounter(seed, 2, static_cast<uint64_t>(i * n + j)) : 0.0;
    return std::hypot(x[i] - x[j], y[i] - y[j]) + turn;
  });
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Tour-solver quality report"};
  std::string dir;
  double time_ms = 50.0, random_time_ms = 10.0, reference_s = 10.0;
  app.add_option("--tsplib", dir, "folder with *.tsp and OPTIMA.txt")->required();
  app.add_option("--time-ms", time_ms, "deadline per TSPLIB instance")->capture_default_str();
  app.add_option("--random-time-ms", random_time_ms, "deadline per random instance")->capture_default_str();
  app.add_option("--reference-s", reference_s, "reference run per random instance")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  try {
    std::printf("TSPLIB, closed tours, %.0f ms deadline, seed 1, one thread\n\n", time_ms);
    std::printf("| instance | n | optimum | ours | gap %% | ms |\n|---|---:|---:|---:|---:|---:|\n");
    double gap_sum = 0.0, gap_max = 0.0;
    const std::vector<Optimum> optima = readOptima(dir + "/OPTIMA.txt");
    for (const Optimum& o : optima) {
      const auto inst = pose::planning::readTsplib(dir + "/" + o.name + ".tsp");
      const auto r = solveTsp(inst.costs, TourEnds::closed(0), {.time_limit_ms = time_ms});
      const double gap = 100.0 * (r.cost - o.length) / o.length;
      gap_sum += gap;
      gap_max = std::max(gap_max, gap);
      std::printf("| %s | %d | %.0f | %.0f | %.2f | %.1f |\n", o.name.c_str(), inst.dimension,
                  o.length, r.cost, gap, r.elapsed_ms);
    }
    std::printf("\nmean gap %.3f %%, worst %.3f %% over %zu instances\n\n",
                gap_sum / static_cast<double>(optima.size()), gap_max, optima.size());

    std::printf("Random instances: %.0f ms run vs best of a %.0f s run (same solver, seed 2)\n\n",
                random_time_ms, reference_s);
    std::printf("| instance | n | reference | %.0f ms run | gap %% | ms |\n|---|---:|---:|---:|---:|---:|\n",
                random_time_ms);
    for (int n : {100, 200}) {
      for (bool asymmetric : {false, true}) {
        const CostMatrix c = randomInstance(n, asymmetric, static_cast<uint64_t>(n) + asymmetric);
        const TourEnds ends = TourEnds::openFrom(0);
        const auto ref = solveTsp(c, ends, {.time_limit_ms = reference_s * 1000.0, .seed = 2});
        const auto quick = solveTsp(c, ends, {.time_limit_ms = random_time_ms});
        std::printf("| %s open %d | %d | %.2f | %.2f | %.2f | %.1f |\n",
                    asymmetric ? "asymmetric" : "euclidean", n, n, ref.cost, quick.cost,
                    100.0 * (quick.cost - ref.cost) / ref.cost, quick.elapsed_ms);
      }
    }
  } catch (const pose::Error& e) {
    std::fprintf(stderr, "pose_tsp_quality: %s\n", e.what());
    return 1;
  }
  return 0;
}
