// FrameMapper: what it holds between the planner's reads.
#include <gtest/gtest.h>

#include <set>

#include "pose/mapping/frame_mapper.hpp"
#include "pose/sensors/lidar_model.hpp"
#include "pose/sim/demo_world.hpp"

namespace pose::mapping {
namespace {

TEST(FrameMapper, TouchedBlocksOfScansNobodyTakesStayBounded) {
  // A client that only streams (no NextCommand) never takes the touched blocks; replaying
  // the demo loop 40 times must not make them grow with the frames (pose_load found this).
  const sim::DemoWorld world = sim::makeDemoWorld(12);
  const sensors::LidarModel lidar;
  std::vector<sensors::LidarScan> scans;
  for (size_t i = 0; i < world.trajectory.size(); ++i) scans.push_back(lidar.simulate(world.scene, world.trajectory[i], 0, i));
  FrameMapperOptions o;
  o.semantic_mapping = false;
  o.panorama_width = o.panorama_height = 0;
  FrameMapper mapper(o);
  std::set<uint64_t> all;
  size_t appended = 0, largest_scan = 0;
  for (int lap = 0; lap < 40; ++lap) {
    for (const sensors::LidarScan& s : scans) {
      const std::vector<uint64_t>& touched = mapper.insertScan(s.origin_W, s.points_W);
      all.insert(touched.begin(), touched.end());
      appended += touched.size();
      largest_scan = std::max(largest_scan, touched.size());
      ASSERT_LE(mapper.touchedEntriesHeld(), 2 * all.size() + (size_t{1} << 14) + largest_scan);
    }
  }
  EXPECT_GT(appended, 4 * mapper.touchedEntriesHeld()) << "the test must outgrow the bound it checks";
  const std::vector<uint64_t> taken = mapper.takeTouchedBlocks();
  EXPECT_EQ(taken, std::vector<uint64_t>(all.begin(), all.end())) << "ascending, each block once";
  EXPECT_EQ(mapper.touchedEntriesHeld(), 0u);
  const std::vector<uint64_t>& again = mapper.insertScan(scans[0].origin_W, scans[0].points_W);
  const std::vector<uint64_t> expected(again.begin(), again.end());
  EXPECT_EQ(mapper.takeTouchedBlocks(), expected);
}

}  // namespace
}  // namespace pose::mapping
