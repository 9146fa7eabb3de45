#pragma once
/// Amanatides–Woo 3D DDA over voxel keys ("A Fast Voxel Traversal Algorithm", 1987).
///
/// Visits every voxel the segment start→end passes through, from the voxel of `start` to the
/// voxel of `end` inclusive, each step moving to a face neighbour. An axis whose end
/// coordinate has been reached is never stepped again, so the walk always ends exactly on
/// the end voxel after |end − start|₁ steps, whatever the floating-point rounding.
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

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

  /// True once the end voxel has been returned (step() would return false).
  bool done() const { return steps_left_ < 0; }
  /// The voxel the next step() returns (meaningless once done()).
  map::VoxelKey peek() const { return map::VoxelKey(x_.current, y_.current, z_.current); }
  /// Advances past every voxel of the walk that lies in the block of peek(), leaving the
  /// walker exactly (bit for bit) as that many step() calls would; returns how many voxels
  /// it crossed. A straight walk visits a block in one run, so the next peek() lies in a
  /// block it never returns to. The cost is a few additions per axis instead of a step per
  /// voxel: the second level of the two-level walk (see block_walk.hpp).
  int skipBlock();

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

// NOTE: why skipBlock() is exact. Axis a steps at the parameters v_a[0] = t_max,
// v_a[k+1] = v_a[k] + t_delta (the same double additions step() makes; +inf once the axis
// reaches its end), and step() always takes the smallest pending (v, later axis first on
// ties) — so the walk is the merge of three sorted sequences. The block is left by the
// first "exit event" (the step of an axis across the block face) in that order; every
// other axis has by then made exactly the steps whose parameter sorts before it. skipBlock
// computes those counts with the same additions and sets the state they lead to.
inline int RayWalker::skipBlock() {
  if (steps_left_ < 0) return 0;
  // Per axis by value (no pointers into the walker: its state stays in registers).
  struct Plan {
    int remaining, to_face;
    bool can_exit;
    double exit_t;
  };
  auto plan = [](const Axis& ax) {
    Plan p;
    p.remaining = std::abs(ax.end - ax.current);
    p.to_face = ax.step > 0   ? (ax.current | (map::kBlockSize - 1)) - ax.current + 1
                : ax.step < 0 ? ax.current - (ax.current & ~(map::kBlockSize - 1)) + 1
                              : 0;
    p.can_exit = ax.step != 0 && p.remaining >= p.to_face;
    double t = ax.t_max;
    for (int k = 1; k < p.to_face; ++k) t += ax.t_delta;
    p.exit_t = t;
    return p;
  };
  const Plan px = plan(x_), py = plan(y_), pz = plan(z_);
  // 1/d overflowed (subnormal d): an axis with steps left but an infinite t.
  const bool degenerate = (px.remaining > 0 && !(x_.t_max < kInf)) || (py.remaining > 0 && !(y_.t_max < kInf)) ||
                          (pz.remaining > 0 && !(z_.t_max < kInf));
  // The exit: the lexicographic minimum of (t, later axis first), as step() chooses.
  int exit_axis = -1;
  double t_exit = kInf;
  if (px.can_exit) exit_axis = 0, t_exit = px.exit_t;
  if (py.can_exit && (exit_axis < 0 || py.exit_t <= t_exit)) exit_axis = 1, t_exit = py.exit_t;
  if (pz.can_exit && (exit_axis < 0 || pz.exit_t <= t_exit)) exit_axis = 2, t_exit = pz.exit_t;
  if (!degenerate && exit_axis < 0) {  // the walk ends inside this block
    const int crossed = steps_left_ + 1;
    steps_left_ = -1;
    return crossed;
  }
  if (degenerate || !(t_exit < kInf)) {  // degenerate ray (infinite t): step through it one by one
    const map::BlockIndex b = map::blockOf(peek());
    int crossed = 0;
    map::VoxelKey k;
    while (!done() && map::blockOf(peek()) == b) {
      step(&k);
      ++crossed;
    }
    return crossed;
  }
  // Each axis makes the steps whose parameter sorts before the exit event.
  auto advance = [&](Axis ax, const Plan& p, int a) {
    int count = 0;
    double t = ax.t_max;  // v_a[count]
    if (a == exit_axis) {
      count = p.to_face;
      t = count == p.remaining ? kInf : t_exit + ax.t_delta;
    } else {
      const int limit = std::min(p.to_face, p.remaining);
      while (count < limit && (t < t_exit || (t == t_exit && a > exit_axis))) {
        ++count;
        t = count == p.remaining ? kInf : t + ax.t_delta;
      }
    }
    ax.current += count * ax.step;
    ax.t_max = t;
    return std::pair<Axis, int>(ax, count);
  };
  const auto [x, cx] = advance(x_, px, 0);
  const auto [y, cy] = advance(y_, py, 1);
  const auto [z, cz] = advance(z_, pz, 2);
  x_ = x;
  y_ = y;
  z_ = z;
  const int crossed = cx + cy + cz;
  t_entry_ = t_exit;
  steps_left_ -= crossed;
  return crossed;
}

}  // namespace pose::raycast
