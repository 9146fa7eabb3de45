#pragma once
/// Turns sensor frames into the maps the planner reads: each LiDAR scan goes into the
/// occupancy map (POSE Sec. IV-A), and each camera frame with its scan and instance masks is
/// fused into the object models. The simulator's mission loop and the planning server's
/// sessions both map through this class, so a mission planned through the server sees
/// exactly the maps it would see in-process.
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "pose/map/occupancy_map.hpp"
#include "pose/raycast/scan_inserter.hpp"
#include "pose/semantic/object_map.hpp"
#include "pose/sensors/fusion.hpp"
#include "pose/sensors/omni_camera.hpp"

namespace pose::mapping {

struct FrameMapperOptions {
  double resolution_m = 0.1;
  double ray_range_m = 8.0;  ///< ρ_max: scans are inserted up to this range
  /// Panorama size of the camera frames; 0 × 0: no camera, hence no semantic mapping.
  int panorama_width = 1024, panorama_height = 512;
  bool semantic_mapping = true;
  sensors::FusionOptions fusion;          ///< d_max, num_classes, ...
  semantic::ObjectMapOptions object_map;  ///< δ_b, N_s; resolution follows resolution_m
};

/// What fusing one camera frame added.
struct FusedFrame {
  sensors::FusionStats stats;
  std::vector<semantic::ObjectMap::AddedVoxels> added;  ///< voxels each object saw first
};

class FrameMapper {
 public:
  /// Throws InvalidArgument for a bad resolution, range or panorama size.
  explicit FrameMapper(const FrameMapperOptions& options);

  const FrameMapperOptions& options() const { return options_; }
  bool semantic() const { return objects_ != nullptr; }
  /// The camera model frames must match (null without a camera).
  const sensors::Panorama* camera() const { return camera_ ? &*camera_ : nullptr; }

  /// Inserts one scan (points in the world frame). Returns the blocks it touched, ascending.
  const std::vector<uint64_t>& insertScan(const Vector3d& origin_W, std::span<const Vector3f> points_W);

  /// Fuses a camera frame (`rgb` CV_8UC3, `instance` CV_32SC1 of the camera's size) with
  /// the returns of the scan taken with it (world frame). Only with semantic mapping;
  /// throws InvalidArgument otherwise or when the images do not match the camera.
  FusedFrame fuseFrame(std::span<const Vector3f> points_W, const cv::Mat& rgb, const cv::Mat& instance,
                       const Isometry3d& T_W_C, const std::vector<robot::MaskInfo>& masks, double t_s);

  /// Blocks touched by scans since the previous call, ascending (what the planner's view
  /// calls touched_blocks).
  std::vector<uint64_t> takeTouchedBlocks();
  /// Entries held for the next takeTouchedBlocks (what that memory costs; bounded by about
  /// twice the map's blocks however long nobody takes them).
  size_t touchedEntriesHeld() const { return touched_.size(); }

  map::OccupancyMap& map() { return *map_; }
  const map::OccupancyMap& map() const { return *map_; }
  semantic::ObjectMap* objects() { return objects_.get(); }
  const semantic::ObjectMap* objects() const { return objects_.get(); }
  /// Replaces the occupancy map (a resumed session's snapshot); all its blocks count as
  /// touched.
  void replaceMap(map::OccupancyMap map);
  /// Replaces the object models (a resumed session's snapshot). Throws InvalidArgument
  /// without semantic mapping or when the resolutions differ.
  void replaceObjects(semantic::ObjectMap objects);

  size_t scans() const { return scans_; }
  size_t points() const { return points_; }
  size_t frames() const { return frames_; }
  const sensors::FusionStats& fusionStats() const { return fusion_; }

  /// Hands the maps over (the mapper is empty afterwards).
  std::unique_ptr<map::OccupancyMap> releaseMap() { return std::move(map_); }
  std::unique_ptr<semantic::ObjectMap> releaseObjects() { return std::move(objects_); }

 private:
  static constexpr size_t kTouchedSlack = 1 << 14;  ///< entries appended before a first compaction
  void compactTouched();

  FrameMapperOptions options_;
  std::unique_ptr<map::OccupancyMap> map_;
  std::unique_ptr<semantic::ObjectMap> objects_;
  std::optional<sensors::Panorama> camera_;
  raycast::ScanInserter inserter_;
  // Since takeTouchedBlocks: sorted and unique up to touched_unique_, then appended. A client
  // that streams without asking for commands never takes them, so appending compacts once
  // the tail outgrows the unique part: memory stays within about twice the map's blocks.
  std::vector<uint64_t> touched_;
  size_t touched_unique_ = 0;
  size_t scans_ = 0, points_ = 0, frames_ = 0;
  sensors::FusionStats fusion_;
};

/// Adds b's counts to a's.
void addFusionStats(sensors::FusionStats* a, const sensors::FusionStats& b);

}  // namespace pose::mapping
