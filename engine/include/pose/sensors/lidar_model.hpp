#pragma once
/// Spinning multi-beam LiDAR (Ouster OS-1 style): `channels` beams evenly spread over the
/// vertical field of view, `columns` azimuth steps over 360° around the sensor z axis.
/// Default 64 × 1024 with ±22.5° elevation, as in POSE Table "Summary of Key Parameters".
#include <cstdint>
#include <vector>

#include "pose/core/types.hpp"
#include "pose/raycast/mesh_scene.hpp"

namespace pose::sensors {

struct LidarOptions {
  int channels = 64;
  int columns = 1024;
  double elevation_min_rad = -22.5 * kDegToRad;
  double elevation_max_rad = 22.5 * kDegToRad;
  double min_range_m = 0.3;   ///< returns closer than this are dropped (sensor housing)
  double max_range_m = 50.0;  ///< no return beyond this
  double range_noise_std_m = 0.0;  ///< Gaussian range noise σ; 0 = exact ranges

  /// Throws InvalidArgument naming the first bad field (what LidarModel's constructor checks).
  void validate() const;
  static constexpr int kMaxChannels = 4096;
  static constexpr int kMaxColumns = 65536;
};

/// One scan in the world frame. Index i of every vector refers to the same return.
struct LidarScan {
  Vector3d origin_W = Vector3d::Zero();  ///< sensor origin when the scan was taken
  std::vector<Vector3f> points_W;        ///< returns (metres, world frame)
  std::vector<uint32_t> ray_indices;     ///< channel * columns + column of each return
  std::vector<uint32_t> instance_ids;    ///< ground-truth instance hit by each return
  size_t num_rays = 0;                   ///< rays cast (returns + no-returns)
};

/// Thread-safe after construction.
class LidarModel {
 public:
  /// Throws InvalidArgument naming the bad field.
  explicit LidarModel(const LidarOptions& options = {});

  const LidarOptions& options() const { return options_; }
  size_t numRays() const { return directions_S_.size(); }
  /// Unit beam directions in the sensor frame, index channel * columns + column.
  const std::vector<Vector3f>& directionsSensor() const { return directions_S_; }
  /// Beam directions rotated into the world frame by T_W_S's rotation.
  std::vector<Vector3f> directionsWorld(const Isometry3d& T_W_S) const;

  /// Casts every beam from sensor pose T_W_S (sensor-to-world). Noise, when enabled, is a
  /// pure function of (seed, scan_index, ray index), so scans are reproducible and
  /// independent of thread count.
  LidarScan simulate(const raycast::MeshScene& scene, const Isometry3d& T_W_S, uint64_t seed = 0,
                     uint64_t scan_index = 0) const;

 private:
  LidarOptions options_;
  std::vector<Vector3f> directions_S_;
};

}  // namespace pose::sensors
