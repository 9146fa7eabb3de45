// Eq. (4) at sampling time (POSE Sec. IV-B (c)): every semantic candidate of a pose-aware
// planning cycle carries its posture grid, equal to a cold evaluation on the same map,
// reused while the map along its rays is unchanged and re-evaluated where it changed; the
// candidate table a VLM session reads lists each candidate's posture and gains; the
// executor executes the posture its candidate carries.
#include <gtest/gtest.h>

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "common/sim_worlds.hpp"
#include "pose/methods/planner_tour.hpp"
#include "pose/methods/profile.hpp"
#include "pose/planning/candidate_table.hpp"
#include "pose/planning/viewpoint_pruner.hpp"
#include "pose/sim/ground_truth.hpp"
#include "pose/sim/mission.hpp"

namespace pose::methods {
namespace {

using planning::PostureGains;
using planning::Vector2d;
using planning::SemanticCandidate;

/// A short sedem-5dof mission (eq. 4 facing the object, no VLM) in the one-target hall: a
/// map and an object model to plan on, and the mission's own events.
struct Explored {
  sim::SimWorld world = test::oneTargetWorld();
  sim::SpotParams spot = builtinProfile(world.spec.profile).spot;
  sim::MissionResult result;
  Explored() {
    const sim::GroundTruth truth = sim::buildGroundTruth(world, spot, {});
    sim::MissionOptions o;
    o.seed = 1;
    o.time_limit_s = 120.0;
    const RunSettings settings;  // named: a temporary here trips GCC 12 -Wmaybe-uninitialized
    auto tour = makePlannerTour("sedem-5dof", world, spot, o.seed, settings, /*use_environment=*/false);
    result = sim::runMission(world, truth, spot, *tour, o);
  }
};

const Explored& explored() {
  static const Explored e;
  return e;
}

std::vector<uint64_t> allBlocks(const map::OccupancyMap& m) {
  std::vector<uint64_t> all;
  for (const auto& b : m.sortedBlockIndices()) all.push_back(map::packBlock(b));
  return all;
}

/// A pruner with no verdicts (the geometric default throughout) that reads every
/// candidate's posture before the choice, as a VLM session building its table does.
struct NoVerdicts : planning::ViewpointPruner {
  std::vector<SemanticCandidate> seen;  ///< this cycle's candidates, with their postures
  void beginCycle(const planning::PruningContext&) override { seen.clear(); }
  std::optional<std::vector<int>> keep(const planning::PruningContext& ctx, const semantic::ObjectModel&,
                                       const std::vector<SemanticCandidate>& candidates) override {
    std::vector<SemanticCandidate> c = candidates;
    if (ctx.attach_postures) ctx.attach_postures(&c);
    seen.insert(seen.end(), c.begin(), c.end());
    return std::nullopt;
  }
};

void expectSameGains(const PostureGains& a, const PostureGains& b, const std::string& what) {
  EXPECT_EQ(a.gains, b.gains) << what;
  EXPECT_EQ(a.level_gain, b.level_gain) << what;
  EXPECT_EQ(a.best, b.best) << what;
  EXPECT_EQ(a.adopt, b.adopt) << what;
  EXPECT_EQ(a.pitch_rad, b.pitch_rad) << what;
  EXPECT_EQ(a.roll_rad, b.roll_rad) << what;
}

/// Every candidate of the planner's last cycle against evaluatePostureGrid, cold.
void expectColdEqual(const planning::ExplorationPlanner& planner, const NoVerdicts& pruner,
                     const map::OccupancyMap& map) {
  ASSERT_FALSE(pruner.seen.empty());
  ASSERT_EQ(pruner.seen.size(), planner.lastCandidates().size());
  for (const SemanticCandidate& c : pruner.seen) {
    ASSERT_TRUE(c.posture.has_value()) << "candidate " << c.id;
    const planning::PostureQuery q = planner.postureQuery(c.position_W, c.yaw_rad, c.object_box_W);
    const PostureGains cold = planning::evaluatePostureGrid(map, {&q, 1}, planner.config().posture)[0];
    expectSameGains(*c.posture, cold, "candidate " + std::to_string(c.id));
  }
}

TEST(CandidatePostures, EveryCandidateAPrunerReadsCarriesEq4AndTheCacheFollowsTheMap) {
  const Explored& e = explored();
  map::OccupancyMap map;  // a copy we may edit
  map.copyFrom(*e.result.outputs.map);
  ASSERT_NE(e.result.outputs.objects, nullptr);
  const semantic::ObjectMap& objects = *e.result.outputs.objects;
  planning::ExplorationPlanner planner(plannerConfig("sedem-5dof", e.world, 1), robotModel(e.spot));
  NoVerdicts pruner;
  planner.setPruner(&pruner);
  planner.integrate(map, allBlocks(map), {2, 6}, {2, 6}, 0.0);
  const Vector2d robot_W(2.0, 6.0);

  const planning::Plan first = planner.plan(map, &objects, robot_W, 0.0, 1.0);
  EXPECT_GT(first.stats.posture_candidates, 0u);
  // A new cache: each candidate evaluated once, cold; the tour's then come from the cache.
  EXPECT_EQ(first.stats.posture_evaluations, pruner.seen.size());
  EXPECT_GT(first.stats.posture_candidates, pruner.seen.size());
  expectColdEqual(planner, pruner, map);
  for (const planning::Viewpoint& v : first.tour) {
    if (v.kind == planning::Viewpoint::Kind::kSemantic) {
      EXPECT_TRUE(v.posture.has_value());
    }
  }

  // The same map: every grid comes from the cache.
  const planning::Plan again = planner.plan(map, &objects, robot_W, 0.0, 1.0);
  EXPECT_EQ(again.stats.posture_candidates, first.stats.posture_candidates);
  EXPECT_EQ(again.stats.posture_evaluations, 0u);
  expectColdEqual(planner, pruner, map);

  // A change no candidate's rays can cross (far above every inflated box and sensor).
  double top = 0.0;
  for (const SemanticCandidate& c : planner.lastCandidates()) top = std::max(top, c.object_box_W.max().z());
  const double above = top + planner.config().posture.box_inflation_m + 2.0 * map::kBlockSize * map.resolution();
  map.update(map.keyOf(Vector3d(6.0, 6.0, above)), true);
  const planning::Plan far = planner.plan(map, &objects, robot_W, 0.0, 1.0);
  EXPECT_EQ(far.stats.posture_evaluations, 0u);
  expectColdEqual(planner, pruner, map);

  // A change inside the object's box: the candidates looking into it are re-evaluated.
  const AlignedBox3d box = planner.lastCandidates().front().object_box_W;
  for (int k = 0; k < 4; ++k) map.update(map.keyOf(box.center()), true);
  const planning::Plan near = planner.plan(map, &objects, robot_W, 0.0, 1.0);
  EXPECT_GT(near.stats.posture_evaluations, 0u);
  expectColdEqual(planner, pruner, map);
}

TEST(CandidatePostures, WithoutAPrunerTheToursViewpointsCarryTheirPostures) {
  const Explored& e = explored();
  const map::OccupancyMap& map = *e.result.outputs.map;
  planning::ExplorationPlanner planner(plannerConfig("sedem-5dof", e.world, 1), robotModel(e.spot));
  planner.integrate(map, allBlocks(map), {2, 6}, {2, 6}, 0.0);
  const planning::Plan plan = planner.plan(map, e.result.outputs.objects.get(), Vector2d(2.0, 6.0), 0.0, 1.0);
  size_t semantic = 0;
  for (const planning::Viewpoint& v : plan.tour) {
    if (v.kind != planning::Viewpoint::Kind::kSemantic) continue;
    ++semantic;
    ASSERT_TRUE(v.posture.has_value());
    const planning::PostureQuery q = planner.postureQuery(v.position_W, v.yaw_rad, v.object_box_W);
    expectSameGains(*v.posture, planning::evaluatePostureGrid(map, {&q, 1}, planner.config().posture)[0], "viewpoint");
  }
  EXPECT_GT(semantic, 0u);
  EXPECT_EQ(plan.stats.posture_candidates, semantic);  // no other candidate was evaluated
}

TEST(CandidatePostures, TheCandidateTableListsEachCandidatesPostureAndGains) {
  const Explored& e = explored();
  const map::OccupancyMap& map = *e.result.outputs.map;
  const semantic::ObjectMap& objects = *e.result.outputs.objects;
  planning::ExplorationPlanner planner(plannerConfig("sedem-5dof", e.world, 1), robotModel(e.spot));
  NoVerdicts pruner;
  planner.setPruner(&pruner);
  planner.integrate(map, allBlocks(map), {2, 6}, {2, 6}, 0.0);
  (void)planner.plan(map, &objects, Vector2d(2.0, 6.0), 0.0, 1.0);
  const std::vector<SemanticCandidate>& cands = pruner.seen;
  ASSERT_FALSE(cands.empty());
  const semantic::ObjectModel* object = objects.find(cands.front().object_id);
  ASSERT_NE(object, nullptr);
  std::vector<SemanticCandidate> mine;
  std::vector<PostureGains> postures;
  for (const SemanticCandidate& c : cands) {
    if (c.object_id != object->id()) continue;
    mine.push_back(c);
    postures.push_back(*c.posture);
  }
  const auto rows = planning::candidateTable(map, *object, mine, planner.sectors(), planner.config().posture,
                                             planner.config().semantic, planner.robot().lidar_height_m);
  ASSERT_EQ(rows.size(), mine.size());
  bool some_tilted = false, some_reach = false, some_filtered = false;
  for (size_t i = 0; i < rows.size(); ++i) {
    const PostureGains& g = postures[i];
    EXPECT_EQ(rows[i].id, mine[i].id);
    EXPECT_EQ(rows[i].level_gain, g.level_gain);
    EXPECT_EQ(rows[i].posture_gain, g.adopt ? g.gains[static_cast<size_t>(g.best)] : g.level_gain);
    EXPECT_EQ(rows[i].pitch_rad, g.adopt ? g.pitch_rad : 0.0);
    EXPECT_EQ(rows[i].roll_rad, g.adopt ? g.roll_rad : 0.0);
    some_tilted = some_tilted || g.adopt;
    // The reach the geometric verdicts weigh: the adopted posture's voxels next to the
    // object's mapped ones.
    EXPECT_EQ(rows[i].position_W, mine[i].position_W);
    EXPECT_EQ(rows[i].travel_m, -1.0);  // no distance field given
    EXPECT_TRUE(std::includes(g.reach_keys.begin(), g.reach_keys.end(), rows[i].reach_keys.begin(), rows[i].reach_keys.end()));
    for (uint64_t k : rows[i].reach_keys) {
      const map::VoxelKey key = map::unpackVoxelKey(k);
      bool next_to_object = false;
      for (const map::VoxelKey& v : object->voxels()) next_to_object = next_to_object || (v - key).cwiseAbs().maxCoeff() <= 1;
      ASSERT_TRUE(next_to_object) << "reach voxel " << key.transpose() << " of candidate " << rows[i].id;
    }
    some_reach = some_reach || !rows[i].reach_keys.empty();
    some_filtered = some_filtered || rows[i].reach_keys.size() < g.reach_keys.size();
  }
  EXPECT_TRUE(some_tilted) << "the tall column's top is above the level band: some candidate should tilt";
  EXPECT_TRUE(some_reach);
  EXPECT_TRUE(some_filtered) << "air around the object is not the object's surface";
}

TEST(CandidatePostures, ALevelMethodsPrunerWeighsTheLevelCapture) {
  const Explored& e = explored();
  const map::OccupancyMap& map = *e.result.outputs.map;
  planning::ExplorationPlanner planner(plannerConfig("pose-wo-ps", e.world, 1), robotModel(e.spot));
  NoVerdicts pruner;
  planner.setPruner(&pruner);
  planner.integrate(map, allBlocks(map), {2, 6}, {2, 6}, 0.0);
  (void)planner.plan(map, e.result.outputs.objects.get(), Vector2d(2.0, 6.0), 0.0, 1.0);
  ASSERT_FALSE(pruner.seen.empty());
  bool some_reach = false;
  for (const SemanticCandidate& c : pruner.seen) {
    ASSERT_TRUE(c.posture.has_value());
    ASSERT_EQ(c.posture->gains.size(), 1u);  // the level posture alone
    EXPECT_FALSE(c.posture->adopt);
    EXPECT_EQ(c.posture->reach_keys.size(), c.posture->level_gain);
    some_reach = some_reach || !c.posture->reach_keys.empty();
  }
  EXPECT_TRUE(some_reach);
}

TEST(CandidatePostures, TheExecutorExecutesThePostureItsCandidateCarries) {
  // Every tilted observation of the mission names where its grid came from: carried from
  // sampling (the map along its rays unchanged since the cycle) or re-evaluated.
  const Explored& e = explored();
  size_t carried = 0, fresh = 0;
  for (const auto& [t, line] : e.result.outputs.events) {
    if (line.find("posture at ") != 0) continue;
    if (line.find("carried from sampling") != std::string::npos) ++carried;
    if (line.find("re-evaluated") != std::string::npos) ++fresh;
    EXPECT_TRUE(line.find("carried from sampling") != std::string::npos || line.find("re-evaluated") != std::string::npos)
        << line;
  }
  EXPECT_GT(carried + fresh, 0u);
  EXPECT_EQ(carried + fresh, e.result.outputs.postures.size());
}

}  // namespace
}  // namespace pose::methods
