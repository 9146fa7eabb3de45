#pragma once
/// Amanatides–Woo 3D DDA over voxel keys ("A Fast Voxel Traversal Algorithm", 1987).
///
/// Visits every voxel the segment start→end passes through, from the voxel of `start` to the
/// voxel of `end` inclusive, each step moving to a face neighbour. An axis whose end
/// coordinate has been reached is never stepped again, so the walk always ends exactly on
/// the end voxel after |end − start|₁ steps, whatever the floating-point rounding.
#include <cmath>
#include <limits>

#include "pose/map/voxel_key.hpp"

namespace pose::raycast {

class RayWalker {
 public:
  /// start_W, end_W in metres; inv_resolution = 1 / voxel size. Both points must have keys
  /// in range (see OccupancyMap::tryKeyOf); the walker does not check.
  RayWalker(const Vector3d& start_W, const Vector3d& end_W, double inv_resolution) {
    const Vector3d p0 = start_W * inv_resolution;
    const Vector3d p1 = end_W * inv_resolution;
    const Vector3d d = p1 - p0;
    steps_left_ = 0;
    for (int i = 0; i < 3; ++i) {
      current_[i] = static_cast<int>(std::floor(p0[i]));
      end_[i] = static_cast<int>(std::floor(p1[i]));
      steps_left_ += std::abs(end_[i] - current_[i]);
      if (d[i] > 0.0) {
        step_[i] = 1;
        t_delta_[i] = 1.0 / d[i];
        t_max_[i] = (std::floor(p0[i]) + 1.0 - p0[i]) * t_delta_[i];
      } else if (d[i] < 0.0) {
        step_[i] = -1;
        t_delta_[i] = -1.0 / d[i];
        t_max_[i] = (p0[i] - std::floor(p0[i])) * t_delta_[i];
      } else {
        step_[i] = 0;
        t_delta_[i] = kInf;
        t_max_[i] = kInf;
      }
      if (current_[i] == end_[i]) t_max_[i] = kInf;
    }
    num_voxels_ = steps_left_ + 1;
  }

  /// Writes the current voxel and advances; false once the end voxel has been returned.
  bool step(map::VoxelKey* voxel) {
    if (steps_left_ < 0) return false;
    *voxel = current_;
    t_entry_returned_ = t_entry_;
    if (steps_left_-- == 0) return true;
    const int axis = t_max_[0] < t_max_[1] ? (t_max_[0] < t_max_[2] ? 0 : 2)
                                           : (t_max_[1] < t_max_[2] ? 1 : 2);
    t_entry_ = t_max_[axis];
    current_[axis] += step_[axis];
    t_max_[axis] = current_[axis] == end_[axis] ? kInf : t_max_[axis] + t_delta_[axis];
    return true;
  }

  /// Total voxels the walk visits, both end voxels included.
  int numVoxels() const { return num_voxels_; }
  /// Segment parameter in [0, 1] at which the last returned voxel is entered (0 for the first).
  double entryParameter() const { return t_entry_returned_; }
  const map::VoxelKey& endKey() const { return end_; }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  map::VoxelKey current_, end_;
  Eigen::Vector3i step_;
  Vector3d t_max_, t_delta_;
  double t_entry_ = 0.0, t_entry_returned_ = 0.0;
  int steps_left_ = 0, num_voxels_ = 0;
};

}  // namespace pose::raycast
