#include "pose/sim/observability.hpp"

#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include <tsl/robin_map.h>
#include <tsl/robin_set.h>

#include "pose/core/error.hpp"
#include "pose/map/occupancy_map.hpp"
#include "pose/semantic/object_model.hpp"
#include "pose/sim/ground_truth.hpp"

namespace pose::sim {
namespace {

struct PairHash {
  size_t operator()(const std::pair<uint64_t, uint32_t>& p) const noexcept {
    return map::PackedBlockHash{}(p.first * 0x9E3779B97F4A7C15ULL + p.second);
  }
};

}  // namespace

std::vector<Eigen::Vector2d> reachablePositions(const SimWorld& world, const SpotParams& spot, double spacing) {
  requireArgument(spacing > 0, "reachablePositions", "spacing_m", spacing, "must be > 0");
  const SceneSpec& s = world.spec;
  const int nx = std::max(1, static_cast<int>(s.size_m.x() / spacing));
  const int ny = std::max(1, static_cast<int>(s.size_m.y() / spacing));
  const double ox = (s.size_m.x() - (nx - 1) * spacing) / 2, oy = (s.size_m.y() - (ny - 1) * spacing) / 2;
  auto centre = [&](int i, int j) { return Eigen::Vector2d(ox + i * spacing, oy + j * spacing); };
  auto free_at = [&](const Eigen::Vector2d& p) {
    for (const double yaw : {0.0, kPi / 4, kPi / 2, 3 * kPi / 4}) {
      if (!footprintCollides(world.scene, spot, p.x(), p.y(), yaw)) return true;
    }
    return false;
  };
  const size_t cells = static_cast<size_t>(nx) * static_cast<size_t>(ny);
  std::vector<int8_t> state(cells, -1);  // -1 unknown, 0 blocked, 1 free
  auto index = [&](int i, int j) { return static_cast<size_t>(j) * static_cast<size_t>(nx) + static_cast<size_t>(i); };
  auto free_cell = [&](int i, int j) {
    int8_t& st = state[index(i, j)];
    if (st < 0) st = free_at(centre(i, j)) ? 1 : 0;
    return st == 1;
  };
  // From the free cell nearest to the first start, breadth first.
  const Eigen::Vector2d start(s.starts.front().x_m, s.starts.front().y_m);
  std::vector<std::pair<double, size_t>> by_distance;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) by_distance.emplace_back((centre(i, j) - start).norm(), index(i, j));
  std::sort(by_distance.begin(), by_distance.end());
  int si = -1, sj = -1;
  for (const auto& [d, k] : by_distance) {
    const int i = static_cast<int>(k % static_cast<size_t>(nx)), j = static_cast<int>(k / static_cast<size_t>(nx));
    if (free_cell(i, j)) {
      si = i;
      sj = j;
      break;
    }
  }
  std::vector<Eigen::Vector2d> out;
  if (si < 0) return out;
  std::vector<uint8_t> seen(cells, 0);
  std::vector<std::pair<int, int>> queue = {{si, sj}};
  seen[index(si, sj)] = 1;
  for (size_t head = 0; head < queue.size(); ++head) {
    const auto [i, j] = queue[head];
    out.push_back(centre(i, j));
    const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int a = i + di[k], b = j + dj[k];
      if (a < 0 || b < 0 || a >= nx || b >= ny || seen[index(a, b)]) continue;
      if (!free_cell(a, b) || !free_at((centre(i, j) + centre(a, b)) / 2)) continue;
      seen[index(a, b)] = 1;
      queue.emplace_back(a, b);
    }
  }
  return out;
}

