#include "pose/sensors/fusion.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "pose/core/error.hpp"

namespace pose::sensors {

namespace {

/// A return that landed on a mask pixel, waiting for the depth tests.
struct Projected {
  size_t point;
  int u, v;
  float range;
  size_t detection;
};

/// Stage 1: the detections of the masks of known classes (one per id), their pixel counts,
/// boxes and mask crops from one image pass. `index` maps a mask id to its detection.
void collectMasks(const cv::Mat& instance, const std::vector<robot::MaskInfo>& masks, const FusionOptions& o,
                  FusionResult* r, std::unordered_map<int32_t, size_t>* index) {
  const int w = instance.cols, h = instance.rows;
  for (const robot::MaskInfo& m : masks) {
    if (m.class_id >= o.num_classes || m.mask_id == 0) {
      ++r->stats.masks_unknown_class;
      continue;
    }
    if (index->count(m.mask_id)) continue;  // a repeated id is the same mask
    index->emplace(m.mask_id, r->detections.size());
    Detection d;
    d.mask_id = m.mask_id;
    d.class_id = m.class_id;
    d.score = m.score;
    d.mask_box = cv::Rect(w, h, 0, 0);
    r->detections.push_back(d);
  }
  std::vector<cv::Point> lo(r->detections.size(), cv::Point(w, h)), hi(r->detections.size(), cv::Point(-1, -1));
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const auto it = index->find(instance.at<int32_t>(v, u));
      if (it == index->end()) continue;
      ++r->detections[it->second].mask_pixels;
      lo[it->second] = cv::Point(std::min(lo[it->second].x, u), std::min(lo[it->second].y, v));
      hi[it->second] = cv::Point(std::max(hi[it->second].x, u), std::max(hi[it->second].y, v));
    }
  }
  for (size_t i = 0; i < r->detections.size(); ++i) {
    Detection& d = r->detections[i];
    if (d.mask_pixels == 0) continue;
    d.mask_box = cv::Rect(lo[i], hi[i] + cv::Point(1, 1));
    d.mask = instance(d.mask_box) == d.mask_id;  // 255 inside the mask
  }
}

/// Stage 2: projects every return: the registered depth image (nearest return per pixel)
/// and the returns on mask pixels above the ground, counting where the others went.
std::vector<Projected> projectPoints(std::span<const Vector3f> points_W, const CameraModel& camera,
                                     const cv::Mat& instance, const Isometry3d& T_W_C,
                                     const std::unordered_map<int32_t, size_t>& index, const FusionOptions& o,
                                     FusionResult* r) {
  const int w = camera.imageWidth(), h = camera.imageHeight();
  FusionStats& st = r->stats;
  r->lidar_depth = cv::Mat(h, w, CV_32FC1, cv::Scalar(std::numeric_limits<float>::infinity()));
  const Isometry3d T_C_W = T_W_C.inverse();
  std::vector<Projected> candidates;
  for (size_t i = 0; i < points_W.size(); ++i) {
    const Vector3d p_C = T_C_W * points_W[i].cast<double>();
    const double range = p_C.norm();
    if (range > o.detection_range_m) {
      ++st.beyond_range;
      continue;
    }
    const std::optional<Eigen::Vector2d> uv = camera.imagePoint(p_C);
    if (!uv || !(uv->x() >= 0.0 && uv->x() < w && uv->y() >= 0.0 && uv->y() < h)) {
      ++st.not_imaged;
      continue;
    }
    const int u = static_cast<int>(uv->x()), v = static_cast<int>(uv->y());
    float& z = r->lidar_depth.at<float>(v, u);
    z = std::min(z, static_cast<float>(range));
    const auto it = index.find(instance.at<int32_t>(v, u));
    if (it == index.end()) {
      ++st.background;
      continue;
    }
    if (points_W[i].z() < o.ground_clearance_m) {
      ++st.ground;
      continue;
    }
    candidates.push_back({i, u, v, static_cast<float>(range), it->second});
  }
  return candidates;
}

