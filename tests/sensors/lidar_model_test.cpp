#include "pose/sensors/lidar_model.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "common/test_worlds.hpp"
#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"

namespace pose::sensors {
namespace {

TEST(LidarModel, DirectionsAreUnitAndSpanTheFieldOfView) {
  const LidarModel lidar;
  ASSERT_EQ(lidar.numRays(), 64u * 1024u);
  float min_z = 1, max_z = -1;
  for (const Vector3f& d : lidar.directionsSensor()) {
    EXPECT_NEAR(d.norm(), 1.0f, 1e-5f);
    min_z = std::min(min_z, d.z());
    max_z = std::max(max_z, d.z());
  }
  EXPECT_NEAR(std::asin(min_z), -22.5 * kDegToRad, 1e-5);
  EXPECT_NEAR(std::asin(max_z), 22.5 * kDegToRad, 1e-5);
  // Index = channel * columns + column; column 256 of 1024 points along +y.
  const Vector3f d = lidar.directionsSensor()[32 * 1024 + 256];
  EXPECT_NEAR(std::atan2(d.y(), d.x()), kPi / 2, 1e-5);
}

TEST(LidarModel, RangesInABoxRoomMatchTheAnalyticDistance) {
  const raycast::MeshScene room = test::makeBoxRoom(10.0, 6.0, 4.0);
  const LidarModel lidar(LidarOptions{.channels = 16, .columns = 360});
  const Isometry3d T_W_S = isometryFromYawPitchRoll(Vector3d(0.5, -0.5, 1.0), 0, 0, 0);
  const LidarScan scan = lidar.simulate(room, T_W_S);
  EXPECT_EQ(scan.num_rays, 16u * 360u);
  EXPECT_EQ(scan.points_W.size(), scan.num_rays);  // closed room: every beam returns
  for (const Vector3f& p : scan.points_W) {
    // Each point lies on one of the six faces.
    const float dist_to_face = std::min({std::abs(p.x() - 5.0f), std::abs(p.x() + 5.0f),
                                         std::abs(p.y() - 3.0f), std::abs(p.y() + 3.0f),
                                         std::abs(p.z()), std::abs(p.z() - 4.0f)});
    EXPECT_LT(dist_to_face, 1e-3f) << p.transpose();
  }
}

TEST(LidarModel, PitchedSensorTiltsTheBeamsWithTheBody) {
  const LidarModel lidar(LidarOptions{.channels = 1, .columns = 4});  // level ring
  // Pitch down by 30° (positive pitch about y turns +x towards -z).
  const Isometry3d T_W_S = isometryFromYawPitchRoll(Vector3d::Zero(), 0, 30 * kDegToRad, 0);
  const std::vector<Vector3f> dirs = lidar.directionsWorld(T_W_S);
  EXPECT_NEAR(dirs[0].z(), -std::sin(30 * kDegToRad), 1e-6);
  EXPECT_NEAR(dirs[1].z(), 0.0, 1e-6);  // the +y beam is on the pitch axis
}

TEST(LidarModel, NoiseIsSeededAndReproducible) {
  const raycast::MeshScene room = test::makeBoxRoom(10.0, 6.0, 4.0);
  const LidarModel noisy(LidarOptions{.channels = 8, .columns = 128, .range_noise_std_m = 0.02});
  const Isometry3d T = isometryFromYawPitchRoll(Vector3d(0, 0, 1), 0.2, 0, 0);
  const LidarScan a = noisy.simulate(room, T, 7, 3);
  const LidarScan b = noisy.simulate(room, T, 7, 3);
  const LidarScan c = noisy.simulate(room, T, 8, 3);
  ASSERT_EQ(a.points_W.size(), b.points_W.size());
  for (size_t i = 0; i < a.points_W.size(); ++i) EXPECT_EQ(a.points_W[i], b.points_W[i]);
  size_t different = 0;
  for (size_t i = 0; i < std::min(a.points_W.size(), c.points_W.size()); ++i)
    different += a.points_W[i] != c.points_W[i];
  EXPECT_GT(different, a.points_W.size() / 2);
}

TEST(LidarModel, MaxRangeDropsFarReturns) {
  const raycast::MeshScene room = test::makeBoxRoom(10.0, 6.0, 4.0);
  const LidarModel lidar(LidarOptions{.channels = 4, .columns = 64, .max_range_m = 3.5});
  const LidarScan scan = lidar.simulate(room, isometryFromYawPitchRoll(Vector3d(0, 0, 2), 0, 0, 0));
  EXPECT_LT(scan.points_W.size(), scan.num_rays);
  for (const Vector3f& p : scan.points_W) EXPECT_LE((p - Vector3f(0, 0, 2)).norm(), 3.5f + 1e-4f);
}

TEST(LidarModel, BadOptionsNameTheField) {
  EXPECT_THROW(LidarModel(LidarOptions{.channels = 0}), InvalidArgument);
  EXPECT_THROW(LidarModel(LidarOptions{.min_range_m = 5.0, .max_range_m = 1.0}), InvalidArgument);
  try {
    LidarModel(LidarOptions{.range_noise_std_m = -1.0});
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("range_noise_std_m"), std::string::npos);
  }
}

}  // namespace
}  // namespace pose::sensors
