// One arrival path: ReportArrival answers with the executor's own choice
// (planning::chooseArrivalPosture) for the same map, object and viewpoint — level methods,
// facing, aim-aligned, and the aim-aligned level case where the robot must not turn.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "common/sim_worlds.hpp"
#include "common/test_tmp.hpp"
#include "pose/client/sim_robot.hpp"
#include "pose/map/map_snapshot.hpp"
#include "pose/methods/methods.hpp"
#include "pose/planning/arrival_posture.hpp"
#include "pose/semantic/object_snapshot.hpp"
#include "server/planning_session.hpp"
#include "wire/wire.hpp"

namespace pose::test {
namespace {

namespace fs = std::filesystem;

struct MappedHall {
  sim::SimWorld world = oneTargetWorld();
  sim::MissionOptions options;
  sim::MissionResult result;
  fs::path snapshot;
  uint32_t target = 0;
};

/// A short pose mission's maps, saved as a session snapshot.
const MappedHall& mappedHall() {
  static const MappedHall* hall = [] {
    auto* h = new MappedHall;
    const sim::SpotParams spot = methods::builtinProfile("sim").spot;
    const sim::GroundTruth truth = sim::buildGroundTruth(h->world, spot, {});
    h->options.seed = 1;
    h->options.time_limit_s = 60.0;
    auto tour = methods::makePlannerTour("pose", h->world, spot, 1, {}, false);
    h->result = sim::runMission(h->world, truth, spot, *tour, h->options);
    // One folder per test: ctest runs this file's tests as parallel processes.
    h->snapshot = freshTmpDir(std::string("arrival_snapshot_") +
                              ::testing::UnitTest::GetInstance()->current_test_info()->name());
    map::saveSnapshot(*h->result.outputs.map, h->snapshot / "map.posemap");
    std::ofstream(h->snapshot / "objects.poseobj", std::ios::binary) << semantic::encodeObjects(*h->result.outputs.objects);
    size_t most = 0;
    for (const auto& o : h->result.outputs.objects->objects()) {
      if (o->voxelCount() > most) {
        most = o->voxelCount();
        h->target = o->id();
      }
    }
    return h;
  }();
  return *hall;
}

robot::BodyState at(double x, double y, double yaw) { return {x, y, yaw, 0.0, 0.0}; }

TEST(ReportArrival, AnswersTheExecutorsChoiceForEveryPostureMode) {
  const MappedHall& h = mappedHall();
  ASSERT_GT(h.target, 0u);
  const semantic::ObjectModel* obj = h.result.outputs.objects->find(h.target);
  ASSERT_NE(obj, nullptr);
  const sim::SpotParams spot = methods::builtinProfile("sim").spot;
  int tilted = 0, level_without_turn = 0;
  for (const std::string method : {"sedem", "pose-wo-aa", "pose"}) {
    service::PlanningSession session(
        "s-" + method, service::settingsFromRequest(client::openRequestFor(h.world, "r", method, 1, h.options)));
    ASSERT_TRUE(session.loadSnapshot(h.snapshot));
    const planning::PlannerConfig config = methods::plannerConfig(method, h.world, 1);
    const planning::RobotModel robot = methods::robotModel(spot);
    // Near the object from several headings (tilting pays), and ~28 m away (beyond ρ_max:
    // eq. (4) keeps level, so an aim-aligned robot must not turn at all).
    for (const robot::BodyState& s : {at(2.5, 6.0, 0.0), at(6.0, 2.2, 2.0), at(9.8, 7.0, -1.0), at(26.0, 26.0, 0.7)}) {
      const Vector3d c = obj->centroid();
      const double yaw_vp = std::atan2(c.y() - s.y_m, c.x() - s.x_m);  // not in a tour: facing the centroid
      const planning::ArrivalPosture expected = planning::chooseArrivalPosture(
          *h.result.outputs.map, obj, {s.x_m, s.y_m}, s.yaw_rad, yaw_vp, config, robot);
      v1::ArrivalReport report;
      report.set_session_id(session.id());
      report.set_object_id(h.target);
      report.set_sector(-1);
      *report.mutable_body_pose() = wire::toWire(sim::bodyPose(s, spot));
      const v1::PostureCommand got = session.arrival(service::validateArrival(report, {}));
      EXPECT_EQ(got.tilt(), expected.tilted) << method << " " << got.reason();
      EXPECT_NEAR(got.yaw(), expected.yaw_rad, 1e-9) << method << " " << got.reason();
      EXPECT_NEAR(got.pitch(), expected.pitch_rad, 1e-12) << method;
      EXPECT_NEAR(got.roll(), expected.roll_rad, 1e-12) << method;
      EXPECT_NE(got.reason().find("yaw towards the centroid"), std::string::npos) << got.reason();
      tilted += got.tilt();
      if (method == "pose" && !got.tilt()) {
        EXPECT_NEAR(got.yaw(), s.yaw_rad, 1e-9) << "a level band is the same at every heading: no turn";
        ++level_without_turn;
      }
      if (method == "sedem") {
        EXPECT_FALSE(got.tilt());
        EXPECT_NEAR(got.yaw(), yaw_vp, 1e-9);
      }
    }
  }
  EXPECT_GT(tilted, 0) << "no case tilted: the test would not cover eq. (4)";
  EXPECT_GT(level_without_turn, 0) << "no aim-aligned level case: the far pose should not adopt a posture";
}

TEST(ReportArrival, UsesTheViewpointOfTheCurrentTourWhenTheRobotNamesIt) {
  const MappedHall& h = mappedHall();
  service::PlanningSession session("s", service::settingsFromRequest(client::openRequestFor(h.world, "r", "pose", 1, h.options)));
  ASSERT_TRUE(session.loadSnapshot(h.snapshot));
  v1::NextCommandRequest next;
  next.set_session_id(session.id());
  *next.mutable_state() = wire::toWire(at(2.0, 6.0, 0.0));
  for (double t : {0.0, 1.0}) {
    next.set_mission_time_s(t);
    (void)session.nextCommand(service::validateNextCommand(next, {}));  // start capture, then the first plan
  }
  const v1::Tour tour = session.tour();
  const v1::Viewpoint* semantic = nullptr;
  for (const v1::Viewpoint& v : tour.viewpoints()) {
    if (v.kind() == v1::Viewpoint::SEMANTIC) semantic = &v;
  }
  ASSERT_NE(semantic, nullptr) << "the first plan has no semantic viewpoint";
  const sim::SpotParams spot = methods::builtinProfile("sim").spot;
  const robot::BodyState s = at(semantic->x(), semantic->y(), 1.0);
  v1::ArrivalReport report;
  report.set_session_id(session.id());
  report.set_object_id(semantic->object_id());
  report.set_sector(semantic->sector());
  *report.mutable_body_pose() = wire::toWire(sim::bodyPose(s, spot));
  const v1::PostureCommand got = session.arrival(service::validateArrival(report, {}));
  const planning::ArrivalPosture expected = planning::chooseArrivalPosture(
      *h.result.outputs.map, h.result.outputs.objects->find(semantic->object_id()), {s.x_m, s.y_m}, s.yaw_rad,
      semantic->yaw(), methods::plannerConfig("pose", h.world, 1), methods::robotModel(spot));
  EXPECT_EQ(got.tilt(), expected.tilted) << got.reason();
  EXPECT_NEAR(got.yaw(), expected.yaw_rad, 1e-9) << got.reason();
  EXPECT_EQ(got.reason().find("centroid"), std::string::npos) << got.reason();
}

}  // namespace
}  // namespace pose::test
