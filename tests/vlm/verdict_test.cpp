// Reply validation: verdicts, heartbeats and arrival choices (POSE Sec. IV-C "Output").
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "pose/core/types.hpp"
#include "pose/vlm/verdict.hpp"

namespace pose::vlm {
namespace {

const std::vector<int> kIds = {1, 2, 3, 7, 9};

TEST(Verdict, GoodReplyParses) {
  std::string err;
  const auto v = parseVerdict(R"({"keep": [3, 7], "confidence": 0.76, "reason": "top left", "done": false})", kIds, 3, &err);
  ASSERT_TRUE(v) << err;
  EXPECT_EQ(v->keep, (std::vector<int>{3, 7}));
  EXPECT_DOUBLE_EQ(v->confidence, 0.76);
  EXPECT_EQ(v->reason, "top left");
  EXPECT_FALSE(v->done);
  EXPECT_EQ(v->dropped_unknown, 0);
}

TEST(Verdict, UnknownIdsAreDroppedAndCounted) {
  std::string err;
  const auto v = parseVerdict(R"({"keep": [3, 42, 7, -1], "confidence": 0.5, "reason": "", "done": false})", kIds, 3, &err);
  ASSERT_TRUE(v) << err;
  EXPECT_EQ(v->keep, (std::vector<int>{3, 7}));
  EXPECT_EQ(v->dropped_unknown, 2);
}

TEST(Verdict, AtMostMaxKeepAreKept) {
  std::string err;
  const auto v = parseVerdict(R"({"keep": [1, 2, 3, 7, 3], "confidence": 0.5, "reason": "", "done": false})", kIds, 3, &err);
  ASSERT_TRUE(v) << err;
  EXPECT_EQ(v->keep, (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(v->dropped_excess, 1);  // the repeated 3 is neither
}

TEST(Verdict, CodeFenceAroundTheObjectIsAccepted) {
  std::string err;
  EXPECT_TRUE(parseVerdict("```json\n{\"keep\": [], \"confidence\": 1, \"reason\": \"x\", \"done\": true}\n```", kIds, 3, &err))
      << err;
}

TEST(Verdict, UnusableRepliesFailWithAReason) {
  struct Case {
    const char* reply;
    const char* reason;
  };
  const Case cases[] = {
      {"I think you should keep 3", "not a JSON object"},
      {"{\"keep\": [3, \"confidence\": 0.5}", "not JSON"},
      {R"({"confidence": 0.5, "reason": "", "done": false})", "no array 'keep'"},
      {R"({"keep": [3.5], "confidence": 0.5, "reason": "", "done": false})", "non-integer"},
      {R"({"keep": [3], "confidence": 1.4, "reason": "", "done": false})", "outside [0, 1]"},
      {R"({"keep": [3], "reason": "", "done": false})", "no number 'confidence'"},
      {R"({"keep": [3], "confidence": 0.5, "reason": ""})", "no boolean 'done'"},
  };
  for (const Case& c : cases) {
    std::string err;
    EXPECT_FALSE(parseVerdict(c.reply, kIds, 3, &err)) << c.reply;
    EXPECT_NE(err.find(c.reason), std::string::npos) << c.reply << " -> " << err;
  }
}

TEST(Verdict, SchemaNamesEveryField) {
  const auto s = nlohmann::json::parse(verdictSchema(3));
  EXPECT_EQ(s["properties"]["keep"]["maxItems"], 3);
  EXPECT_EQ(s["required"].size(), 4u);
}

TEST(Heartbeat, OnlyOkIsOk) {
  std::string err;
  auto a = parseHeartbeat(R"({"status": "ok", "reason": "still fine"})", &err);
  ASSERT_TRUE(a);
  EXPECT_TRUE(a->ok());
  a = parseHeartbeat(R"({"status": "OK!", "reason": ""})", &err);
  ASSERT_TRUE(a);
  EXPECT_FALSE(a->ok());
  EXPECT_FALSE(parseHeartbeat(R"({"reason": "x"})", &err));
}

TEST(Arrival, PosturesMustLieOnTheGrid) {
  const std::vector<double> pitches = {-30 * kDegToRad, 0.0, 30 * kDegToRad};
  const std::vector<double> rolls = {-20 * kDegToRad, 0.0, 20 * kDegToRad};
  std::string err;
  const auto c = parseArrival(
      R"({"postures": [{"pitch_deg": -30, "roll_deg": 20}, {"pitch_deg": 12, "roll_deg": 0}, {"pitch_deg": 0, "roll_deg": 0}],
          "confidence": 0.7, "reason": "top"})",
      pitches, rolls, 3, &err);
  ASSERT_TRUE(c) << err;
  ASSERT_EQ(c->postures_rad.size(), 1u);  // 12° is off the grid; level is no posture
  EXPECT_NEAR(c->postures_rad[0].first, -30 * kDegToRad, 1e-12);
  EXPECT_NEAR(c->postures_rad[0].second, 20 * kDegToRad, 1e-12);
  EXPECT_EQ(c->dropped_off_grid, 1);
  EXPECT_FALSE(parseArrival(R"({"postures": [{"pitch": 1}], "confidence": 0.7})", pitches, rolls, 3, &err));
}

}  // namespace
}  // namespace pose::vlm
