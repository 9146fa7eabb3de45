#include "pose/planning/tsp/tsp_corpus.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <sstream>

#include "pose/core/error.hpp"

namespace pose::planning {
namespace {

TspProblem sample() {
  TspProblem p;
  p.name = "tiny";
  p.costs = CostMatrix::fromRows(std::vector<std::vector<double>>{{0, 1.5, 2}, {3.25, 0, 1e6}, {0.001234567, 7, 0}});
  p.ends = TourEnds::openFrom(0);
  p.seed = 9;
  p.max_iterations = 200;
  p.warm_start = {0, 2, 1};
  return p;
}

std::string corpusText(const std::vector<TspProblem>& problems) {
  std::ostringstream out;
  writeTspCorpusHeader(out);
  out << "# a comment\n";
  for (const TspProblem& p : problems) writeTspProblem(out, p);
  return out.str();
}

std::string parseError(const std::string& text) {
  try {
    parseTspCorpus(text, "c.txt");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "no error";
}

TEST(TspCorpus, RoundTrip) {
  TspProblem closed = sample();
  closed.name = "ring";
  closed.ends = TourEnds::openBetween(2, 1);
  closed.warm_start.clear();
  closed.max_iterations = -1;
  const std::vector<TspProblem> back = parseTspCorpus(corpusText({sample(), closed}), "c.txt");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].name, "tiny");
  EXPECT_EQ(back[0].ends.kind, TourKind::kOpenFreeEnd);
  EXPECT_EQ(back[0].seed, 9u);
  EXPECT_EQ(back[0].max_iterations, 200);
  EXPECT_EQ(back[0].warm_start, (std::vector<int>{0, 2, 1}));
  EXPECT_EQ(back[0].costs(1, 2), 1e6);
  EXPECT_NEAR(back[0].costs(2, 0), 0.001234567, 1e-12);
  EXPECT_EQ(back[1].ends.kind, TourKind::kOpenFixedEnd);
  EXPECT_EQ(back[1].ends.start, 2);
  EXPECT_EQ(back[1].ends.end, 1);
  EXPECT_TRUE(back[1].warm_start.empty());
  EXPECT_EQ(back[1].max_iterations, -1);
}

TEST(TspCorpus, BadInputIsNamed) {
  const std::string good = corpusText({sample()});
  EXPECT_NE(parseError("POSE-TSP-CORPUS 2\n").find("not a POSE-TSP-CORPUS 1"), std::string::npos);
  std::string bad_kind = good;
  bad_kind.replace(bad_kind.find(" open "), 6, " loop ");
  EXPECT_NE(parseError(bad_kind).find("problem 0 (tiny): kind 'loop'"), std::string::npos);
  const std::string truncated = good.substr(0, good.size() - 4);
  EXPECT_NE(parseError(truncated).find("cannot read cost"), std::string::npos);
  std::string bad_start = good;
  bad_start.replace(bad_start.find(" open 0 "), 8, " open 7 ");
  EXPECT_NE(parseError(bad_start).find("start = 7"), std::string::npos);
  EXPECT_THROW(parseTspCorpus(good + "problem x 2 closed 0 -1 1 0\nwarm -\n0 -1\n1 0\n", "c"), InvalidArgument);
  EXPECT_THROW(readTspCorpus("/nonexistent/corpus.txt"), IoError);
}

TEST(TspCorpus, DumpAppendsWhenAsked) {
  const char* tmp = std::getenv("POSE_TEST_TMP");
  const std::filesystem::path dir = std::filesystem::path(tmp ? tmp : "/tmp") / "tsp_dump_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const TspProblem p = sample();
  const TspOptions options{.max_iterations = 200, .seed = 9, .warm_start = p.warm_start};
  ::unsetenv("POSE_TSP_DUMP");
  EXPECT_FALSE(dumpTspProblemIfAsked(p.costs, p.ends, options));
  ::setenv("POSE_TSP_DUMP", dir.c_str(), 1);
  EXPECT_TRUE(dumpTspProblemIfAsked(p.costs, p.ends, options));
  EXPECT_TRUE(dumpTspProblemIfAsked(p.costs, p.ends, options));
  ::unsetenv("POSE_TSP_DUMP");
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files.push_back(e.path());
  ASSERT_EQ(files.size(), 1u);
  const std::vector<TspProblem> back = readTspCorpus(files[0].string());
  ASSERT_EQ(back.size(), 2u);
  EXPECT_NE(back[0].name, back[1].name);
  EXPECT_EQ(back[1].warm_start, p.warm_start);
  EXPECT_EQ(back[1].max_iterations, 200);
}

TEST(TspCorpus, ThePlannerCorpusReadsAndEveryWarmStartIsValid) {
  const std::vector<TspProblem> corpus = readTspCorpus(POSE_TSP_CORPUS);
  EXPECT_GE(corpus.size(), 100u);
  for (const TspProblem& p : corpus) {
    // Zero rounds: validates the ends and the warm start and runs one local search.
    const TspResult r = solveTsp(p.costs, p.ends, {.time_limit_ms = 1e9, .max_iterations = 0,
                                                   .warm_start = p.warm_start});
    ASSERT_EQ(r.order.size(), static_cast<size_t>(p.costs.size())) << p.name;
  }
}

}  // namespace
}  // namespace pose::planning
