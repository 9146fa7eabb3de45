#include "pose/mapping/frame_mapper.hpp"

#include <algorithm>
#include <cmath>

#include "pose/core/error.hpp"

namespace pose::mapping {

void addFusionStats(sensors::FusionStats* a, const sensors::FusionStats& b) {
  a->points += b.points;
  a->beyond_range += b.beyond_range;
  a->not_imaged += b.not_imaged;
  a->background += b.background;
  a->ground += b.ground;
  a->edge_rejected += b.edge_rejected;
  a->accepted += b.accepted;
  a->in_small_masks += b.in_small_masks;
  a->masks += b.masks;
  a->masks_unknown_class += b.masks_unknown_class;
  a->masks_empty += b.masks_empty;
  a->masks_few_points += b.masks_few_points;
}

FrameMapper::FrameMapper(const FrameMapperOptions& o)
    : options_(o), inserter_({.max_range_m = o.ray_range_m}) {
  requireArgument(o.resolution_m > 0, "FrameMapperOptions", "resolution_m", o.resolution_m, "must be > 0");
  requireArgument(o.ray_range_m > 0, "FrameMapperOptions", "ray_range_m", o.ray_range_m, "must be > 0");
  map_ = std::make_unique<map::OccupancyMap>(map::OccupancyMapOptions{.resolution_m = o.resolution_m});
  if (o.panorama_width > 0 && o.panorama_height > 0) camera_.emplace(o.panorama_width, o.panorama_height);
  if (o.semantic_mapping && camera_) {
    semantic::ObjectMapOptions om = o.object_map;
    om.resolution_m = o.resolution_m;
    objects_ = std::make_unique<semantic::ObjectMap>(om);
  }
}

const std::vector<uint64_t>& FrameMapper::insertScan(const Vector3d& origin_W, std::span<const Vector3f> points_W) {
  ++scans_;
  points_ += points_W.size();
  if (points_W.empty()) {
    static const std::vector<uint64_t> kNone;
    return kNone;
  }
  inserter_.insert(origin_W, points_W, map_.get());
  const std::vector<uint64_t>& touched = inserter_.lastTouchedBlocks();
  touched_.insert(touched_.end(), touched.begin(), touched.end());
  if (touched_.size() > 2 * touched_unique_ + kTouchedSlack) compactTouched();
  return touched;
}

void FrameMapper::compactTouched() {
  std::sort(touched_.begin(), touched_.end());
  touched_.erase(std::unique(touched_.begin(), touched_.end()), touched_.end());
  touched_unique_ = touched_.size();
}

FusedFrame FrameMapper::fuseFrame(std::span<const Vector3f> points_W, const cv::Mat& rgb, const cv::Mat& instance,
                                  const Isometry3d& T_W_C, const std::vector<robot::MaskInfo>& masks, double t_s) {
  if (!objects_) throw InvalidArgument("FrameMapper::fuseFrame: semantic mapping is off for this map");
  const auto size_ok = [&](const cv::Mat& m, int type) {
    return m.type() == type && m.cols == camera_->imageWidth() && m.rows == camera_->imageHeight();
  };
  if (!size_ok(rgb, CV_8UC3) || !size_ok(instance, CV_32SC1)) {
    throw InvalidArgument("FrameMapper::fuseFrame: the frame's images must be " +
                          std::to_string(camera_->imageWidth()) + " x " + std::to_string(camera_->imageHeight()) +
                          " (8-bit colour and 32-bit instance ids); got colour " + std::to_string(rgb.cols) + " x " +
                          std::to_string(rgb.rows) + ", ids " + std::to_string(instance.cols) + " x " +
                          std::to_string(instance.rows));
  }
  ++frames_;
  const sensors::FusionResult fused = sensors::fuseScan(points_W, *camera_, instance, T_W_C, masks, options_.fusion);
  addFusionStats(&fusion_, fused.stats);
  FusedFrame out;
  out.stats = fused.stats;
  objects_->integrate(fused.detections, rgb, T_W_C, t_s, &out.added);
  return out;
}

std::vector<uint64_t> FrameMapper::takeTouchedBlocks() {
  compactTouched();
  std::vector<uint64_t> out;
  out.swap(touched_);
  touched_unique_ = 0;
  return out;
}

void FrameMapper::replaceMap(map::OccupancyMap map) {
  map_ = std::make_unique<map::OccupancyMap>(std::move(map));
  // Every block is new to whoever reads the map incrementally (the planner's caches).
  touched_.clear();
  for (const map::BlockIndex& b : map_->sortedBlockIndices()) touched_.push_back(map::packBlock(b));
  compactTouched();
}

void FrameMapper::replaceObjects(semantic::ObjectMap objects) {
  if (!objects_) throw InvalidArgument("FrameMapper::replaceObjects: semantic mapping is off for this map");
  if (std::abs(objects.options().resolution_m - options_.resolution_m) > 1e-12) {
    throw InvalidArgument("FrameMapper::replaceObjects: the object models' resolution " +
                          std::to_string(objects.options().resolution_m) + " m differs from the map's");
  }
  objects_ = std::make_unique<semantic::ObjectMap>(std::move(objects));
}

}  // namespace pose::mapping
