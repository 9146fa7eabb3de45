#include "pose/planning/tsp/tsplib.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "pose/core/error.hpp"

namespace pose::planning {
namespace {

TEST(Tsplib, ParsesEuc2dWithAnyHeaderSpacingAndRoundsToNearest) {
  const char* text =
      "NAME : tiny\nCOMMENT: three points\nTYPE:TSP\nDIMENSION :3\n"
      "EDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 3.0 4.4\n3 0.0 2.5e+00\nEOF\n";
  const TsplibInstance inst = parseTsplib(text, "tiny.tsp");
  EXPECT_EQ(inst.name, "tiny");
  EXPECT_EQ(inst.dimension, 3);
  EXPECT_EQ(inst.costs(0, 1), 5.0);  // sqrt(9 + 19.36) = 5.33 -> 5
  EXPECT_EQ(inst.costs(0, 2), 3.0);  // 2.5 -> nint = 3
  EXPECT_EQ(inst.costs(1, 2), 4.0);  // sqrt(9 + 3.61) = 3.55 -> 4
}

TEST(Tsplib, CeilAndAttDistances) {
  const TsplibInstance ceil = parseTsplib(
      "NAME: c\nTYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: CEIL_2D\nNODE_COORD_SECTION\n1 0 0\n2 1 1\nEOF\n", "c");
  EXPECT_EQ(ceil.costs(0, 1), 2.0);  // ceil(1.414)
  const TsplibInstance att = parseTsplib(
      "NAME: a\nTYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: ATT\nNODE_COORD_SECTION\n1 0 0\n2 10 0\nEOF\n", "a");
  // r = sqrt(100 / 10) = 3.162, nint = 3 < r -> 4
  EXPECT_EQ(att.costs(0, 1), 4.0);
}

TEST(Tsplib, ExplicitMatrices) {
  const TsplibInstance full = parseTsplib(
      "NAME: f\nTYPE: ATSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\n"
      "EDGE_WEIGHT_SECTION\n0 1 2\n3 0 4\n5 6\n0\nEOF\n", "f");
  EXPECT_EQ(full.costs(1, 0), 3.0);
  EXPECT_EQ(full.costs(2, 1), 6.0);
  EXPECT_FALSE(full.costs.isSymmetric());
  const TsplibInstance upper = parseTsplib(
      "NAME: u\nTYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: UPPER_ROW\n"
      "EDGE_WEIGHT_SECTION\n7 8\n9\nEOF\n", "u");
  EXPECT_EQ(upper.costs(0, 1), 7.0);
  EXPECT_EQ(upper.costs(2, 0), 8.0);
  EXPECT_EQ(upper.costs(2, 1), 9.0);
  const TsplibInstance lower_diag = parseTsplib(
      "NAME: l\nTYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: LOWER_DIAG_ROW\n"
      "EDGE_WEIGHT_SECTION\n0 7 0 8 9 0\nEOF\n", "l");
  EXPECT_EQ(lower_diag.costs(1, 0), 7.0);
  EXPECT_EQ(lower_diag.costs(0, 2), 8.0);
  EXPECT_EQ(lower_diag.costs(1, 2), 9.0);
}

/// The FormatError parseTsplib raises for `text` read as `name`, or "no error".
std::string formatError(const std::string& text, const std::string& name) {
  try {
    (void)parseTsplib(text, name);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "no error";
}

void expectFormatError(const std::string& text, const std::string& name, const std::string& expected) {
  const std::string got = formatError(text, name);
  EXPECT_NE(got.find(expected), std::string::npos) << "expected '" << expected << "' in: " << got;
}

TEST(Tsplib, BadFilesNameTheSourceAndLine) {
  expectFormatError("NAME: x\nTYPE: TSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EUC_2D\nNODE_COORD_SECTION\n1 0 0\n2 1 1\n",
                    "bad.tsp", "bad.tsp:7: file ends while reading node id");
  expectFormatError("NAME: x\nFOO: 1\n", "bad.tsp", "bad.tsp:2: unknown keyword 'FOO'");
  expectFormatError("NAME: x\nTYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: XRAY\nNODE_COORD_SECTION\n1 0 0\n2 1 q\n",
                    "bad.tsp", "'q' is not a number");
  expectFormatError("NAME: x\nTYPE: TSP\nNODE_COORD_SECTION\n", "bad.tsp", "DIMENSION missing");
  expectFormatError("NAME: x\nTYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: XRAY\nNODE_COORD_SECTION\n1 0 0\n2 1 1\nEOF\n",
                    "bad.tsp", "EDGE_WEIGHT_TYPE 'XRAY' is not supported");
  EXPECT_THROW(readTsplib("/nonexistent/file.tsp"), IoError);
  expectFormatError("NAME: x\nTYPE: TSP\nDIMENSION: 2\nEDGE_WEIGHT_TYPE: EUC_2D\nNODE_COORD_SECTION\n1 0 0\n1 1 1\n",
                    "bad.tsp", "bad.tsp:7: bad or repeated node id 1");
  expectFormatError("NAME: x\nDIMENSION: 99999999999\n", "bad.tsp",
                    "bad.tsp:2: DIMENSION '99999999999' is out of range (at most 2147483647)");
  expectFormatError("NAME: x\nDIMENSION: -3\n", "bad.tsp", "bad.tsp:2: DIMENSION '-3' is not a non-negative integer");
}

TEST(Tsplib, ADimensionTheDataCannotHoldFailsAtTheDataNotInAnAllocation) {
  // Fuzz findings (tsplib harness): a 140-byte file declaring DIMENSION 77777773 with a full
  // matrix sized its weights by the declaration (n^2 = 6e15 doubles): std::bad_alloc; and
  // DISPLAY_DATA_SECTION counted its 3 · DIMENSION numbers in an int, which overflowed for
  // DIMENSION 777770773. Memory follows the text read; and a DIMENSION past what the dense
  // cost matrix takes is refused where it is declared.
  const std::string full =
      "NAME: f\nTYPE: ATSP\nDIMENSION: 3\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\n"
      "EDGE_WEIGHT_SECTION\n0 1 2\n3 0 4\n5 6\nEOF\n";
  expectFormatError(full, "short.atsp", "short.atsp:10: edge weight 'EOF' is not a number");
  for (const char* n : {"77777773", "777770773", "2000000000", "10001"}) {
    const std::string big = std::string("NAME: f\nTYPE: ATSP\nDIMENSION: ") + n +
                            "\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\nEDGE_WEIGHT_SECTION\n0 1\n";
    expectFormatError(big, "big.atsp",
                      std::string("big.atsp:3: DIMENSION ") + n + " is past the 10000 nodes the solver takes");
  }
  // A real 100 000-node coordinate file: 80 GB of dense costs, std::bad_alloc before.
  std::string coords = "NAME: c\nTYPE: TSP\nDIMENSION: 100000\nEDGE_WEIGHT_TYPE: EUC_2D\nNODE_COORD_SECTION\n";
  for (int k = 1; k <= 100000; ++k) coords += std::to_string(k) + " " + std::to_string(k % 1000) + " 0\n";
  expectFormatError(coords + "EOF\n", "big.tsp", "big.tsp:3: DIMENSION 100000 is past the 10000 nodes");
  EXPECT_THROW(CostMatrix::fromFunction(kMaxCostMatrixNodes + 1, [](int, int) { return 1.0; }), InvalidArgument);
}

}  // namespace
}  // namespace pose::planning
