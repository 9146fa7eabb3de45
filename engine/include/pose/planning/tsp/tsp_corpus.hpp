#pragma once
/// Tour problems as a caller posed them (matrix, ends, seed, budget, warm start), in a plain
/// text corpus: the planner's real cycles are dumped with POSE_TSP_DUMP=DIR and kept as a
/// benchmark (bench/data/planner_tsp_corpus.txt, read by pose_tsp_quality).
///
/// Format "POSE-TSP-CORPUS 1" (text, whitespace-separated, one problem after another):
///
///   POSE-TSP-CORPUS 1
///   # any number of comment lines
///   problem <name> <n> <kind: closed|open|fixed> <start> <end or -1> <seed> <iterations>
///   warm <n node indices>            (or "warm -" for none)
///   <n rows of n costs>              (row i: cost(i, 0) .. cost(i, n-1); diagonal 0)
///
/// Costs are written with 7 significant digits; a problem read back is the benchmark
/// instance (gaps are measured on the stored matrix, not on the planner's doubles).
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "pose/planning/tsp/cost_matrix.hpp"
#include "pose/planning/tsp/tsp_solver.hpp"

namespace pose::planning {

struct TspProblem {
  std::string name;               ///< no whitespace
  CostMatrix costs;
  TourEnds ends;
  uint64_t seed = 1;
  int64_t max_iterations = -1;    ///< the caller's budget (-1: it used a deadline)
  std::vector<int> warm_start;    ///< empty: none
};

/// Appends one problem (no header) to `out`.
void writeTspProblem(std::ostream& out, const TspProblem& problem);
/// Writes the header line "POSE-TSP-CORPUS 1".
void writeTspCorpusHeader(std::ostream& out);
/// Parses a corpus; `source` names it in errors. Throws FormatError("<source>: problem <k>
/// (<name>): ...") for a bad header, keyword, number, kind or end, and InvalidArgument from
/// CostMatrix for negative or non-finite costs.
std::vector<TspProblem> parseTspCorpus(const std::string& text, const std::string& source);
/// Reads a corpus file; throws IoError when it cannot be read.
std::vector<TspProblem> readTspCorpus(const std::string& path);

/// When the environment variable POSE_TSP_DUMP names a folder, appends the problem to
/// DIR/tsp_<pid>.txt (header written when the file is new) and returns true; else false.
/// Read at every call, so a test can set it; an unwritable folder throws IoError.
bool dumpTspProblemIfAsked(const CostMatrix& costs, const TourEnds& ends, const TspOptions& options);

}  // namespace pose::planning
