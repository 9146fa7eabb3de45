// The packet kernel of the cameras against the per-pixel reference (one rtcIntersect1 per
// pixel, as the camera rendered before packets): the same images, pixel for pixel and bit
// for bit, in every built-in scene, and channel masks that leave out only what they say.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <random>
#include <string>

#include "pose/methods/profile.hpp"
#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"
#include "pose/sensors/omni_camera.hpp"
#include "pose/sim/scene_spec.hpp"
#include "pose/sim/sim_world.hpp"
#include "pose/sim/spot.hpp"

namespace pose::sensors {
namespace {

/// Number of pixels whose bytes differ (images of different size or type: all of them).
int differingPixels(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return std::max(a.rows * a.cols, b.rows * b.cols) + 1;
  const size_t bytes = a.elemSize();
  int n = 0;
  for (int v = 0; v < a.rows; ++v)
    for (int u = 0; u < a.cols; ++u) n += std::memcmp(a.ptr(v, u), b.ptr(v, u), bytes) != 0;
  return n;
}

void expectSameFrame(const CameraFrame& packets, const CameraFrame& reference) {
  EXPECT_EQ(differingPixels(packets.rgb, reference.rgb), 0) << "rgb";
  EXPECT_EQ(differingPixels(packets.instance, reference.instance), 0) << "instance";
  EXPECT_EQ(differingPixels(packets.depth, reference.depth), 0) << "depth";
  EXPECT_TRUE(packets.T_W_C.isApprox(reference.T_W_C, 0.0));
}

RenderOptions referenceKernel() {
  RenderOptions o;
  o.kernel = RenderKernel::kPerPixel;
  return o;
}

/// Camera poses of Spot in a scene: every start, and random places on the floor with random
/// heading, body pitch and roll (as postures give them).
std::vector<Isometry3d> cameraPoses(const sim::SimWorld& w, const sim::SpotParams& spot, int random_poses) {
  std::vector<Isometry3d> poses;
  for (const sim::PlanarPose& s : w.spec.starts) poses.push_back(sim::cameraPose(robot::BodyState{s.x_m, s.y_m, s.yaw_rad, 0, 0}, spot));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> x(0.6, w.spec.size_m.x() - 0.6), y(0.6, w.spec.size_m.y() - 0.6);
  std::uniform_real_distribution<double> yaw(-kPi, kPi), tilt(-20 * kDegToRad, 20 * kDegToRad);
  for (int k = 0; k < random_poses; ++k) poses.push_back(sim::cameraPose(robot::BodyState{x(rng), y(rng), yaw(rng), tilt(rng), tilt(rng)}, spot));
  return poses;
}

TEST(RenderParity, PanoramaPacketsEqualPerPixelInEveryBuiltinScene) {
  const Panorama pano(1024, 512);
  int frames = 0, hit_pixels = 0;
  for (const std::string& name : sim::builtinSceneNames()) {
    SCOPED_TRACE(name);
    const sim::SimWorld w = sim::buildWorld(sim::loadBuiltinScene(name));
    const sim::SpotParams spot = methods::builtinProfile(w.spec.profile).spot;
    for (const Isometry3d& T_W_C : cameraPoses(w, spot, 2)) {
      const CameraFrame reference = pano.render(w.scene, T_W_C, referenceKernel());
      expectSameFrame(pano.render(w.scene, T_W_C), reference);
      hit_pixels += cv::countNonZero(reference.depth < std::numeric_limits<float>::infinity());
      ++frames;
    }
  }
  EXPECT_GE(frames, 12);
  EXPECT_GT(hit_pixels, frames * 1024 * 256) << "the frames should mostly see surfaces";
}

/// Pixels at which two frames differ in any channel.
int differingPixelsAnyChannel(const CameraFrame& a, const CameraFrame& b) {
  int n = 0;
  for (int v = 0; v < a.depth.rows; ++v) {
    for (int u = 0; u < a.depth.cols; ++u) {
      n += std::memcmp(a.rgb.ptr(v, u), b.rgb.ptr(v, u), 3) != 0 ||
           a.instance.at<int32_t>(v, u) != b.instance.at<int32_t>(v, u) ||
           std::bit_cast<int32_t>(a.depth.at<float>(v, u)) != std::bit_cast<int32_t>(b.depth.at<float>(v, u));
    }
  }
  return n;
}

TEST(RenderParity, CoherentPacketsDepartFromTheReferenceAtAFewPixels) {
  // The opt-in kernel, Embree's frustum traversal of coherent packets, culls by a
  // packet-wide distance: most departures are depths 1–3 float ulps off where coplanar
  // triangles of one mesh overlap, and now and then a ray grazing an edge sees another
  // surface. This pins how rare that is on these frames, and why it is not the default.
  const Panorama pano(1024, 512);
  RenderOptions coherent;
  coherent.kernel = RenderKernel::kCoherentPackets;
  int differing_total = 0;
  for (const std::string& name : {std::string("warehouse"), std::string("factory_a")}) {
    SCOPED_TRACE(name);
    const sim::SimWorld w = sim::buildWorld(sim::loadBuiltinScene(name));
    const sim::SpotParams spot = methods::builtinProfile(w.spec.profile).spot;
    for (const Isometry3d& T_W_C : cameraPoses(w, spot, 1)) {
      const int differing =
          differingPixelsAnyChannel(pano.render(w.scene, T_W_C, coherent), pano.render(w.scene, T_W_C, referenceKernel()));
      EXPECT_LE(differing, 1024 * 512 / 1000) << "more than 0.1 % of the pixels differ";
      differing_total += differing;
    }
  }
  EXPECT_GT(differing_total, 0) << "the kernels now agree: make kCoherentPackets the default";
}

TEST(RenderParity, OddSizesShortRangesAndFisheyesEqualPerPixel) {
  const sim::SimWorld w = sim::buildWorld(sim::loadBuiltinScene("warehouse"));
  const sim::SpotParams spot = methods::builtinProfile(w.spec.profile).spot;
  const Isometry3d T_W_C = cameraPoses(w, spot, 1).back();
  // Sizes that are not multiples of the 4 × 4 blocks or the tiles; a range that cuts surfaces.
  for (const auto& [width, height, range_m] : {std::tuple{2, 2, 60.0f}, std::tuple{333, 97, 60.0f}, std::tuple{1024, 512, 4.0f}}) {
    SCOPED_TRACE(std::to_string(width) + " x " + std::to_string(height));
    const Panorama pano(width, height);
    RenderOptions packets, reference = referenceKernel();
    packets.max_range_m = reference.max_range_m = range_m;
    expectSameFrame(pano.render(w.scene, T_W_C, packets), pano.render(w.scene, T_W_C, reference));
  }
  MeiIntrinsics k;
  k.xi = 1.1;
  k.k1 = -0.03;
  k.p1 = 0.001;
  const MeiCamera fisheye(k);
  for (const Isometry3d& T_C_F : {frontFisheyeFromCamera(), backFisheyeFromCamera()}) {
    const CameraFrame reference = fisheye.render(w.scene, T_W_C * T_C_F, referenceKernel());
    EXPECT_GT(cv::countNonZero(reference.depth == std::numeric_limits<float>::infinity()), 0)
        << "the image circle should leave background corners";
    expectSameFrame(fisheye.render(w.scene, T_W_C * T_C_F), reference);
  }
}

TEST(RenderParity, ChannelMasksLeaveOutOnlyWhatTheySay) {
  const sim::SimWorld w = sim::buildWorld(sim::loadBuiltinScene("factory_a"));
  const sim::SpotParams spot = methods::builtinProfile(w.spec.profile).spot;
  const Isometry3d T_W_C = cameraPoses(w, spot, 0).front();
  const Panorama pano(512, 256);
  const CameraFrame all = pano.render(w.scene, T_W_C, referenceKernel());
  for (const RenderKernel kernel : {RenderKernel::kPackets, RenderKernel::kPerPixel}) {
    for (uint8_t channels = 0; channels <= kAllChannels; ++channels) {
      SCOPED_TRACE(std::to_string(channels));
      RenderOptions o;
      o.channels = channels;
      o.kernel = kernel;
      const CameraFrame f = pano.render(w.scene, T_W_C, o);
      EXPECT_EQ(differingPixels(f.rgb, (channels & kRgbChannel) ? all.rgb : cv::Mat()), 0);
      EXPECT_EQ(differingPixels(f.instance, (channels & kInstanceChannel) ? all.instance : cv::Mat()), 0);
      EXPECT_EQ(differingPixels(f.depth, (channels & kDepthChannel) ? all.depth : cv::Mat()), 0);
    }
  }
  RenderOptions bad;
  bad.channels = 8;
  EXPECT_THROW(pano.render(w.scene, T_W_C, bad), InvalidArgument);
  bad = RenderOptions{};
  bad.max_range_m = 0.0f;
  EXPECT_THROW(pano.render(w.scene, T_W_C, bad), InvalidArgument);
  bad.max_range_m = std::numeric_limits<float>::infinity();
  EXPECT_THROW(MeiCamera(MeiIntrinsics{}).render(w.scene, T_W_C, bad), InvalidArgument);
}

}  // namespace
}  // namespace pose::sensors
