#include "pose/sensors/omni_camera.hpp"

#include <gtest/gtest.h>

#include <opencv2/ccalib/omnidir.hpp>

#include <random>

#include "common/test_worlds.hpp"
#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"

namespace pose::sensors {
namespace {

constexpr double kPixelTolerance = 1e-6;
constexpr double kAngleToleranceRad = 1e-7;

TEST(Panorama, ProjectAndUnprojectAreInverse) {
  const Panorama pano(1024, 512);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g;
  for (int i = 0; i < 2000; ++i) {
    const Vector3d d = Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector2d uv = pano.project(d);
    EXPECT_LT(std::acos(std::clamp(pano.unproject(uv.x(), uv.y()).dot(d), -1.0, 1.0)), kAngleToleranceRad);
  }
  // Forward is the image centre, left is left of it, up is the top row.
  EXPECT_NEAR(pano.project(Vector3d::UnitX()).x(), 512.0, kPixelTolerance);
  EXPECT_LT(pano.project(Vector3d::UnitY()).x(), 512.0);
  EXPECT_NEAR(pano.project(Vector3d::UnitZ()).y(), 0.0, kPixelTolerance);
}

TEST(MeiCamera, MatchesOpenCvOmnidirAndInvertsItsOwnProjection) {
  MeiIntrinsics k;
  k.xi = 1.2;
  k.fx = 200;
  k.fy = 198;
  k.cx = 321;
  k.cy = 318;
  k.skew = 0.5;
  k.k1 = -0.05;
  k.k2 = 0.01;
  k.p1 = 0.001;
  k.p2 = -0.0005;
  k.max_angle_rad = 95 * kDegToRad;
  const MeiCamera cam(k);
  const cv::Matx33d K(k.fx, k.skew, k.cx, 0, k.fy, k.cy, 0, 0, 1);
  const cv::Vec4d D(k.k1, k.k2, k.p1, k.p2);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> angle(0, 94 * kDegToRad), az(-kPi, kPi), range(0.5, 20);
  std::vector<cv::Vec3d> points;
  std::vector<Vector3d> ours;
  for (int i = 0; i < 500; ++i) {
    const double a = angle(rng), b = az(rng), r = range(rng);
    const Vector3d p = r * Vector3d(std::sin(a) * std::cos(b), std::sin(a) * std::sin(b), std::cos(a));
    points.emplace_back(p.x(), p.y(), p.z());
    ours.push_back(p);
  }
  std::vector<cv::Vec2d> pixels;
  cv::omnidir::projectPoints(points, pixels, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, k.xi, D);
  for (size_t i = 0; i < ours.size(); ++i) {
    const auto uv = cam.project(ours[i]);
    ASSERT_TRUE(uv.has_value());
    EXPECT_NEAR(uv->x(), pixels[i][0], kPixelTolerance);
    EXPECT_NEAR(uv->y(), pixels[i][1], kPixelTolerance);
    const auto ray = cam.unproject(*uv);
    ASSERT_TRUE(ray.has_value());
    EXPECT_LT(std::acos(std::clamp(ray->dot(ours[i].normalized()), -1.0, 1.0)), 1e-6);
  }
  EXPECT_FALSE(cam.project(Vector3d(0, 0, -1)).has_value());  // behind the field of view
}

TEST(OmniCamera, InstanceImageLabelsAKnownObject) {
  // Box room with a labelled crate 3 m in front of the camera.
  raycast::MeshScene scene;
  scene.addMesh(raycast::makeBoxMesh({12, 12, 4}, isometryFromYawPitchRoll({0, 0, 2}, 0, 0, 0)), {0, 0});
  scene.addMesh(raycast::makeBoxMesh({1, 1, 1}, isometryFromYawPitchRoll({3, 0, 1}, 0, 0, 0)), {42, 3});
  scene.commit();
  const Isometry3d T_W_C = isometryFromYawPitchRoll({0, 0, 1}, 0, 0, 0);
  const Panorama pano(720, 360);
  const CameraFrame f = pano.render(scene, T_W_C);
  const Eigen::Vector2d centre = pano.project(Vector3d::UnitX());
  EXPECT_EQ(f.instance.at<int32_t>(static_cast<int>(centre.y()), static_cast<int>(centre.x())), 42);
  EXPECT_NEAR(f.depth.at<float>(static_cast<int>(centre.y()), static_cast<int>(centre.x())), 2.5f, 0.02f);
  EXPECT_EQ(f.instance.at<int32_t>(5, 10), 0);  // looking up: the ceiling, background
  // The mask lookup a robot does for a LiDAR return on the crate's face.
  EXPECT_EQ(instanceAt(pano, f, Vector3d(2.5, 0.1, 1.2)), 42u);
  EXPECT_EQ(instanceAt(pano, f, Vector3d(-6.0, 0.0, 1.0)), 0u);
  // Both fisheyes of the rig together see the crate (front) and the back wall (back).
  MeiIntrinsics k;
  const MeiCamera fisheye(k);
  const CameraFrame front = fisheye.render(scene, T_W_C * frontFisheyeFromCamera());
  EXPECT_EQ(front.instance.at<int32_t>(static_cast<int>(k.cy), static_cast<int>(k.cx)), 42);
  const CameraFrame back = fisheye.render(scene, T_W_C * backFisheyeFromCamera());
  EXPECT_EQ(back.instance.at<int32_t>(static_cast<int>(k.cy), static_cast<int>(k.cx)), 0);
  EXPECT_NEAR(back.depth.at<float>(static_cast<int>(k.cy), static_cast<int>(k.cx)), 6.0f, 0.02f);
}

TEST(OmniCamera, BadIntrinsicsAreRefused) {
  EXPECT_THROW(Panorama(1, 10), InvalidArgument);
  EXPECT_THROW(Panorama(16385, 10), InvalidArgument);
  EXPECT_THROW(Panorama(16384, 16384), InvalidArgument);  // 2^28 px: past kMaxImagePixels
  EXPECT_NO_THROW(Panorama(16384, 8192));
  EXPECT_THROW(MeiCamera(MeiIntrinsics{.width = 100000, .height = 100000}), InvalidArgument);
  MeiIntrinsics k;
  k.fx = 0;
  EXPECT_THROW(MeiCamera{k}, InvalidArgument);
}

}  // namespace
}  // namespace pose::sensors
