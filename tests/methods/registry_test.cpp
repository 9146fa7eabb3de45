// The method registry: the seven contract names once, each one configuration of the planner.
#include <gtest/gtest.h>

#include <set>

#include "common/sim_worlds.hpp"
#include "pose/core/error.hpp"
#include "pose/methods/methods.hpp"

namespace pose::test {
namespace {

TEST(MethodRegistry, TheSevenContractNamesOnceInTableOrder) {
  const std::vector<std::string> names = methods::methodNames();
  EXPECT_EQ(names, (std::vector<std::string>{"sedem", "sedem-5dof", "vlm-at-arrival", "pose", "pose-wo-vp",
                                             "pose-wo-ps", "pose-wo-aa"}));
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  for (const methods::MethodSpec& m : methods::allMethods()) EXPECT_EQ(&methods::methodSpec(m.id), &m);
}

TEST(MethodRegistry, AnUnknownNameListsTheAvailableOnes) {
  try {
    (void)methods::methodSpec("pose-wo-everything");
    ADD_FAILURE() << "accepted";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("sedem, sedem-5dof, vlm-at-arrival, pose, pose-wo-vp, pose-wo-ps, pose-wo-aa"),
              std::string::npos)
        << e.what();
  }
}

TEST(MethodRegistry, EachConfigurationFollowsItsSpec) {
  const sim::SimWorld world = oneTargetWorld();
  for (const methods::MethodSpec& m : methods::allMethods()) {
    const planning::PlannerConfig c = methods::plannerConfig(m.name, world, 3);
    EXPECT_EQ(c.method, m.name);
    EXPECT_EQ(c.seed, 3u);
    EXPECT_EQ(c.posture_mode, m.posture_mode) << m.name;
    EXPECT_EQ(c.posture.box_inflation_m, m.inflate_box ? 0.5 : 0.0) << m.name;
    const auto tour = methods::makePlannerTour(m.name, world, methods::builtinProfile("sim").spot, 3, {}, false);
    EXPECT_EQ(tour->sessions() != nullptr, m.pruning) << m.name;
    EXPECT_EQ(tour->vlm().has_value(), m.pruning || m.arrival_vlm) << m.name;
  }
  // The paper's table: pruning for pose and two ablations, arrival VLM for one baseline.
  EXPECT_TRUE(methods::methodSpec("pose").pruning);
  EXPECT_FALSE(methods::methodSpec("pose-wo-vp").pruning);
  EXPECT_TRUE(methods::methodSpec("vlm-at-arrival").arrival_vlm);
  EXPECT_FALSE(methods::methodSpec("sedem-5dof").inflate_box);
}

}  // namespace
}  // namespace pose::test
