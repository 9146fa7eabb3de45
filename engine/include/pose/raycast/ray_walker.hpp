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
  /// An empty walk (no voxels); assign a real one before use.
  RayWalker() { steps_left_ = -1; }
  RayWalker(const Vector3d& start_W, const Vector3d& end_W, double inv_resolution)
      : x_(Axis::between(start_W.x() * inv_resolution, end_W.x() * inv_resolution)),
        y_(Axis::between(start_W.y() * inv_resolution, end_W.y() * inv_resolution)),
        z_(Axis::between(start_W.z() * inv_resolution, end_W.z() * inv_resolution)) {
    steps_left_ = std::abs(x_.end - x_.current) + std::abs(y_.end - y_.current) +
                  std::abs(z_.end - z_.current);
    num_voxels_ = steps_left_ + 1;
  }

  /// Writes the current voxel and advances; false once the end voxel has been returned.
  POSE_ALWAYS_INLINE bool step(map::VoxelKey* voxel) {
    if (steps_left_ < 0) return false;
    *voxel = map::VoxelKey(x_.current, y_.current, z_.current);
    t_entry_returned_ = t_entry_;
    if (steps_left_-- == 0) return true;
    // Branch-free: the axis sequence of a ray is data dependent, so branches here would
    // mispredict about every other step. On ties the later axis moves first.
    const bool xy = x_.t_max < y_.t_max, xz = x_.t_max < z_.t_max, yz = y_.t_max < z_.t_max;
    const bool on_x = xy && xz;
    const bool on_y = !xy && yz;
    const bool on_z = !on_x && !on_y;
    t_entry_ = on_x ? x_.t_max : (on_y ? y_.t_max : z_.t_max);
    x_.advanceIf(on_x);
    y_.advanceIf(on_y);
    z_.advanceIf(on_z);
    return true;
  }

  /// Total voxels the walk visits, both end voxels included.
  int numVoxels() const { return num_voxels_; }
  /// Segment parameter in [0, 1] at which the last returned voxel is entered (0 for the first).
  double entryParameter() const { return t_entry_returned_; }
  map::VoxelKey endKey() const { return map::VoxelKey(x_.end, y_.end, z_.end); }

 private:
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  /// Per-axis state in scalars (not an indexed array) so that the loop keeps it in
  /// registers instead of a store-to-load chain through memory.
  struct Axis {
    int current = 0, end = 0, step = 0;
    double t_max = kInf, t_delta = kInf;
    /// Axis state for a walk from p0 to p1 (voxel units). Built by value, never through a
    /// pointer, so the compiler can keep the walker in registers.
    static Axis between(double p0, double p1) {
      Axis a;
      const double d = p1 - p0;
      const double cell = std::floor(p0);
      a.current = static_cast<int>(cell);
      a.end = static_cast<int>(std::floor(p1));
      if (d > 0.0) {
        a.step = 1;
        a.t_delta = 1.0 / d;
        a.t_max = (cell + 1.0 - p0) * a.t_delta;
      } else if (d < 0.0) {
        a.step = -1;
        a.t_delta = -1.0 / d;
        a.t_max = (p0 - cell) * a.t_delta;
      }
      if (a.current == a.end) a.t_max = kInf;
      return a;
    }
    void advanceIf(bool moved) {
      const int next = current + step;
      const double t_next = next == end ? kInf : t_max + t_delta;
      current = moved ? next : current;
      t_max = moved ? t_next : t_max;
    }
  };
  Axis x_, y_, z_;
  double t_entry_ = 0.0, t_entry_returned_ = 0.0;
  int steps_left_ = 0, num_voxels_ = 0;
};

}  // namespace pose::raycast
