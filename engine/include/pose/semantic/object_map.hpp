#pragma once
/// The objects found so far and the association of new detections to them (POSE Sec.
/// IV-A). A detection joins an object of its class when enough of its voxels touch the
/// object's voxels (face neighbours count), else when its centre, pushed away from the
/// camera by half its width (the unseen depth), lies within the object's box inflated by
/// δ_b (nearest centroid wins) — how one object seen from opposite sides, with no surface
/// in common, becomes one. Within one frame each object takes at most one
/// detection: two masks are two objects, even when they touch. A detection whose voxels
/// overlap several models of its class strongly (merge_overlap) merges them (the older id
/// stays). Ids are never reused.
#include <cstdint>
#include <memory>
#include <vector>

#include "pose/semantic/object_model.hpp"

namespace pose::semantic {

struct ObjectMapOptions {
  double resolution_m = 0.1;
  int num_sectors = 8;             ///< N_s
  double box_inflation_m = 0.5;    ///< δ_b
  double min_voxel_overlap = 0.2;  ///< fraction of a detection's voxels touching the object
  double merge_overlap = 0.5;      ///< a detection overlapping two models this much merges them
};

struct AssociationStats {
  size_t detections = 0, matched_by_voxels = 0, matched_by_box = 0, new_objects = 0, merges = 0;
};

class ObjectMap {
 public:
  explicit ObjectMap(const ObjectMapOptions& options = {});

  /// Associates and integrates the detections of one frame (camera pose T_W_C at t_s,
  /// `rgb` for key frames). Returns the object id each detection went to; appends to
  /// *added_voxels, per detection, the voxels its object observed for the first time.
  /// Newly observed voxels of one object (integrate's report).
  struct AddedVoxels {
    uint32_t object_id;
    uint16_t class_id;
    std::vector<map::VoxelKey> voxels;
  };
  std::vector<uint32_t> integrate(const std::vector<sensors::Detection>& detections, const cv::Mat& rgb,
                                  const Isometry3d& T_W_C, double t_s,
                                  std::vector<AddedVoxels>* added_voxels = nullptr);

  const std::vector<std::unique_ptr<ObjectModel>>& objects() const { return objects_; }
  const ObjectModel* find(uint32_t id) const;
  const AssociationStats& stats() const { return stats_; }
  const ObjectMapOptions& options() const { return options_; }

 private:
  friend class ObjectSnapshotCodec;
  double voxelOverlap(const sensors::Detection& d, const ObjectModel& o) const;

  ObjectMapOptions options_;
  std::vector<std::unique_ptr<ObjectModel>> objects_;
  uint32_t next_id_ = 1;
  AssociationStats stats_;
};

}  // namespace pose::semantic
