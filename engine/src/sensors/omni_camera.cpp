#include "pose/sensors/omni_camera.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "pose/core/error.hpp"
#include "pose/core/random.hpp"

namespace pose::sensors {
namespace {

/// Colour of a semantic class (BGR), stable across runs.
cv::Vec3b classColour(uint16_t semantic_class) {
  if (semantic_class == 0) return {150, 150, 150};
  const uint64_t h = mix64(semantic_class);
  return {static_cast<uint8_t>(60 + h % 180), static_cast<uint8_t>(60 + (h >> 8) % 180),
          static_cast<uint8_t>(60 + (h >> 16) % 180)};
}

/// Lambert-shaded class colour `c` of a pixel whose ray, along dir_W as cast (not
/// normalised), hit `h` (the reference kernel's arithmetic).
cv::Vec3b shadedColour(const cv::Vec3b& c, const raycast::MeshHit& h, const Vector3f& dir_W) {
  const float shade = 0.35f + 0.65f * std::abs(h.normal_W.dot(dir_W));
  return cv::Vec3b(static_cast<uint8_t>(c[0] * shade), static_cast<uint8_t>(c[1] * shade),
                   static_cast<uint8_t>(c[2] * shade));
}

void checkOptions(const RenderOptions& o, const char* what) {
  requireArgument((o.channels & ~kAllChannels) == 0, what, "channels", o.channels,
                  "must be a mask of kRgbChannel | kInstanceChannel | kDepthChannel");
  requireArgument(std::isfinite(o.max_range_m) && o.max_range_m > 0.0f, what, "max_range_m", o.max_range_m,
                  "must be finite and > 0");
}

/// An empty frame with the requested channels allocated (pixels undefined).
CameraFrame allocateFrame(int width, int height, uint8_t channels, const Isometry3d& T_W_C) {
  CameraFrame f;
  f.T_W_C = T_W_C;
  if (channels & kRgbChannel) f.rgb.create(height, width, CV_8UC3);
  if (channels & kInstanceChannel) f.instance.create(height, width, CV_32SC1);
  if (channels & kDepthChannel) f.depth.create(height, width, CV_32FC1);
  return f;
}

/// Writes pixels into the channels a frame has.
class PixelWriter {
 public:
  PixelWriter(CameraFrame& f, const raycast::MeshScene& scene)
      : width_(static_cast<size_t>(std::max({f.rgb.cols, f.instance.cols, f.depth.cols}))),
        rgb_(f.rgb.empty() ? nullptr : f.rgb.ptr<cv::Vec3b>()),
        instance_(f.instance.empty() ? nullptr : f.instance.ptr<int32_t>()),
        depth_(f.depth.empty() ? nullptr : f.depth.ptr<float>()) {
    if (rgb_ == nullptr) return;
    colours_.resize(scene.numGeometries());
    for (uint32_t g = 0; g < colours_.size(); ++g) colours_[g] = classColour(scene.label(g).semantic_class);
  }
  /// Pixel (u, v): what a ray along dir_W (as cast) found, or the background values when
  /// `h` is null or a miss.
  void write(int u, int v, const raycast::MeshHit* h, const Vector3f& dir_W) const {
    const size_t i = static_cast<size_t>(v) * width_ + static_cast<size_t>(u);
    const bool hit = h != nullptr && h->hit();
    if (rgb_) rgb_[i] = hit ? shadedColour(colours_[h->geometry_id], *h, dir_W) : cv::Vec3b(0, 0, 0);
    if (instance_) instance_[i] = hit ? static_cast<int32_t>(h->instance_id) : 0;
    if (depth_) depth_[i] = hit ? h->distance_m : std::numeric_limits<float>::infinity();
  }

