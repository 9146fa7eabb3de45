// `pose tsp FILE`: solve a TSPLIB instance with the planner's tour solver.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.hpp"
#include "pose/core/error.hpp"
#include "pose/planning/tsp/tsp_solver.hpp"
#include "pose/planning/tsp/tsplib.hpp"

namespace pose::cli {
namespace {

struct TspArgs {
  std::string file;
  bool open = false;
  double time_ms = 50.0;
  int64_t iterations = -1;
  uint64_t seed = 1;
  bool json = false;
  bool print_tour = false;
};

int runTsp(const TspArgs& args) {
  if (std::isinf(args.time_ms) && args.iterations < 0) {
    throw InvalidArgument("pose tsp: --time-ms inf with --iterations -1 would search without end (give a finite "
                          "--time-ms or a number of --iterations)");
  }
  const planning::TsplibInstance inst = planning::readTsplib(args.file);
  const planning::TourEnds ends =
      args.open ? planning::TourEnds::openFrom(0) : planning::TourEnds::closed(0);
  planning::TspOptions options;
  options.time_limit_ms = args.time_ms;
  options.max_iterations = args.iterations;
  options.seed = args.seed;
  const planning::TspResult r = planning::solveTsp(inst.costs, ends, options);
  if (args.json) {
    // Contract: one line, read by the project's quality report and outside checks.
    std::printf("{\"n\": %d, \"length\": %.10g, \"ms\": %.3f}\n", inst.dimension, r.cost,
                r.elapsed_ms);
    return 0;
  }
  std::printf("%s: %d nodes (%s, %s), %s tour length %.10g in %.2f ms, %lld kicks%s\n",
              inst.name.c_str(), inst.dimension, inst.type.c_str(),
              inst.edge_weight_type.c_str(), args.open ? "open" : "closed", r.cost, r.elapsed_ms,
              static_cast<long long>(r.iterations), r.proven_optimal ? " (optimal)" : "");
  if (args.print_tour) {
    for (size_t k = 0; k < r.order.size(); ++k) std::printf("%s%d", k ? " " : "", r.order[k] + 1);
    std::printf("\n");
  }
  return 0;
}

}  // namespace

CommandRunner addTspCommand(CLI::App& app) {
  auto args = std::make_shared<TspArgs>();
  CLI::App* cmd = app.add_subcommand("tsp", "Solve a TSPLIB instance with the tour solver");
  cmd->add_option("file", args->file, "TSPLIB file (.tsp / .atsp)")->required();
  cmd->add_flag("--open", args->open, "open path from the first node, free end");
  cmd->add_option("--time-ms", args->time_ms, "deadline in milliseconds")->capture_default_str();
  cmd->add_option("--iterations", args->iterations,
                  "kicks, each followed by an LK descent (-1: until the deadline; fixed count = deterministic)")
      ->capture_default_str();
  cmd->add_option("--seed", args->seed, "random seed")->capture_default_str();
  cmd->add_flag("--json", args->json, "print one JSON line {\"n\", \"length\", \"ms\"}");
  cmd->add_flag("--tour", args->print_tour, "also print the tour (1-based node ids)");
  return [args] { return runTsp(*args); };
}

}  // namespace pose::cli
