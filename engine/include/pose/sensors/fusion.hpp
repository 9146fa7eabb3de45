#pragma once
/// Camera–LiDAR fusion (POSE Sec. IV-A, after SEDEM): a LiDAR scan is projected into a
/// camera frame, giving a LiDAR depth image registered to the camera; instance masks select
/// the points of each detected object, kept within the detection range d_max. Background
/// points that project just inside a mask border (mask-edge bleeding, from parallax and
/// mask dilation) are rejected by a depth-consistency test: a point farther than the
/// nearest LiDAR depth of the same mask within a small pixel window by more than a
/// tolerance, or farther than the mask's median range by more than the object's own spread,
/// is background seen past the object's silhouette.
#include <cstdint>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "pose/robot/detection_mask.hpp"
#include "pose/sensors/lidar_model.hpp"
#include "pose/sensors/omni_camera.hpp"

namespace pose::sensors {

struct FusionOptions {
  double detection_range_m = 6.0;  ///< d_max (paper: 6.0 m sim, 3.5 m real)
  double depth_tolerance_m = 0.3;  ///< edge test: allowed depth excess over the window minimum
  int edge_window_px = 2;          ///< half size of the edge-test window
  size_t min_points = 3;           ///< fewer accepted points: no detection
  /// Points lower than this above the floor (world z) are ground, never object: masks
  /// bleed onto the floor at an object's foot (ground removal, as any LiDAR pipeline does).
  double ground_clearance_m = 0.05;
  int num_classes = 65536;         ///< masks with class_id >= this are unknown
};

/// The points of one mask, in the world frame.
struct Detection {
  int32_t mask_id = 0;
  uint16_t class_id = 0;
  float score = 1.0f;
  std::vector<Vector3f> points_W;
  int mask_pixels = 0;   ///< mask area (px); the panoramic area S of the paper's units
  cv::Rect mask_box;     ///< bounding box of the mask in the image
  cv::Mat mask;          ///< CV_8UC1 over mask_box: 255 on the mask's pixels
};

/// Where every point and mask went. Nothing is dropped silently.
struct FusionStats {
  size_t points = 0;           ///< LiDAR returns offered
  size_t beyond_range = 0;     ///< farther than d_max from the camera
  size_t not_imaged = 0;       ///< behind the camera / outside its field of view or image
  size_t background = 0;       ///< on pixels of no (known) mask
  size_t ground = 0;           ///< in a mask but within ground_clearance_m of the floor
  size_t edge_rejected = 0;    ///< failed the depth-consistency test
  size_t accepted = 0;         ///< in a detection
  size_t in_small_masks = 0;   ///< accepted by a mask that had fewer than min_points
  size_t masks = 0;            ///< masks offered
  size_t masks_unknown_class = 0;
  size_t masks_empty = 0;      ///< listed but no pixel carries the id
  size_t masks_few_points = 0; ///< fewer than min_points accepted points
};

struct FusionResult {
  std::vector<Detection> detections;
  FusionStats stats;
  cv::Mat lidar_depth;  ///< CV_32FC1, range from the camera of the nearest return per pixel; +inf where none
};

/// Fuses one scan (its returns in the world frame) with one frame, in five stages: the
/// masks' detections, projection into the frame (registered depth image), the window depth
/// test, the per-mask median depth gate, and dropping masks with too few points.
/// `instance` is the frame's CV_32SC1 mask-id image (0 = no mask), T_W_C the camera pose
/// (in the model's own frame convention). Throws InvalidArgument if the image size does
/// not match the camera model or the image type is not CV_32SC1 (the frame is refused
/// whole; nothing is half-fused).
FusionResult fuseScan(std::span<const Vector3f> points_W, const CameraModel& camera, const cv::Mat& instance,
                      const Isometry3d& T_W_C, const std::vector<robot::MaskInfo>& masks, const FusionOptions& options);

/// The masks of a ground-truth instance image: every non-zero id, with the class looked up
/// by `class_of(id)` (the simulator's scene table).
template <typename ClassOf>
std::vector<robot::MaskInfo> masksFromInstanceImage(const cv::Mat& instance, ClassOf&& class_of) {
  std::vector<int32_t> ids;
  for (int v = 0; v < instance.rows; ++v)
    for (int u = 0; u < instance.cols; ++u) {
      const int32_t id = instance.at<int32_t>(v, u);
      if (id != 0 && (ids.empty() || ids.back() != id)) ids.push_back(id);
    }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<robot::MaskInfo> out;
  for (int32_t id : ids) out.push_back({id, class_of(id), 1.0f});
  return out;
}

}  // namespace pose::sensors
