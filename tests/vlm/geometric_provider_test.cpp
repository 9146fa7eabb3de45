// The coverage-driven verdict provider (#18): the weighted set cover on hand-built cases.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "pose/map/voxel_key.hpp"
#include "pose/vlm/providers.hpp"
#include "pose/vlm/verdict.hpp"

namespace pose::vlm {
namespace {

/// Packed keys of voxels (i, 0, 0) for i in [from, to).
std::vector<uint64_t> keys(int from, int to) {
  std::vector<uint64_t> k;
  for (int i = from; i < to; ++i) k.push_back(map::packVoxelKey(map::VoxelKey(i, 0, 0)));
  std::sort(k.begin(), k.end());
  return k;
}

planning::CandidateRow row(int id, int sector, std::vector<uint64_t> reach, double travel_m, double pitch_deg = 0.0) {
  planning::CandidateRow r;
  r.id = id;
  r.sector = sector;
  r.reach_keys = std::move(reach);
  r.travel_m = travel_m;
  r.position_W = planning::Vector2d(travel_m, 0.0);
  r.pitch_rad = pitch_deg * kDegToRad;
  return r;
}

/// An object of 1000 mapped voxels (completion floor and least gain: 100 voxels), the
/// robot at 1 m/s, tilting at 30 deg/s, 1 s dwell.
ConsultFacts facts(std::vector<planning::CandidateRow> rows, int max_keep = 3) {
  ConsultFacts f;
  f.voxels = 1000;
  f.max_keep = max_keep;
  f.speed_mps = 1.0;
  f.pitch_rate_radps = f.roll_rate_radps = 30.0 * kDegToRad;
  f.posture_hold_s = 1.0;
  f.table = std::move(rows);
  for (int s = 0; s < 8; ++s) f.sectors.push_back({s, s < 2, false, 0, s < 2 ? 0.3 : -1.0});
  return f;
}

std::vector<int> ids(const GeometricProvider::Cover& c) {
  std::vector<int> out;
  for (const GeometricProvider::Pick& p : c.keep) out.push_back(p.id);
  return out;
}

GeometricProvider::Options fullCover() {
  GeometricProvider::Options o;
  o.cover_fraction = 1.0;
  return o;
}

TEST(GeometricCover, DisjointSetsKeepTheCheapestThatCover) {
  // 1 and 2 reach the same 300 voxels, 1 from farther away; 3 reaches 300 others.
  const ConsultFacts f = facts({row(1, 0, keys(0, 300), 12.0), row(2, 1, keys(0, 300), 3.0), row(3, 2, keys(300, 600), 5.0)});
  const GeometricProvider::Cover c = GeometricProvider::cover(f, fullCover());
  EXPECT_EQ(ids(c), (std::vector<int>{2, 3}));
  EXPECT_EQ(c.reachable, 600u);
  EXPECT_EQ(c.covered, 600u);
  EXPECT_FALSE(c.complete);
}

TEST(GeometricCover, NestedSetsKeepTheSupersetOnly) {
  const ConsultFacts f = facts({row(1, 0, keys(0, 150), 4.0), row(2, 1, keys(0, 600), 4.0), row(3, 2, keys(200, 400), 4.0)});
  const GeometricProvider::Cover c = GeometricProvider::cover(f, fullCover());
  EXPECT_EQ(ids(c), (std::vector<int>{2}));
}

TEST(GeometricCover, NothingLeftToReachIsComplete) {
  // Together they reach 80 unknown voxels: under a tenth of the 1000 mapped ones.
  const ConsultFacts f = facts({row(1, 0, keys(0, 50), 2.0), row(2, 1, keys(30, 80), 2.0)});
  const GeometricProvider::Cover c = GeometricProvider::cover(f, {});
  EXPECT_TRUE(c.complete);
  EXPECT_TRUE(c.keep.empty());
  GeometricProvider provider;
  Request req;
  req.kind = CallKind::kConsult;
  req.facts = f;
  const Reply reply = provider.complete(req);
  ASSERT_TRUE(reply.ok);
  const nlohmann::json j = nlohmann::json::parse(reply.content);
  EXPECT_TRUE(j["keep"].empty());
  EXPECT_TRUE(j["done"].get<bool>());
}

TEST(GeometricCover, VisitedSectorsOfferNothing) {
  ConsultFacts f = facts({row(1, 0, keys(0, 500), 2.0), row(2, 1, keys(500, 1000), 2.0)});
  f.table[0].sector_open = false;
  const GeometricProvider::Cover c = GeometricProvider::cover(f, fullCover());
  EXPECT_EQ(ids(c), (std::vector<int>{2}));
}

TEST(GeometricCover, TheBudgetIsRespected) {
  std::vector<planning::CandidateRow> rows;
  for (int i = 0; i < 6; ++i) rows.push_back(row(i + 1, i, keys(300 * i, 300 * (i + 1)), 2.0 + i));
  EXPECT_EQ(GeometricProvider::cover(facts(rows, 3), fullCover()).keep.size(), 3u);
  EXPECT_EQ(GeometricProvider::cover(facts(rows, 5), fullCover()).keep.size(), 5u);
  // The paper's guardrail: a mostly tinted object seen from half its sectors gets one more.
  ConsultFacts tinted = facts(rows, 3);
  tinted.tint_fraction = 0.9;
  for (int s = 0; s < 4; ++s) tinted.sectors[static_cast<size_t>(s)].seen = true;
  const GeometricProvider::Cover c = GeometricProvider::cover(tinted, fullCover());
  EXPECT_EQ(c.keep.size(), 1u);
  EXPECT_EQ(c.budget, 1);
}

TEST(GeometricCover, SmallAdditionsAreNotWorthAVisit) {
  // 2 adds 60 voxels beyond 1: under the least gain (a tenth of the mapped voxels).
  const ConsultFacts f = facts({row(1, 0, keys(0, 500), 2.0), row(2, 1, keys(440, 560), 2.0)});
  EXPECT_EQ(ids(GeometricProvider::cover(f, fullCover())), (std::vector<int>{1}));
}

TEST(GeometricCover, ExecutionCostCountsTheTilt) {
  // Same reach, same place: the level capture (1 s) beats the 30 deg tilt (2 s + 1 s).
  const ConsultFacts f = facts({row(1, 0, keys(0, 400), 2.0, -30.0), row(2, 1, keys(0, 400), 2.0, 0.0)});
  EXPECT_DOUBLE_EQ(GeometricProvider::executionS(f, f.table[0]), 3.0);
  EXPECT_DOUBLE_EQ(GeometricProvider::executionS(f, f.table[1]), 1.0);
  EXPECT_EQ(ids(GeometricProvider::cover(f, fullCover())), (std::vector<int>{2}));
}

TEST(GeometricCover, TiesGoToTheLowerRowAndRepeat) {
  const ConsultFacts f = facts({row(4, 1, keys(0, 400), 3.0), row(9, 3, keys(0, 400), 3.0)});
  EXPECT_EQ(ids(GeometricProvider::cover(f, fullCover())), (std::vector<int>{4}));
  GeometricProvider provider;
  Request req;
  req.kind = CallKind::kConsult;
  req.facts = f;
  EXPECT_EQ(provider.complete(req).content, provider.complete(req).content);
}

TEST(GeometricProvider, RepliesPassTheValidationAModelsReplyPasses) {
  std::vector<planning::CandidateRow> rows;
  for (int i = 0; i < 6; ++i) rows.push_back(row(i + 1, i, keys(200 * i, 200 * i + 350), 2.0 + i, i % 2 ? -15.0 : 0.0));
  GeometricProvider provider;
  Request req;
  req.kind = CallKind::kConsult;
  req.facts = facts(rows, 3);
  const Reply reply = provider.complete(req);
  ASSERT_TRUE(reply.ok);
  EXPECT_FALSE(provider.isModel());
  EXPECT_NE(provider.name().find("not a model"), std::string::npos);
  std::string error;
  const std::optional<Verdict> v = parseVerdict(reply.content, {1, 2, 3, 4, 5, 6}, 3, &error);
  ASSERT_TRUE(v) << error;
  EXPECT_FALSE(v->keep.empty());
  EXPECT_LE(v->keep.size(), 3u);
  EXPECT_NE(v->reason.find("geometric cover"), std::string::npos);
  // The heartbeat answer is a model's too.
  req.kind = CallKind::kHeartbeat;
  req.facts.kept_ids = v->keep;
  const Reply hb = provider.complete(req);
  ASSERT_TRUE(parseHeartbeat(hb.content, &error)) << error;
}

TEST(GeometricProvider, HeartbeatIsStaleOnceTheKeptCandidatesReachTooLittle) {
  GeometricProvider provider;
  Request req;
  req.kind = CallKind::kHeartbeat;
  req.facts = facts({row(1, 0, keys(0, 40), 2.0), row(2, 1, keys(0, 500), 2.0)});
  req.facts.kept_ids = {2};
  EXPECT_NE(provider.complete(req).content.find("\"ok\""), std::string::npos);
  req.facts.kept_ids = {1};  // reaches 40: under the floor of 100
  EXPECT_NE(provider.complete(req).content.find("stale"), std::string::npos);
  req.facts.kept_ids = {2};
  req.facts.table[1].sector_open = false;  // visited
  EXPECT_NE(provider.complete(req).content.find("stale"), std::string::npos);
  req.facts.verdict_done = true;  // ... as the verdict asked: it holds
  EXPECT_NE(provider.complete(req).content.find("\"ok\""), std::string::npos);
}

TEST(GeometricProvider, AJustKeptSetIsNotStaleAtOnce) {
  // The heartbeat's bar is the cover's: what the cover keeps, its heartbeat accepts.
  GeometricProvider provider;
  Request req;
  req.kind = CallKind::kConsult;
  req.facts = facts({row(1, 0, keys(0, 110), 2.0), row(2, 1, keys(0, 105), 3.0)});
  const nlohmann::json v = nlohmann::json::parse(provider.complete(req).content);
  ASSERT_EQ(v["keep"].size(), 1u);
  req.kind = CallKind::kHeartbeat;
  req.facts.kept_ids = {v["keep"][0].get<int>()};
  EXPECT_NE(provider.complete(req).content.find("\"ok\""), std::string::npos);
}

TEST(GeometricCover, UnknownTravelIsNotFree) {
  // 2 has no path cost: it travels as far as the farthest known (12 m), not 0 m.
  const ConsultFacts f = facts({row(1, 0, keys(0, 300), 2.0), row(2, 1, keys(0, 300), -1.0), row(3, 2, keys(0, 300), 12.0)});
  EXPECT_EQ(ids(GeometricProvider::cover(f, fullCover())), (std::vector<int>{1}));
}

}  // namespace
}  // namespace pose::vlm
