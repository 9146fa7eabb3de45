#pragma once
/// Reader for TSPLIB 95 instances (Reinelt 1991): TYPE TSP/ATSP; EDGE_WEIGHT_TYPE EUC_2D,
/// CEIL_2D, ATT, GEO (node coordinates, TSPLIB's integer distance functions) or EXPLICIT
/// (FULL_MATRIX, UPPER_ROW, LOWER_ROW, UPPER_DIAG_ROW, LOWER_DIAG_ROW, UPPER_COL,
/// LOWER_COL). "KEY: value", "KEY : value" and "KEY :value" are all accepted.
#include <string>
#include <string_view>
#include <vector>

#include "pose/planning/tsp/cost_matrix.hpp"

namespace pose::planning {

struct TsplibInstance {
  std::string name;
  std::string type;              ///< "TSP" or "ATSP"
  std::string edge_weight_type;  ///< e.g. "EUC_2D"
  int dimension = 0;
  CostMatrix costs;              ///< integer TSPLIB distances, as doubles
};

/// Parses TSPLIB text; `source` names it in errors. Throws FormatError("<source>:<line>:
/// ...") for unknown or missing keywords, unsupported types, bad or missing numbers.
TsplibInstance parseTsplib(std::string_view text, const std::string& source);
/// Reads and parses a file; throws IoError when it cannot be read.
TsplibInstance readTsplib(const std::string& path);

}  // namespace pose::planning
