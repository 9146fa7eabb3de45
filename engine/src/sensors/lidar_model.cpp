#include "pose/sensors/lidar_model.hpp"

#include <cmath>

#include "pose/core/error.hpp"
#include "pose/core/random.hpp"

namespace pose::sensors {

void LidarOptions::validate() const {
  requireArgument(channels >= 1 && channels <= kMaxChannels, "LidarOptions", "channels", channels,
                  "must lie in [1, 4096]");
  requireArgument(columns >= 1 && columns <= kMaxColumns, "LidarOptions", "columns", columns,
                  "must lie in [1, 65536]");
  requireArgument(std::isfinite(elevation_min_rad) && elevation_min_rad >= -kPi / 2,
                  "LidarOptions", "elevation_min_rad", elevation_min_rad, "must be >= -pi/2");
  requireArgument(std::isfinite(elevation_max_rad) && elevation_max_rad <= kPi / 2,
                  "LidarOptions", "elevation_max_rad", elevation_max_rad, "must be <= pi/2");
  requireArgument(elevation_min_rad <= elevation_max_rad, "LidarOptions",
                  "elevation_min_rad", elevation_min_rad, "must be <= elevation_max_rad");
  requireArgument(min_range_m >= 0.0, "LidarOptions", "min_range_m", min_range_m,
                  "must be >= 0");
  requireArgument(std::isfinite(max_range_m) && max_range_m > min_range_m, "LidarOptions",
                  "max_range_m", max_range_m, "must be finite and > min_range_m");
  requireArgument(std::isfinite(range_noise_std_m) && range_noise_std_m >= 0.0,
                  "LidarOptions", "range_noise_std_m", range_noise_std_m, "must be >= 0");
}

LidarModel::LidarModel(const LidarOptions& o) : options_(o) {
  o.validate();

  directions_S_.reserve(static_cast<size_t>(o.channels) * o.columns);
  for (int c = 0; c < o.channels; ++c) {
    const double elevation =
        o.channels == 1 ? 0.5 * (o.elevation_min_rad + o.elevation_max_rad)
                        : o.elevation_min_rad +
                              (o.elevation_max_rad - o.elevation_min_rad) * c / (o.channels - 1);
    for (int k = 0; k < o.columns; ++k) {
      const double azimuth = 2.0 * kPi * k / o.columns;
      directions_S_.emplace_back(static_cast<float>(std::cos(elevation) * std::cos(azimuth)),
                                 static_cast<float>(std::cos(elevation) * std::sin(azimuth)),
                                 static_cast<float>(std::sin(elevation)));
    }
  }
}

std::vector<Vector3f> LidarModel::directionsWorld(const Isometry3d& T_W_S) const {
  const Eigen::Matrix3f R = T_W_S.linear().cast<float>();
  std::vector<Vector3f> out(directions_S_.size());
  for (size_t i = 0; i < out.size(); ++i) out[i] = R * directions_S_[i];
  return out;
}

LidarScan LidarModel::simulate(const raycast::MeshScene& scene, const Isometry3d& T_W_S,
                               uint64_t seed, uint64_t scan_index) const {
  if (!T_W_S.matrix().allFinite()) throw InvalidArgument("LidarModel::simulate: pose is not finite");
  const std::vector<Vector3f> dirs_W = directionsWorld(T_W_S);
  const Vector3f origin = T_W_S.translation().cast<float>();
  std::vector<raycast::MeshHit> hits(dirs_W.size());
  scene.castRays(origin, dirs_W, static_cast<float>(options_.max_range_m), hits);

  LidarScan scan;
  scan.origin_W = T_W_S.translation();
  scan.num_rays = dirs_W.size();
  scan.points_W.reserve(hits.size());
  scan.ray_indices.reserve(hits.size());
  scan.instance_ids.reserve(hits.size());
  for (size_t i = 0; i < hits.size(); ++i) {
    const raycast::MeshHit& h = hits[i];
    if (!h.hit()) continue;
    double range = h.distance_m;
    if (options_.range_noise_std_m > 0.0) {
      range += options_.range_noise_std_m * gaussianFromCounter(seed, scan_index, i);
    }
    if (range < options_.min_range_m || range > options_.max_range_m) continue;
    scan.points_W.push_back(origin + dirs_W[i] * static_cast<float>(range));
    scan.ray_indices.push_back(static_cast<uint32_t>(i));
    scan.instance_ids.push_back(h.instance_id);
  }
  return scan;
}

}  // namespace pose::sensors
