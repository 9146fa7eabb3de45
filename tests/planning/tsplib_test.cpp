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
  // Fuzz finding (tsplib harness): a 140-byte file declaring DIMENSION 77777773 with a full
  // matrix sized its weights by the declaration (n^2 = 6e15 doubles): std::bad_alloc. Memory
  // now follows the text read, so it is a FormatError at the first missing number.
  const std::string full =
      "NAME: f\nTYPE: ATSP\nDIMENSION: 77777773\nEDGE_WEIGHT_TYPE: EXPLICIT\nEDGE_WEIGHT_FORMAT: FULL_MATRIX\n"
      "EDGE_WEIGHT_SECTION\n0 1 2\n3 0 4\n5 6\n0\nEOF\n";
  expectFormatError(full, "big.atsp", "big.atsp:11: edge weight 'EOF' is not a number");
  // Fuzz finding (libFuzzer + UBSan, tsplib harness): DISPLAY_DATA_SECTION counted its
  // 3 · DIMENSION numbers in an int, which overflowed for DIMENSION 777770773.
  const std::string display = "NAME: f\nTYPE: ATSP\nDIMENSION: 777770773\nDISPLAY_DATA_SECTION\n5 6\n0\nEF\n";
  expectFormatError(display, "display.atsp", "display.atsp:7: display data 'EF' is not a number");
  const std::string coords = "NAME: c\nTYPE: TSP\nDIMENSION: 2000000000\nEDGE_WEIGHT_TYPE: EUC_2D\n"
                             "NODE_COORD_SECTION\n1 0 0\n2 1 1\n";
  expectFormatError(coords, "big.tsp", "big.tsp:7: file ends while reading node id");
}

}  // namespace
}  // namespace pose::planning
