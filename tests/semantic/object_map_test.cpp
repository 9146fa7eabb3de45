#include "pose/semantic/object_map.hpp"

#include <gtest/gtest.h>

#include "pose/core/rotation.hpp"
#include "pose/semantic/object_export.hpp"
#include "pose/sensors/fusion.hpp"

namespace pose::semantic {
namespace {

/// Renders and fuses one view of `scene` from (x, y) looking at (6, 6) with class lookup
/// `class_of`, and integrates the detections.
void observe(const raycast::MeshScene& scene, ObjectMap* objects, double x, double y, double t_s) {
  const sensors::LidarModel lidar(sensors::LidarOptions{.channels = 64, .columns = 1024});
  const double yaw = std::atan2(6 - y, 6 - x);
  const sensors::LidarScan scan = lidar.simulate(scene, isometryFromYawPitchRoll({x, y, 0.7}, yaw, 0, 0));
  const sensors::Panorama pano(1024, 512);
  const Isometry3d T_W_C = isometryFromYawPitchRoll({x, y, 0.8}, yaw, 0, 0);
  const sensors::CameraFrame f = pano.render(scene, T_W_C);
  const auto masks = sensors::masksFromInstanceImage(f.instance, [](int32_t) { return uint16_t{1}; });
  const sensors::FusionResult fused = sensors::fuseScan(scan, pano, f.instance, T_W_C, masks, {});
  objects->integrate(fused.detections, f.rgb, T_W_C, t_s);
}

raycast::MeshScene room() {
  raycast::MeshScene scene;
  scene.addMesh(raycast::makeBoxMesh({40, 40, 8}, isometryFromYawPitchRoll({6, 6, 4}, 0, 0, 0)), {0, 0});
  return scene;
}

TEST(ObjectMap, TwoTouchingObjectsOfOneClassStayTwo) {
  raycast::MeshScene scene = room();
  scene.addMesh(raycast::makeBoxMesh({1, 1, 1.2}, isometryFromYawPitchRoll({6, 5.5, 0.6}, 0, 0, 0)), {1, 1});
  scene.addMesh(raycast::makeBoxMesh({1, 1, 1.2}, isometryFromYawPitchRoll({6, 6.5, 0.6}, 0, 0, 0)), {2, 1});
  scene.commit();
  ObjectMap objects;
  for (int k = 0; k < 6; ++k) {  // views from the west, south-west and north-west
    observe(scene, &objects, 3.0, 4.5 + 0.6 * k, k);
  }
  ASSERT_EQ(objects.objects().size(), 2u);
  // Each keeps its own 1 m width (plus up to a voxel on each side from quantisation).
  for (const auto& o : objects.objects()) EXPECT_NEAR(o->box().sizes().y(), 1.0, 0.25);
}

TEST(ObjectMap, OneObjectSeenFromOppositeSidesBecomesOne) {
  raycast::MeshScene scene = room();
  // Tall and narrow: from the west and the east the visible faces share no voxel.
  scene.addMesh(raycast::makeBoxMesh({0.6, 0.6, 3.0}, isometryFromYawPitchRoll({6, 6, 1.5}, 0, 0, 0)), {1, 1});
  scene.commit();
  ObjectMap objects;
  observe(scene, &objects, 3.0, 6.0, 0.0);
  observe(scene, &objects, 9.0, 6.0, 1.0);
  ASSERT_EQ(objects.objects().size(), 1u);
  const ObjectModel& o = *objects.objects()[0];
  EXPECT_EQ(o.id(), 1u);
  EXPECT_NEAR(o.centroid().x(), 6.0, 0.2);
  int seen = 0;
  for (const SectorStats& s : o.sectors()) seen += s.seen;
  EXPECT_EQ(seen, 2);  // west (sector 4) and east (sector 0 or 7)
  EXPECT_TRUE(o.sectors()[4].seen);
  EXPECT_TRUE(o.sectors()[4].key_frame.valid());
  EXPECT_FALSE(o.sectors()[4].key_frame.crop.empty());
  const std::string json = objectsJson(objects, {"background", "crate"});
  EXPECT_NE(json.find("\"class\": \"crate\""), std::string::npos);
  // The level LiDAR 3 m away reaches up to 0.7 + 3 tan 22.5° = 1.94 m of the 3 m column.
  const OrientedBox obb = o.orientedBox();
  EXPECT_NEAR(obb.size.maxCoeff(), 1.94, 0.15);
  EXPECT_NEAR(obb.size.minCoeff(), 0.6, 0.15);
}

}  // namespace
}  // namespace pose::semantic