/// Stage 3: depth consistency — a return is kept when no return of the same mask within the
/// window is nearer by more than the tolerance (mask-edge bleeding).
void windowDepthTest(std::span<const Vector3f> points_W, const std::vector<Projected>& candidates,
                     const cv::Mat& instance, const FusionOptions& o, FusionResult* r) {
  const int w = instance.cols, h = instance.rows, k = o.edge_window_px;
  for (const Projected& c : candidates) {
    const int32_t id = r->detections[c.detection].mask_id;
    float nearest = c.range;
    for (int dv = -k; dv <= k; ++dv) {
      const int v = c.v + dv;
      if (v < 0 || v >= h) continue;
      for (int du = -k; du <= k; ++du) {
        int u = c.u + du;
        if (u < 0 || u >= w) continue;
        if (instance.at<int32_t>(v, u) == id) nearest = std::min(nearest, r->lidar_depth.at<float>(v, u));
      }
    }
    if (c.range > nearest + o.depth_tolerance_m) {
      ++r->stats.edge_rejected;
      continue;
    }
    r->detections[c.detection].points_W.push_back(points_W[c.point]);
    ++r->stats.accepted;
  }
}

/// Stage 4: gross depth gate per mask. Where the LiDAR saw none of the object near the
/// border the window test has nothing to compare with. A point farther than the mask's
/// median range by more than the object's own spread (10–90 % percentile box of its
/// points) is background seen past the silhouette.
void medianDepthGate(const Isometry3d& T_W_C, const FusionOptions& o, FusionResult* r) {
  for (Detection& d : r->detections) {
    if (d.points_W.size() < 8) continue;
    std::vector<float> ranges, xs, ys, zs;
    const Vector3f c = T_W_C.translation().cast<float>();
    for (const Vector3f& p : d.points_W) {
      ranges.push_back((p - c).norm());
      xs.push_back(p.x());
      ys.push_back(p.y());
      zs.push_back(p.z());
    }
    auto quantile = [](std::vector<float> v, double q) {
      const size_t at = static_cast<size_t>(q * static_cast<double>(v.size() - 1));
      std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(at), v.end());
      return v[at];
    };
    const float median = quantile(ranges, 0.5);
    const float spread = std::max({quantile(xs, 0.9) - quantile(xs, 0.1), quantile(ys, 0.9) - quantile(ys, 0.1),
                                   quantile(zs, 0.9) - quantile(zs, 0.1)});
    const float limit = median + std::max(static_cast<float>(o.depth_tolerance_m), spread);
    std::vector<Vector3f> inside;
    inside.reserve(d.points_W.size());
    for (size_t i = 0; i < d.points_W.size(); ++i) {
      if (ranges[i] > limit) {
        ++r->stats.edge_rejected;
        --r->stats.accepted;
      } else {
        inside.push_back(d.points_W[i]);
      }
    }
    d.points_W = std::move(inside);
  }
}

/// Stage 5: drops empty masks and masks with fewer than min_points accepted points.
void dropWeakDetections(const FusionOptions& o, FusionResult* r) {
  FusionStats& st = r->stats;
  std::vector<Detection> kept;
  for (Detection& d : r->detections) {
    if (d.mask_pixels == 0) {
      ++st.masks_empty;
    } else if (d.points_W.size() < o.min_points) {
      ++st.masks_few_points;
      st.accepted -= d.points_W.size();
      st.in_small_masks += d.points_W.size();
    } else {
      kept.push_back(std::move(d));
    }
  }
  r->detections = std::move(kept);
}

}  // namespace

FusionResult fuseScan(std::span<const Vector3f> points_W, const CameraModel& camera, const cv::Mat& instance,
                      const Isometry3d& T_W_C, const std::vector<robot::MaskInfo>& masks, const FusionOptions& o) {
  const int w = camera.imageWidth(), h = camera.imageHeight();
  if (instance.type() != CV_32SC1) throw InvalidArgument("fuseScan: instance image must be CV_32SC1 (int32 mask ids)");
  if (instance.cols != w || instance.rows != h) {
    throw InvalidArgument("fuseScan: instance image is " + std::to_string(instance.cols) + " x " +
                          std::to_string(instance.rows) + " px, the camera model " + std::to_string(w) + " x " +
                          std::to_string(h));
  }
  FusionResult r;
  r.stats.points = points_W.size();
  r.stats.masks = masks.size();
  std::unordered_map<int32_t, size_t> index;
  collectMasks(instance, masks, o, &r, &index);
  const std::vector<Projected> candidates = projectPoints(points_W, camera, instance, T_W_C, index, o, &r);
  windowDepthTest(points_W, candidates, instance, o, &r);
  medianDepthGate(T_W_C, o, &r);
  dropWeakDetections(o, &r);
  return r;
}

}  // namespace pose::sensors