namespace {

/// Per voxel (packed key) the aim points that lie in it, thinned evenly to
/// `max_per_voxel` per (voxel, class): a voxel is reached or not, however many aims it has.
using AimsByVoxel = tsl::robin_map<uint64_t, std::vector<uint32_t>, map::PackedBlockHash>;
AimsByVoxel aimsByVoxel(const map::OccupancyMap& keys, const std::vector<SurfaceSample>& samples, int max_per_voxel) {
  AimsByVoxel by_key;
  for (uint32_t i = 0; i < samples.size(); ++i) by_key[semantic::packVoxelKey(keys.keyOf(samples[i].p_W))].push_back(i);
  for (auto it = by_key.begin(); it != by_key.end(); ++it) {
    std::vector<uint32_t>& v = it.value();
    std::stable_sort(v.begin(), v.end(), [&](uint32_t a, uint32_t b) { return samples[a].class_id < samples[b].class_id; });
    std::vector<uint32_t> kept;
    for (size_t lo = 0; lo < v.size();) {
      size_t hi = lo;
      while (hi < v.size() && samples[v[hi]].class_id == samples[v[lo]].class_id) ++hi;
      const size_t n = hi - lo, m = std::min<size_t>(n, static_cast<size_t>(std::max(1, max_per_voxel)));
      for (size_t k = 0; k < m; ++k) kept.push_back(v[lo + k * n / m]);
      lo = hi;
    }
    v = std::move(kept);
  }
  return by_key;
}

/// Per voxel the classes whose returns can land in it; `class | 0x8000` also without noise.
using HitClasses = tsl::robin_map<uint64_t, std::vector<uint16_t>, map::PackedBlockHash>;

/// Which voxels returns on an object of a target class can land in. Every aim point is tried
/// origin by origin (nearest first) until a ray reaches it; every ray that hits an object of
/// the aim's class on the way marks the voxels within `reach` of its hit point (the noise
/// margin along any ray, plus the aim spacing). Tasks are independent (deterministic union).
HitClasses castToAims(const SimWorld& world, const map::OccupancyMap& keys, const std::vector<Vector3d>& origins,
                      const std::vector<SurfaceSample>& samples, const AimsByVoxel& by_key, double sin_elev_max,
                      const ObservabilityOptions& o) {
  const double reach = o.noise_margin_m + o.aim_spacing_m;
  const int span = static_cast<int>(std::ceil(reach / o.resolution_m));
  struct Hit {
    uint64_t key;
    uint16_t class_id;
    bool exact;  ///< within the aim spacing of the hit point (what a noise-free LiDAR reaches)
  };
  std::vector<uint64_t> aim_keys;
  for (auto it = by_key.begin(); it != by_key.end(); ++it) aim_keys.push_back(it->first);
  std::sort(aim_keys.begin(), aim_keys.end());
  std::vector<std::vector<Hit>> hits(aim_keys.size());
  const double range2 = o.range_m * o.range_m;
  tbb::parallel_for(size_t{0}, aim_keys.size(), [&](size_t ki) {
    const std::vector<uint32_t>& aims = by_key.find(aim_keys[ki])->second;
    // The origins in range of this voxel, nearest first (shared by its aims).
    const Vector3d centre = keys.centerOf(map::unpackVoxelKey(aim_keys[ki]));
    const double reach2 = (o.range_m + o.resolution_m) * (o.range_m + o.resolution_m);
    std::vector<std::pair<double, uint32_t>> order;
    for (uint32_t k = 0; k < origins.size(); ++k) {
      const double d2 = (origins[k] - centre).squaredNorm();
      if (d2 <= reach2) order.emplace_back(d2, k);
    }
    std::sort(order.begin(), order.end());
    // (voxel, class | exact bit) pairs this task marked.
    tsl::robin_set<std::pair<uint64_t, uint32_t>, PairHash> marked;
    for (uint32_t ai : aims) {
      const SurfaceSample& s = samples[ai];
      for (const auto& [unused, k] : order) {
        const Vector3d d = s.p_W - origins[k];
        const double dist2 = d.squaredNorm();
        if (dist2 > range2 || dist2 < 1e-12) continue;
        if (d.dot(s.n_W) >= 0.0) continue;                          // the face looks away
        if (d.z() * d.z() > sin_elev_max * sin_elev_max * dist2) continue;  // beyond every tilted band
        const double dist = std::sqrt(dist2);
        const Vector3d dir = d / dist;
        const raycast::MeshHit hit = world.scene.castRay(origins[k].cast<float>(), dir.cast<float>(),
                                                         static_cast<float>(std::min(dist + 0.05, o.range_m)));
        if (!hit.hit() || hit.semantic_class != s.class_id) continue;
        const Vector3d h = origins[k] + dir * static_cast<double>(hit.distance_m);
        const map::VoxelKey hk = keys.keyOf(h);
        for (int dz = -span; dz <= span; ++dz)
          for (int dy = -span; dy <= span; ++dy)
            for (int dx = -span; dx <= span; ++dx) {
              const map::VoxelKey k2 = hk + map::VoxelKey(dx, dy, dz);
              const Vector3d lo = k2.cast<double>() * o.resolution_m;
              const Vector3d nearest = h.cwiseMax(lo).cwiseMin(lo + Vector3d::Constant(o.resolution_m));
              const double gap = (nearest - h).norm();
              if (gap > reach) continue;
              const uint64_t pk = semantic::packVoxelKey(k2);
              marked.insert({pk, hit.semantic_class});
              if (gap <= o.aim_spacing_m) marked.insert({pk, hit.semantic_class | 0x10000u});
            }
        if ((h - s.p_W).norm() <= o.aim_spacing_m) break;  // the aim itself is in sight: next aim
      }
    }
    for (const auto& [pk, cls] : marked) {
      hits[ki].push_back({pk, static_cast<uint16_t>(cls & 0xFFFFu), (cls & 0x10000u) != 0});
    }
  });
  HitClasses hit_classes;
  for (const auto& list : hits)
    for (const Hit& h : list) {
      hit_classes[h.key].push_back(h.class_id);
      if (h.exact) hit_classes[h.key].push_back(static_cast<uint16_t>(h.class_id | 0x8000u));
    }
  return hit_classes;
}

}  // namespace

