// The two ends of a mission (DESIGN.md §6): the paper's cutoff, which the tables use, and the
// planner's own completion, which a real robot uses; and the bound C_o max above both.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "pose/methods/methods.hpp"
#include "pose/sim/mission_output.hpp"

namespace pose::methods {
namespace {

/// An open 16 x 16 x 4 m hall with a tall machine in each corner and the start in the middle:
/// the LiDAR sees nearly all of the hall at once, so scene coverage saturates long before the
/// planner has inspected every machine.
sim::SimWorld openHall() {
  return sim::buildWorld(sim::parseScene(
      "name: open_hall\nsize: [16, 16]\nheight: 4\nstarts: [{x: 8, y: 8}]\n"
      "templates:\n  tower:\n    class: machine\n    parts:\n"
      "      - {name: base, box: [2, 1, 1], at: [0, 0, 0.5]}\n"
      "      - {name: column, box: [0.5, 0.5, 3.5], at: [0.5, 0, 1.75]}\n"
      "objects:\n"
      "  - {name: sw, template: tower, id: 1, target: true, pose: {x: 3, y: 3}}\n"
      "  - {name: se, template: tower, id: 2, target: true, pose: {x: 13, y: 3}}\n"
      "  - {name: nw, template: tower, id: 3, target: true, pose: {x: 3, y: 13}}\n"
      "  - {name: ne, template: tower, id: 4, target: true, pose: {x: 13, y: 13}}\n",
      "open_hall.yaml", "."));
}

struct EndsRun {
  sim::MissionResult result;
  nlohmann::json metrics;
};

EndsRun run(const sim::SimWorld& world, const sim::GroundTruth& truth, const sim::MissionOptions& o) {
  const Profile profile = builtinProfile("sim");
  const RunSettings settings;  // named: a default-argument temporary trips GCC 12 -Wmaybe-uninitialized
  auto tour = makePlannerTour("pose-wo-vp", world, profile.spot, o.seed, settings);
  EndsRun r;
  r.result = sim::runMission(world, truth, profile.spot, *tour, o);
  r.metrics = nlohmann::json::parse(sim::metricsJson(r.result, truth));
  return r;
}

TEST(MissionEnds, ThePapersCutoffComesFirstAndThePlannersCompletionLaterWithMoreCoverage) {
  const sim::SimWorld world = openHall();
  const Profile profile = builtinProfile("sim");
  const sim::GroundTruth truth = sim::buildGroundTruth(world, profile.spot, profile.ground_truth);
  sim::MissionOptions o = profile.mission;
  o.seed = 1;
  o.time_limit_s = 600;
  // C_s counts as settled below 2 points of growth in 30 s (the paper: 0.1): in this hall the
  // rule then fires while machines still wait for their inspection.
  o.plateau_growth = 0.02;
  const EndsRun full = run(world, truth, o);
  const sim::MissionMetrics& m = full.result.metrics;
  const sim::Completion& c = m.completion;
  ASSERT_TRUE(m.finished) << m.end_reason;
  EXPECT_EQ(m.end_reason, "coverage");
  ASSERT_TRUE(c.reached) << c.end_reason;
  EXPECT_EQ(c.end_reason, "exploration_complete");
  EXPECT_GT(c.t_s, m.t_eff_s + o.plateau_window_s);  // after the rule fired
  EXPECT_GT(c.n_post, m.n_post);
  EXPECT_GT(c.c_o, m.c_o + 0.05);
  EXPECT_GT(c.c_o_observable, m.c_o_observable);
  // A machine whose inspection the cutoff cut short (seed 1: 0.64 -> 0.82 of its S_o*).
  size_t late = 0;
  for (size_t i = 0; i < m.target_coverage.size(); ++i) late += c.target_coverage[i] > m.target_coverage[i] + 0.1;
  EXPECT_GE(late, 1u);
  // Both ends in metrics.json: the paper's run to where its rule stopped, the rest after it.
  const nlohmann::json& j = full.metrics;
  EXPECT_TRUE(j["completion"]["reached"].get<bool>());
  EXPECT_DOUBLE_EQ(j["completion"]["c_o"].get<double>(), c.c_o);
  EXPECT_DOUBLE_EQ(j["completion"]["t_s"].get<double>(), c.t_s);
  for (const char* key : {"l_m", "n_post", "c_s"}) EXPECT_TRUE(j["completion"].contains(key)) << key;
  EXPECT_EQ(j["timeseries"].size(), m.paper_samples);
  EXPECT_LE(j["timeseries"].back()["t"].get<double>(), m.t_eff_s + o.plateau_window_s + 1e-9);
  EXPECT_FALSE(j["completion"]["timeseries_after_cutoff"].empty());
  // The bound holds over the whole mission.
  EXPECT_GE(j["c_o_max"].get<double>(), c.c_o);
  EXPECT_EQ(j["ground_truth"]["observed_outside_bound"].get<size_t>(), 0u);

  // Stopping at the cutoff (the paper's runs) gives the same paper metrics, key for key.
  o.run_to_completion = false;
  const EndsRun cut = run(world, truth, o);
  EXPECT_EQ(cut.result.metrics.completion.end_reason, "cutoff");
  EXPECT_FALSE(cut.result.metrics.completion.reached);
  nlohmann::json a = full.metrics, b = cut.metrics;
  for (nlohmann::json* x : {&a, &b}) {
    x->erase("compute");
    x->erase("completion");
    (*x)["ground_truth"].erase("observed_outside_bound");  // counted over the whole mission
  }
  EXPECT_EQ(a, b);
}

TEST(MissionEnds, WithoutAPlateauTheRunsEndTogether) {
  // The paper's rule as it is: here the planner completes first and stands still for the
  // plateau window, so the cutoff follows the completion and nothing runs past it.
  const sim::SimWorld world = openHall();
  const Profile profile = builtinProfile("sim");
  const sim::GroundTruth truth = sim::buildGroundTruth(world, profile.spot, profile.ground_truth);
  sim::MissionOptions o = profile.mission;
  o.seed = 1;
  o.time_limit_s = 600;
  const EndsRun full = run(world, truth, o);
  const sim::MissionMetrics& m = full.result.metrics;
  ASSERT_TRUE(m.finished);
  ASSERT_TRUE(m.completion.reached);
  EXPECT_LE(m.completion.t_s, m.t_eff_s + o.plateau_window_s + o.sample_period_s);
  EXPECT_TRUE(full.metrics["completion"]["timeseries_after_cutoff"].empty());
  EXPECT_GE(m.completion.c_o, m.c_o);
  EXPECT_GE(full.metrics["c_o_max"].get<double>(), m.completion.c_o);
}

}  // namespace
}  // namespace pose::methods
