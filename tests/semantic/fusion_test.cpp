#include "pose/sensors/fusion.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"

namespace pose::sensors {
namespace {

/// A 20 × 20 × 6 m room with a crate (instance 7, class 2) 3 m in front of the origin and a
/// background panel 2 m behind it (inside d_max, so bleeding past the silhouette matters).
raycast::MeshScene crateRoom() {
  raycast::MeshScene scene;
  scene.addMesh(raycast::makeBoxMesh({20, 20, 6}, isometryFromYawPitchRoll({0, 0, 3}, 0, 0, 0)), {0, 0});
  scene.addMesh(raycast::makeBoxMesh({0.1, 6, 3}, isometryFromYawPitchRoll({5.5, 0, 1.5}, 0, 0, 0)), {0, 0});
  scene.addMesh(raycast::makeBoxMesh({1, 1, 1.5}, isometryFromYawPitchRoll({3, 0, 0.75}, 0, 0, 0)), {7, 2});
  scene.commit();
  return scene;
}

TEST(Fusion, LidarDepthImageOfAPlaneIsThePlane) {
  // Only the wall x = 10 within range: every registered depth pixel, back-projected along
  // its pixel ray, lies on the plane (up to the pixel's angular size).
  raycast::MeshScene scene;
  scene.addMesh(raycast::makeBoxMesh({20, 20, 6}, isometryFromYawPitchRoll({0, 0, 3}, 0, 0, 0)), {0, 0});
  scene.commit();
  const LidarModel lidar(LidarOptions{.channels = 32, .columns = 512});
  const Isometry3d T_W_L = isometryFromYawPitchRoll({0, 0, 1.0}, 0, 0, 0);
  const LidarScan scan = lidar.simulate(scene, T_W_L);
  const Panorama pano(720, 360);
  const Isometry3d T_W_C = isometryFromYawPitchRoll({0.1, 0, 1.1}, 0, 0, 0);  // offset mount
  const cv::Mat no_masks(360, 720, CV_32SC1, cv::Scalar(0));
  const FusionResult r = fuseScan(scan.points_W, pano, no_masks, T_W_C, {}, {.detection_range_m = 100});
  int checked = 0;
  for (int v = 0; v < 360; ++v) {
    for (int u = 0; u < 720; ++u) {
      const float depth = r.lidar_depth.at<float>(v, u);
      if (!std::isfinite(depth)) continue;
      const Vector3d p = T_W_C * (pano.unproject(u + 0.5, v + 0.5) * depth);
      const double pixel_rad = 2 * kPi / 720;
      const bool on_wall = std::abs(std::abs(p.x()) - 10) < 2 * depth * pixel_rad + 0.01 ||
                           std::abs(std::abs(p.y()) - 10) < 2 * depth * pixel_rad + 0.01 ||
                           std::abs(p.z()) < 2 * depth * pixel_rad + 0.01 || std::abs(p.z() - 6) < 2 * depth * pixel_rad + 0.01;
      EXPECT_TRUE(on_wall) << "pixel " << u << "," << v << " -> " << p.transpose();
      ++checked;
    }
  }
  EXPECT_GT(checked, 5000);
  EXPECT_EQ(r.stats.background, scan.points_W.size() - r.stats.not_imaged - r.stats.beyond_range);
}

TEST(Fusion, MaskSelectsTheObjectsPointsAndRejectsEdgeBleeding) {
  const raycast::MeshScene scene = crateRoom();
  const LidarModel lidar(LidarOptions{.channels = 64, .columns = 1024});
  const LidarScan scan = lidar.simulate(scene, isometryFromYawPitchRoll({0, 0, 0.7}, 0, 0, 0));
  const Panorama pano(1024, 512);
  // The camera sits 0.3 m above the LiDAR: parallax puts wall points inside the crate's mask.
  const Isometry3d T_W_C = isometryFromYawPitchRoll({0, 0, 1.0}, 0, 0, 0);
  const CameraFrame f = pano.render(scene, T_W_C);
  cv::Mat dilated;  // masks from a real detector bleed over the border: dilate by 2 px
  cv::Mat crate = f.instance == 7;
  cv::dilate(crate, dilated, cv::Mat::ones(5, 5, CV_8U));
  cv::Mat instance = f.instance.clone();
  instance.setTo(7, dilated);
  const FusionResult r = fuseScan(scan.points_W, pano, instance, T_W_C, {{7, 2, 0.9f}}, {});
  ASSERT_EQ(r.detections.size(), 1u);
  const Detection& d = r.detections[0];
  EXPECT_EQ(d.class_id, 2);
  EXPECT_GT(d.points_W.size(), 100u);
  EXPECT_GT(r.stats.edge_rejected, 0u);
  // Every kept point is on the crate (within 0.15 m of its box); none is on the panel 2 m
  // behind it, which the dilated mask also covers.
  const AlignedBox3d crate_box(Vector3d(2.5, -0.5, 0.0), Vector3d(3.5, 0.5, 1.5));
  for (const Vector3f& p : d.points_W) {
    EXPECT_LT(crate_box.exteriorDistance(p.cast<double>()), 0.15) << p.transpose();
  }
  const FusionStats& s = r.stats;
  EXPECT_GT(s.ground, 0u);  // the floor at the crate's foot, under the dilated mask
  EXPECT_EQ(s.points,
            s.beyond_range + s.not_imaged + s.background + s.ground + s.edge_rejected + s.accepted + s.in_small_masks);
}

TEST(Fusion, BadInputIsRejectedOrCountedNeverACrash) {
  const raycast::MeshScene scene = crateRoom();
  const LidarModel lidar(LidarOptions{.channels = 16, .columns = 256});
  const LidarScan scan = lidar.simulate(scene, isometryFromYawPitchRoll({0, 0, 0.7}, 0, 0, 0));
  const Panorama pano(256, 128);
  const Isometry3d T_W_C = isometryFromYawPitchRoll({0, 0, 1.0}, 0, 0, 0);
  const CameraFrame f = pano.render(scene, T_W_C);
  // Wrong image size or type: the frame is refused whole.
  EXPECT_THROW(fuseScan(scan.points_W, pano, cv::Mat(100, 100, CV_32SC1, cv::Scalar(0)), T_W_C, {}, {}), InvalidArgument);
  EXPECT_THROW(fuseScan(scan.points_W, pano, cv::Mat(128, 256, CV_8UC1, cv::Scalar(0)), T_W_C, {}, {}), InvalidArgument);
  // Unknown class and an empty mask are counted and skipped.
  const FusionResult r =
      fuseScan(scan.points_W, pano, f.instance, T_W_C, {{7, 9, 1.0f}, {55, 1, 1.0f}}, {.num_classes = 4});
  EXPECT_EQ(r.stats.masks_unknown_class, 1u);
  EXPECT_EQ(r.stats.masks_empty, 1u);
  EXPECT_TRUE(r.detections.empty());
  // A fisheye sees only its front half: points behind it are counted as not imaged.
  const MeiCamera fisheye{MeiIntrinsics{}};
  const CameraFrame ff = fisheye.render(scene, T_W_C * frontFisheyeFromCamera());
  const FusionResult rf = fuseScan(scan.points_W, fisheye, ff.instance, T_W_C * frontFisheyeFromCamera(), {{7, 2, 1.0f}},
                                   {.detection_range_m = 50});
  EXPECT_GT(rf.stats.not_imaged, scan.points_W.size() / 5);
  ASSERT_EQ(rf.detections.size(), 1u);
  EXPECT_GT(rf.detections[0].points_W.size(), 20u);
}

}  // namespace
}  // namespace pose::sensors
