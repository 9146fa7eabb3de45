#pragma once
/// The omnidirectional camera (POSE Sec. III / V): an equirectangular panorama and, for
/// fidelity with the real rig, two back-to-back fisheyes under the unified spherical model
/// (Mei & Rives 2007) in OpenCV's cv::omnidir conventions. Rendered with Embree: RGB with
/// Lambert shading by semantic class, depth, and an instance-id image that serves as the
/// ground-truth instance segmentation (as in the paper's simulation).
///
/// Frames: the camera frame C of the panorama is x forward, y left, z up (the body's axes);
/// a fisheye's optical frame F is OpenCV's (z along the optical axis, x right, y down).
#include <cstdint>
#include <optional>

#include <opencv2/core.hpp>

#include "pose/core/types.hpp"
#include "pose/raycast/mesh_scene.hpp"

namespace pose::sensors {

/// Rendered images; pixels whose ray hits nothing have instance 0, depth +inf, black RGB.
/// A channel that was not asked for (RenderOptions::channels) is an empty cv::Mat.
struct CameraFrame {
  cv::Mat rgb;       ///< CV_8UC3 (BGR, OpenCV order)
  cv::Mat instance;  ///< CV_32SC1 instance ids
  cv::Mat depth;     ///< CV_32FC1 range along the ray (m)
  Isometry3d T_W_C = Isometry3d::Identity();  ///< camera pose when rendered
};

/// Largest image a camera model renders: 16384 px a side and 2^27 px in all (8192 x 16384),
/// ~1.5 GB with its three channels. A frame is allocated whole, so larger asks would take
/// the machine's memory rather than fail.
inline constexpr int kMaxImageSide = 16384;
inline constexpr int64_t kMaxImagePixels = int64_t{1} << 27;
/// Throws InvalidArgument naming `what` unless 2 <= width, height <= kMaxImageSide and
/// width x height <= kMaxImagePixels.
void checkImageSize(int width, int height, const char* what);

/// The images render() produces, as a bit mask.
enum CameraChannel : uint8_t {
  kRgbChannel = 1,       ///< CameraFrame::rgb
  kInstanceChannel = 2,  ///< CameraFrame::instance
  kDepthChannel = 4,     ///< CameraFrame::depth
  kAllChannels = kRgbChannel | kInstanceChannel | kDepthChannel,
};

/// How render() casts its rays. kPackets and kPerPixel give the same pixels, bit for bit
/// (tests/sensors/render_parity_test.cpp).
enum class RenderKernel {
  kPackets,          ///< 4 × 4-pixel blocks as packets of 16 rays, oneTBB over image tiles
  kPerPixel,         ///< one rtcIntersect1 per pixel (the reference; the camera before packets)
  kCoherentPackets,  ///< kPackets with Embree's coherent traversal: faster, but a few
                     ///< pixels differ from kPerPixel (MeshScene::PacketTraversal::kCoherent)
};

struct RenderOptions {
  uint8_t channels = kAllChannels;  ///< CameraChannel bits; the others are left empty
  float max_range_m = 60.0f;        ///< rays end here; farther surfaces read as misses
  RenderKernel kernel = RenderKernel::kPackets;
};

/// What fusion needs of a camera: the image size and where a point of the camera's own
/// frame lands in the image (continuous pixel coordinates, (0, 0) = top-left corner).
class CameraModel {
 public:
  virtual ~CameraModel() = default;
  virtual int imageWidth() const = 0;
  virtual int imageHeight() const = 0;
  /// Nothing for points the camera does not image (behind it, outside the field of view).
  virtual std::optional<Eigen::Vector2d> imagePoint(const Vector3d& p_C) const = 0;
};

/// Equirectangular panorama: column u ↔ azimuth (forward at the centre, left to the left),
/// row v ↔ elevation (up at the top).
class Panorama : public CameraModel {
 public:
  Panorama(int width, int height);  ///< throws InvalidArgument outside checkImageSize
  int imageWidth() const override { return width_; }
  int imageHeight() const override { return height_; }
  std::optional<Eigen::Vector2d> imagePoint(const Vector3d& p_C) const override {
    if (p_C.squaredNorm() <= 0.0) return std::nullopt;
    return project(p_C);
  }
  int width() const { return width_; }
  int height() const { return height_; }
  /// Unit direction (camera frame) of pixel centre (u + 0.5, v + 0.5) at coordinates (u, v).
  Vector3d unproject(double u, double v) const;
  /// Continuous pixel coordinates of a direction (camera frame); any non-zero vector.
  Eigen::Vector2d project(const Vector3d& d_C) const;
  /// Renders the panorama at camera pose T_W_C. Throws InvalidArgument for a channel mask
  /// outside kAllChannels or a range that is not finite and > 0.
  CameraFrame render(const raycast::MeshScene& scene, const Isometry3d& T_W_C, const RenderOptions& options = {}) const;

 private:
  int width_, height_;
};

/// Unified spherical (Mei) model with radial-tangential distortion, OpenCV omnidir
/// conventions: K = [fx s cx; 0 fy cy; 0 0 1], D = (k1, k2, p1, p2), mirror parameter ξ.
struct MeiIntrinsics {
  double xi = 1.0;
  double fx = 160.0, fy = 160.0, cx = 320.0, cy = 320.0, skew = 0.0;
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0;
  int width = 640, height = 640;
  double max_angle_rad = 100.0 * kDegToRad;  ///< half field of view (the image circle)
};

class MeiCamera : public CameraModel {
 public:
  explicit MeiCamera(const MeiIntrinsics& k);
  int imageWidth() const override { return k_.width; }
  int imageHeight() const override { return k_.height; }
  std::optional<Eigen::Vector2d> imagePoint(const Vector3d& p_F) const override { return project(p_F); }
  const MeiIntrinsics& intrinsics() const { return k_; }
  /// Pixel of a point in the optical frame F; nothing if it lies outside the field of view.
  std::optional<Eigen::Vector2d> project(const Vector3d& p_F) const;
  /// Unit ray (frame F) of a pixel, inverting the distortion iteratively; nothing outside
  /// the model's domain or the field of view.
  std::optional<Vector3d> unproject(const Eigen::Vector2d& uv) const;
  /// Renders the fisheye at optical-frame pose T_W_F (errors as Panorama::render()).
  CameraFrame render(const raycast::MeshScene& scene, const Isometry3d& T_W_F, const RenderOptions& options = {}) const;

 private:
  MeiIntrinsics k_;
};

/// Optical-frame poses of the front and back fisheye of the rig, given the camera frame
/// C (x forward, y left, z up).
Isometry3d frontFisheyeFromCamera();
Isometry3d backFisheyeFromCamera();

/// The mask lookup a robot does: the instance id at the pixel where world point p_W
/// projects in a panorama frame (0 if it falls on background).
uint32_t instanceAt(const Panorama& pano, const CameraFrame& frame, const Vector3d& p_W);

/// Instance ids as a colour image for viewing (id 0 black).
cv::Mat colorizeInstances(const cv::Mat& instance);

}  // namespace pose::sensors
