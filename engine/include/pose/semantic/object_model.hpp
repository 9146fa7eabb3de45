#pragma once
/// Object-centric voxel model (POSE Sec. IV-A, after SEDEM): the surface voxels of one
/// object observed so far (at map resolution), a dense point cloud (voxel-grid filtered
/// with PCL), centroid c_o, axis-aligned box s_o, an oriented box (CGAL), and per-sector
/// statistics over the N_s sectors around the centroid with the best key frame of each —
/// the images the VLM session tints and sends later.
#include <cstdint>
#include <optional>
#include <vector>

#include <opencv2/core.hpp>
#include <tsl/robin_set.h>

#include "pose/core/types.hpp"
#include "pose/map/voxel_key.hpp"
#include "pose/sensors/fusion.hpp"

namespace pose::semantic {

/// The best view of an object from one sector: the largest mask seen from there.
struct KeyFrame {
  cv::Mat crop;      ///< RGB crop of the mask's bounding box (BGR)
  cv::Rect roi;      ///< where the crop lies in the frame
  cv::Mat mask;      ///< CV_8UC1 over the crop: 255 on the object's mask (may be empty)
  Isometry3d T_W_C = Isometry3d::Identity();
  double t_s = 0.0;
  int mask_pixels = 0;
  bool valid() const { return mask_pixels > 0; }
};

struct SectorStats {
  bool seen = false;
  size_t observations = 0;  ///< detections integrated from this sector
  size_t points = 0;        ///< LiDAR points they brought
  size_t new_voxels = 0;    ///< voxels first observed from this sector
  KeyFrame key_frame;
};

struct OrientedBox {
  Vector3d center = Vector3d::Zero();
  Matrix3d axes = Matrix3d::Identity();  ///< columns: unit axes
  Vector3d size = Vector3d::Zero();      ///< full extents along the axes
};

using map::packVoxelKey;
using map::unpackVoxelKey;

class ObjectModel {
 public:
  ObjectModel(uint32_t id, uint16_t class_id, double resolution_m, int num_sectors);

  /// Adds one detection seen from camera pose T_W_C at t_s; `rgb` (may be empty) gives the
  /// key-frame crop. Returns the voxel keys it added (first observations).
  std::vector<map::VoxelKey> integrate(const sensors::Detection& d, const cv::Mat& rgb, const Isometry3d& T_W_C,
                                       double t_s);
  /// Takes over everything `other` observed (two models found to be one object).
  void absorb(const ObjectModel& other);

  uint32_t id() const { return id_; }
  uint16_t classId() const { return class_id_; }
  double resolution() const { return resolution_; }
  size_t voxelCount() const { return voxels_.size(); }
  bool hasVoxel(const map::VoxelKey& key) const { return voxels_.count(packVoxelKey(key)) > 0; }
  /// Observed surface voxels, sorted.
  std::vector<map::VoxelKey> voxels() const;
  /// c_o: mean of the observed voxel centres.
  Vector3d centroid() const;
  /// s_o: axis-aligned box of the observed voxels (voxel extents included).
  AlignedBox3d box() const { return box_; }
  /// Minimal oriented box of the voxel centres (CGAL optimal_bounding_box), inflated by
  /// half a voxel.
  OrientedBox orientedBox() const;
  /// Dense cloud: every point integrated, voxel-grid filtered at resolution / 4.
  const std::vector<Vector3f>& cloud() const { return cloud_; }
  const std::vector<SectorStats>& sectors() const { return sectors_; }
  /// Sector (0 .. N_s-1) of a viewpoint around the current centroid, counter-clockwise
  /// from +x.
  int sectorOf(const Vector3d& viewpoint_W) const;
  size_t observations() const { return observations_; }

 private:
  friend class ObjectSnapshotCodec;  // object_snapshot.cpp: writes and restores every field
  void compactCloud();

  uint32_t id_;
  uint16_t class_id_;
  double resolution_;
  tsl::robin_set<uint64_t, map::PackedBlockHash> voxels_;  // packed keys need a mixing hash
  Vector3d centre_sum_ = Vector3d::Zero();
  AlignedBox3d box_;
  std::vector<Vector3f> cloud_;
  size_t cloud_compacted_size_ = 0;
  std::vector<SectorStats> sectors_;
  size_t observations_ = 0;
};

}  // namespace pose::semantic
