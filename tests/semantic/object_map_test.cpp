#include "pose/semantic/object_map.hpp"

#include <gtest/gtest.h>

#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"
#include "pose/semantic/object_export.hpp"
#include "pose/semantic/object_snapshot.hpp"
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
  const sensors::FusionResult fused = sensors::fuseScan(scan.points_W, pano, f.instance, T_W_C, masks, {});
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

namespace pose::semantic {
namespace {

TEST(ObjectSnapshot, RoundTripKeepsEveryModelAndAssociationGoesOnAlike) {
  raycast::MeshScene scene = room();
  scene.addMesh(raycast::makeBoxMesh({1, 1, 1.2}, isometryFromYawPitchRoll({6, 5.5, 0.6}, 0, 0, 0)), {1, 1});
  scene.addMesh(raycast::makeBoxMesh({0.6, 0.6, 2.0}, isometryFromYawPitchRoll({6.5, 7.5, 1.0}, 0, 0, 0)), {2, 1});
  scene.commit();
  ObjectMap objects;
  for (int k = 0; k < 3; ++k) observe(scene, &objects, 3.0, 4.5 + 0.8 * k, k);
  ASSERT_GE(objects.objects().size(), 2u);
  const std::string bytes = encodeObjects(objects);
  ObjectMap back = decodeObjects(bytes, "test");
  EXPECT_EQ(encodeObjects(back), bytes);  // same models, same bytes
  const std::vector<std::string> classes = {"background", "thing"};
  EXPECT_EQ(objectsJson(back, classes), objectsJson(objects, classes));
  for (size_t i = 0; i < objects.objects().size(); ++i) {
    const auto& a = *objects.objects()[i];
    const auto& b = *back.objects()[i];
    for (size_t s = 0; s < a.sectors().size(); ++s) {
      const KeyFrame& ka = a.sectors()[s].key_frame;
      const KeyFrame& kb = b.sectors()[s].key_frame;
      ASSERT_EQ(ka.crop.empty(), kb.crop.empty());
      if (!ka.crop.empty()) {
        EXPECT_EQ(cv::norm(ka.crop, kb.crop, cv::NORM_INF), 0.0);
      }
      ASSERT_EQ(ka.mask.empty(), kb.mask.empty());
      if (!ka.mask.empty()) {
        EXPECT_EQ(cv::norm(ka.mask, kb.mask, cv::NORM_INF), 0.0);
      }
    }
  }
  // Association goes on from the restored state as from the original.
  observe(scene, &objects, 9.0, 6.0, 10.0);
  observe(scene, &back, 9.0, 6.0, 10.0);
  EXPECT_EQ(objectsJson(back, classes), objectsJson(objects, classes));
}

TEST(ObjectSnapshot, ForeignTruncatedAndCorruptBytesAreNamed) {
  raycast::MeshScene scene = room();
  scene.addMesh(raycast::makeBoxMesh({1, 1, 1.2}, isometryFromYawPitchRoll({6, 6, 0.6}, 0, 0, 0)), {1, 1});
  scene.commit();
  ObjectMap objects;
  observe(scene, &objects, 3.0, 6.0, 0.0);
  const std::string bytes = encodeObjects(objects);
  auto message = [](const std::string& b) {
    try {
      (void)decodeObjects(b, "objects.poseobj");
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("POSEOMAP" + bytes.substr(8)).find("not a POSE object snapshot"), std::string::npos);
  EXPECT_NE(message(bytes.substr(0, bytes.size() / 2)).find("truncated"), std::string::npos);
  std::string flipped = bytes;
  flipped[bytes.size() / 2] = static_cast<char>(flipped[bytes.size() / 2] ^ 0x10);
  const std::string m = message(flipped);
  EXPECT_TRUE(m.find("checksum") != std::string::npos || m.find("truncated") != std::string::npos ||
              m.find("not a PNG") != std::string::npos)
      << m;
  EXPECT_NE(message(bytes + "x").find("trailing"), std::string::npos);
}

}  // namespace
}  // namespace pose::semantic

namespace pose::semantic {
namespace {

TEST(ObjectExport, TheSameModelsGiveTheSameJsonOnEveryCall) {
  // The oriented box comes from CGAL's randomised optimiser: it must not depend on how many
  // boxes were computed before in the process.
  raycast::MeshScene scene = room();
  scene.addMesh(raycast::makeBoxMesh({1.2, 0.7, 1.5}, isometryFromYawPitchRoll({6, 6, 0.75}, 0.4, 0, 0)), {1, 1});
  scene.commit();
  ObjectMap objects;
  observe(scene, &objects, 3.0, 5.0, 0.0);
  observe(scene, &objects, 8.5, 8.0, 1.0);
  const std::string first = objectsJson(objects, {"background", "thing"});
  for (int k = 0; k < 3; ++k) EXPECT_EQ(objectsJson(objects, {"background", "thing"}), first);
}

}  // namespace
}  // namespace pose::semantic