double markObservable(const SimWorld& world, const SpotParams& spot, const std::vector<Eigen::Vector2d>& positions,
                    const std::vector<SurfaceSample>& samples, const ObservabilityOptions& o,
                    std::vector<TargetTruth>* targets) {
  requireArgument(o.range_m > 0, "ObservabilityOptions", "range_m", o.range_m, "must be > 0");
  const map::OccupancyMap keys(map::OccupancyMapOptions{.resolution_m = o.resolution_m});
  const AimsByVoxel by_key = aimsByVoxel(keys, samples, o.max_samples_per_voxel);
  const double lidar_z = spot.body_height_m + spot.lidar_offset_B.z();
  const double tilt = std::acos(std::cos(spot.pitch_max_rad) * std::cos(spot.roll_max_rad));
  const double sin_elev_max = std::sin(std::min(kPi / 2, o.lidar_half_fov_rad + tilt));
  std::vector<Vector3d> origins;
  for (const Eigen::Vector2d& p : positions) origins.emplace_back(p.x(), p.y(), lidar_z);
  const HitClasses hit_classes = castToAims(world, keys, origins, samples, by_key, sin_elev_max, o);
  auto hitBy = [&](const map::VoxelKey& k, uint16_t cls) {
    const auto it = hit_classes.find(semantic::packVoxelKey(k));
    return it != hit_classes.end() && std::find(it->second.begin(), it->second.end(), cls) != it->second.end();
  };
  // A target voxel is observable when a return of its class can land in it or in a neighbour
  // along one of its face normals (a face on a voxel boundary lands on either side).
  size_t total = 0, exact_total = 0;
  for (TargetTruth& t : *targets) {
    t.observable.assign(t.voxels.size(), 0);
    for (size_t vi = 0; vi < t.voxels.size(); ++vi) {
      const SurfaceVoxel& sv = t.voxels[vi];
      std::vector<map::VoxelKey> confirm = {sv.key};
      for (int axis = 0; axis < 3; ++axis) {
        if (!(sv.normal_axes & (1u << axis))) continue;
        for (int sgn : {-1, 1}) {
          map::VoxelKey k = sv.key;
          k[axis] += sgn;
          confirm.push_back(k);
        }
      }
      bool seen = false, seen_exact = false;
      for (const map::VoxelKey& k : confirm) {
        seen = seen || hitBy(k, t.class_id);
        seen_exact = seen_exact || hitBy(k, static_cast<uint16_t>(t.class_id | 0x8000u));
      }
      t.observable[vi] = seen ? 1 : 0;
      exact_total += seen_exact;
    }
    t.observable_voxels = static_cast<size_t>(std::count(t.observable.begin(), t.observable.end(), 1));
    total += t.voxels.size();
  }
  return total == 0 ? 0.0 : static_cast<double>(exact_total) / static_cast<double>(total);
}

}  // namespace pose::sim