 private:
  size_t width_;  // the images are continuous (allocated by allocateFrame)
  cv::Vec3b* rgb_;
  int32_t* instance_;
  float* depth_;
  std::vector<cv::Vec3b> colours_;  ///< class colour of each geometry of the scene
};

/// The reference kernel, the camera's code before packets: one ray per pixel (directions in
/// the world frame) through MeshScene::castRays, all channels; the ones not asked for are
/// dropped at the end.
CameraFrame renderPerPixel(const raycast::MeshScene& scene, const Isometry3d& T_W_C, int width, int height,
                           const std::vector<Vector3f>& dirs_W, const std::vector<uint8_t>& valid,
                           const RenderOptions& options) {
  CameraFrame f;
  f.T_W_C = T_W_C;
  f.rgb = cv::Mat(height, width, CV_8UC3, cv::Scalar(0, 0, 0));
  f.instance = cv::Mat(height, width, CV_32SC1, cv::Scalar(0));
  f.depth = cv::Mat(height, width, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
  std::vector<raycast::MeshHit> hits(dirs_W.size());
  scene.castRays(T_W_C.translation().cast<float>(), dirs_W, options.max_range_m, hits);
  for (int v = 0; v < height; ++v) {
    for (int u = 0; u < width; ++u) {
      const size_t i = static_cast<size_t>(v) * static_cast<size_t>(width) + static_cast<size_t>(u);
      const raycast::MeshHit& h = hits[i];
      if (!valid[i] || !h.hit()) continue;
      const float shade = 0.35f + 0.65f * std::abs(h.normal_W.dot(dirs_W[i]));
      const cv::Vec3b c = classColour(h.semantic_class);
      f.rgb.at<cv::Vec3b>(v, u) = cv::Vec3b(static_cast<uint8_t>(c[0] * shade), static_cast<uint8_t>(c[1] * shade),
                                            static_cast<uint8_t>(c[2] * shade));
      f.instance.at<int32_t>(v, u) = static_cast<int32_t>(h.instance_id);
      f.depth.at<float>(v, u) = h.distance_m;
    }
  }
  if (!(options.channels & kRgbChannel)) f.rgb = cv::Mat();
  if (!(options.channels & kInstanceChannel)) f.instance = cv::Mat();
  if (!(options.channels & kDepthChannel)) f.depth = cv::Mat();
  return f;
}

/// Image tiles (one oneTBB task each) and the pixel blocks cast as one packet.
constexpr int kTileWidth = 32, kTileHeight = 16, kBlockWidth = 4, kBlockHeight = 4;
static_assert(kBlockWidth * kBlockHeight == raycast::MeshScene::kPacketSize);

/// The packet kernels: each kTileWidth × kTileHeight tile casts its pixels in kBlockWidth ×
/// kBlockHeight blocks, one packet each (8 × 2 and 16 × 1 blocks measured no faster).
/// ray_of(u, v, &dir_W) gives the world-frame direction of pixel (u, v), or false for a
/// pixel outside the camera's image (background).
template <class RayOf>
CameraFrame renderPackets(const raycast::MeshScene& scene, const Isometry3d& T_W_C, int width, int height,
                          const RenderOptions& options, const RayOf& ray_of) {
  CameraFrame f = allocateFrame(width, height, options.channels, T_W_C);
  if (options.channels == 0) return f;
  const Vector3f origin_W = T_W_C.translation().cast<float>();
  const PixelWriter out(f, scene);
  const auto traversal = options.kernel == RenderKernel::kCoherentPackets
                             ? raycast::MeshScene::PacketTraversal::kCoherent
                             : raycast::MeshScene::PacketTraversal::kHybrid;
  const int tiles_x = (width + kTileWidth - 1) / kTileWidth;
  const int tiles = tiles_x * ((height + kTileHeight - 1) / kTileHeight);
  tbb::parallel_for(tbb::blocked_range<int>(0, tiles), [&](const tbb::blocked_range<int>& r) {
    std::vector<Vector3f> dirs_W;
    std::vector<std::pair<int, int>> pixels;
    std::vector<raycast::MeshHit> hits;
    dirs_W.reserve(kTileWidth * kTileHeight);
    pixels.reserve(kTileWidth * kTileHeight);
    for (int t = r.begin(); t != r.end(); ++t) {
      const int u0 = (t % tiles_x) * kTileWidth, v0 = (t / tiles_x) * kTileHeight;
      const int u_end = std::min(u0 + kTileWidth, width), v_end = std::min(v0 + kTileHeight, height);
      dirs_W.clear();
      pixels.clear();
      for (int bv = v0; bv < v_end; bv += kBlockHeight) {
        for (int bu = u0; bu < u_end; bu += kBlockWidth) {
          for (int v = bv; v < std::min(bv + kBlockHeight, v_end); ++v) {
            for (int u = bu; u < std::min(bu + kBlockWidth, u_end); ++u) {
              Vector3f d_W = Vector3f::Zero();
              if (ray_of(u, v, &d_W)) {
                dirs_W.push_back(d_W);
                pixels.emplace_back(u, v);
              } else {
                out.write(u, v, nullptr, d_W);
              }
            }
          }
        }
      }
      hits.resize(dirs_W.size());
      scene.castRayPackets(origin_W, dirs_W, options.max_range_m, hits, traversal);
      for (size_t i = 0; i < hits.size(); ++i) out.write(pixels[i].first, pixels[i].second, &hits[i], dirs_W[i]);
    }
  });
  return f;
}

}  // namespace

void checkImageSize(int width, int height, const char* what) {
  requireArgument(width >= 2 && width <= kMaxImageSide, what, "width", width, "must lie in [2, 16384]");
  requireArgument(height >= 2 && height <= kMaxImageSide, what, "height", height, "must lie in [2, 16384]");
  requireArgument(int64_t{width} * height <= kMaxImagePixels, what, "width x height",
                  static_cast<double>(int64_t{width} * height), "must be at most 2^27 pixels");
}

Panorama::Panorama(int width, int height) : width_(width), height_(height) {
  checkImageSize(width, height, "Panorama");
}

Vector3d Panorama::unproject(double u, double v) const {
  const double azimuth = kPi * (1.0 - 2.0 * u / width_);
  const double elevation = kPi * (0.5 - v / height_);
  return Vector3d(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                  std::sin(elevation));
}

Eigen::Vector2d Panorama::project(const Vector3d& d_C) const {
  const Vector3d d = d_C.normalized();
  const double azimuth = std::atan2(d.y(), d.x());
  const double elevation = std::asin(std::clamp(d.z(), -1.0, 1.0));
  return Eigen::Vector2d(width_ * (1.0 - azimuth / kPi) / 2.0, height_ * (0.5 - elevation / kPi));
}

CameraFrame Panorama::render(const raycast::MeshScene& scene, const Isometry3d& T_W_C,
                             const RenderOptions& options) const {
  checkOptions(options, "Panorama::render");
  const Matrix3d R = T_W_C.linear();
  if (options.kernel == RenderKernel::kPerPixel) {
    std::vector<Vector3f> dirs(static_cast<size_t>(width_) * static_cast<size_t>(height_));
    for (int v = 0; v < height_; ++v)
      for (int u = 0; u < width_; ++u)
        dirs[static_cast<size_t>(v) * static_cast<size_t>(width_) + static_cast<size_t>(u)] =
            (R * unproject(u + 0.5, v + 0.5)).cast<float>();
    return renderPerPixel(scene, T_W_C, width_, height_, dirs, std::vector<uint8_t>(dirs.size(), 1), options);
  }
  // The directions separate into a column (azimuth) and a row (elevation) factor; the same
  // double arithmetic as unproject(), so the rays are the reference's to the bit.
  std::vector<double> cos_az(static_cast<size_t>(width_)), sin_az(cos_az.size());
  std::vector<double> cos_el(static_cast<size_t>(height_)), sin_el(cos_el.size());
  for (int u = 0; u < width_; ++u) {
    const double azimuth = kPi * (1.0 - 2.0 * (u + 0.5) / width_);
    cos_az[static_cast<size_t>(u)] = std::cos(azimuth);
    sin_az[static_cast<size_t>(u)] = std::sin(azimuth);
  }
  for (int v = 0; v < height_; ++v) {
    const double elevation = kPi * (0.5 - (v + 0.5) / height_);
    cos_el[static_cast<size_t>(v)] = std::cos(elevation);
    sin_el[static_cast<size_t>(v)] = std::sin(elevation);
  }
  return renderPackets(scene, T_W_C, width_, height_, options, [&](int u, int v, Vector3f* d_W) {
    const auto iu = static_cast<size_t>(u), iv = static_cast<size_t>(v);
    *d_W = (R * Vector3d(cos_el[iv] * cos_az[iu], cos_el[iv] * sin_az[iu], sin_el[iv])).cast<float>();
    return true;
  });
}

MeiCamera::MeiCamera(const MeiIntrinsics& k) : k_(k) {
  requireArgument(k.xi >= 0.0, "MeiIntrinsics", "xi", k.xi, "must be >= 0");
  requireArgument(k.fx > 0 && k.fy > 0, "MeiIntrinsics", "fx", k.fx, "focal lengths must be > 0");
  checkImageSize(k.width, k.height, "MeiIntrinsics");
  requireArgument(k.max_angle_rad > 0 && k.max_angle_rad <= kPi, "MeiIntrinsics", "max_angle_rad", k.max_angle_rad,
                  "must lie in (0, pi]");
}

std::optional<Eigen::Vector2d> MeiCamera::project(const Vector3d& p_F) const {
  const double n = p_F.norm();
  if (n <= 0.0) return std::nullopt;
  const Vector3d s = p_F / n;
  if (std::acos(std::clamp(s.z(), -1.0, 1.0)) > k_.max_angle_rad || s.z() + k_.xi <= 1e-12) return std::nullopt;
  // cv::omnidir::projectPoints: lift to the sphere, shift by ξ, perspective, distort.
  const double x = s.x() / (s.z() + k_.xi), y = s.y() / (s.z() + k_.xi);
  const double r2 = x * x + y * y, radial = 1.0 + k_.k1 * r2 + k_.k2 * r2 * r2;
  const double xd = x * radial + 2.0 * k_.p1 * x * y + k_.p2 * (r2 + 2.0 * x * x);
  const double yd = y * radial + k_.p1 * (r2 + 2.0 * y * y) + 2.0 * k_.p2 * x * y;
  return Eigen::Vector2d(k_.fx * xd + k_.skew * yd + k_.cx, k_.fy * yd + k_.cy);
}

std::optional<Vector3d> MeiCamera::unproject(const Eigen::Vector2d& uv) const {
  const double yd = (uv.y() - k_.cy) / k_.fy;
  const double xd = (uv.x() - k_.cx - k_.skew * yd) / k_.fx;
  // Invert the distortion by fixed-point iteration (as cv::omnidir::undistortPoints does).
  double x = xd, y = yd;
  for (int it = 0; it < 30; ++it) {
    const double r2 = x * x + y * y, radial = 1.0 + k_.k1 * r2 + k_.k2 * r2 * r2;
    const double dx = 2.0 * k_.p1 * x * y + k_.p2 * (r2 + 2.0 * x * x);
    const double dy = k_.p1 * (r2 + 2.0 * y * y) + 2.0 * k_.p2 * x * y;
    x = (xd - dx) / radial;
    y = (yd - dy) / radial;
  }
  const double r2 = x * x + y * y;
  const double disc = 1.0 + (1.0 - k_.xi * k_.xi) * r2;
  if (disc < 0.0) return std::nullopt;  // outside the model's image
  const double f = (k_.xi + std::sqrt(disc)) / (r2 + 1.0);
  const Vector3d s(f * x, f * y, f - k_.xi);
  if (std::acos(std::clamp(s.z() / s.norm(), -1.0, 1.0)) > k_.max_angle_rad) return std::nullopt;
  return s.normalized();
}

CameraFrame MeiCamera::render(const raycast::MeshScene& scene, const Isometry3d& T_W_F,
                              const RenderOptions& options) const {
  checkOptions(options, "MeiCamera::render");
  const Matrix3d R = T_W_F.linear();
  if (options.kernel == RenderKernel::kPerPixel) {
    const size_t n = static_cast<size_t>(k_.width) * static_cast<size_t>(k_.height);
    std::vector<Vector3f> dirs(n, Vector3f::UnitZ());
    std::vector<uint8_t> valid(n, 0);
    for (int v = 0; v < k_.height; ++v) {
      for (int u = 0; u < k_.width; ++u) {
        const auto ray = unproject(Eigen::Vector2d(u + 0.5, v + 0.5));
        if (!ray) continue;
        const size_t i = static_cast<size_t>(v) * static_cast<size_t>(k_.width) + static_cast<size_t>(u);
        dirs[i] = (R * *ray).cast<float>();
        valid[i] = 1;
      }
    }
    return renderPerPixel(scene, T_W_F, k_.width, k_.height, dirs, valid, options);
  }
  return renderPackets(scene, T_W_F, k_.width, k_.height, options, [&](int u, int v, Vector3f* d_W) {
    const auto ray = unproject(Eigen::Vector2d(u + 0.5, v + 0.5));
    if (ray) *d_W = (R * *ray).cast<float>();
    return ray.has_value();
  });
}

Isometry3d frontFisheyeFromCamera() {
  // Optical z = camera x (forward), optical x = -camera y (right), optical y = -camera z (down).
  Isometry3d T = Isometry3d::Identity();
  T.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return T;
}

Isometry3d backFisheyeFromCamera() {
  Isometry3d T = Isometry3d::Identity();
  T.linear() << 0, 0, -1, 1, 0, 0, 0, -1, 0;
  return T;
}

uint32_t instanceAt(const Panorama& pano, const CameraFrame& frame, const Vector3d& p_W) {
  const Vector3d d_C = frame.T_W_C.inverse() * p_W;
  if (d_C.norm() <= 0.0) return 0;
  const Eigen::Vector2d uv = pano.project(d_C);
  const int u = std::clamp(static_cast<int>(uv.x()), 0, pano.width() - 1);
  const int v = std::clamp(static_cast<int>(uv.y()), 0, pano.height() - 1);
  return static_cast<uint32_t>(frame.instance.at<int32_t>(v, u));
}

cv::Mat colorizeInstances(const cv::Mat& instance) {
  cv::Mat out(instance.rows, instance.cols, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int v = 0; v < instance.rows; ++v)
    for (int u = 0; u < instance.cols; ++u) {
      const int32_t id = instance.at<int32_t>(v, u);
      if (id == 0) continue;
      const uint64_t h = mix64(static_cast<uint64_t>(id) + 17);
      out.at<cv::Vec3b>(v, u) = cv::Vec3b(static_cast<uint8_t>(h), static_cast<uint8_t>(h >> 8), static_cast<uint8_t>(h >> 16));
    }
  return out;
}

}  // namespace pose::sensors
