#include "pose/sim/ground_truth.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <map>

#include <tsl/robin_set.h>

#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"
#include "pose/raycast/scan_inserter.hpp"
#include "pose/semantic/object_model.hpp"
#include "pose/sim/observability.hpp"
#include "pose/sim/scene_solids.hpp"

namespace pose::sim {
namespace {

/// S_o* of object `o` (see ground_truth.hpp); appends its exterior samples to `samples`.
TargetTruth surfaceTruth(const ObjectSpec& o, uint16_t class_id, const std::vector<SurfaceTriangle>& surface,
                         const SceneSolids& solids, const map::OccupancyMap& keys, GroundTruthStats* stats,
                         std::vector<SurfaceSample>* samples) {
  const double res = keys.resolution();
  std::map<std::tuple<int, int, int>, uint8_t> voxels;
  tsl::robin_set<uint64_t, map::PackedBlockHash> aims;
  const double spacing = res / 3.0;
  for (const SurfaceTriangle& t : surface) {
    const Vector3d &a = t.a_W, &bb = t.b_W, &c = t.c_W;
    Vector3d n = (bb - a).cross(c - a);
    if (n.norm() < 1e-12) continue;
    n.normalize();
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    const double longest = std::max({(bb - a).norm(), (c - bb).norm(), (a - c).norm()});
    const int m = std::max(1, static_cast<int>(std::ceil(longest / spacing)));
    for (int i = 0; i <= m; ++i) {
      for (int j = 0; i + j <= m; ++j) {
        const Vector3d p = a + (bb - a) * (static_cast<double>(i) / m) + (c - a) * (static_cast<double>(j) / m);
        for (const double side : {1.0, -1.0}) {
          if (side < 0 && !t.two_sided) break;
          ++stats->samples;
          const Vector3d q = p + side * n * (0.25 * res);
          if (solids.insideSolid(q)) {  // resting on the floor, touching or buried
            ++stats->samples_in_solid;
            continue;
          }
          const Exterior e = solids.exterior(q);
          if (e == Exterior::kEnclosed) {
            ++stats->samples_enclosed;
            continue;
          }
          stats->samples_unresolved += e == Exterior::kUnresolved;
          const map::VoxelKey k = keys.keyOf(p);
          voxels[{k.x(), k.y(), k.z()}] |= static_cast<uint8_t>(1u << axis);
          // Aim points for the oracle: one per third of a voxel and face direction.
          const Eigen::Vector3i sub = (p / spacing).array().floor().cast<int>() + (1 << 19);
          const uint64_t aim = (static_cast<uint64_t>(sub.x() & 0xFFFFF) << 43) |
                               (static_cast<uint64_t>(sub.y() & 0xFFFFF) << 23) |
                               (static_cast<uint64_t>(sub.z() & 0xFFFFF) << 3) |
                               static_cast<uint64_t>(2 * axis + (side * n[axis] > 0 ? 1 : 0));
          if (aims.insert(aim).second) samples->push_back({p, side * n, class_id});
          break;
        }
      }
    }
  }
  TargetTruth truth;
  truth.instance_id = o.instance_id;
  truth.class_id = class_id;
  truth.name = o.name;
  truth.top_height_m = o.topHeight();
  for (const auto& [k, axes] : voxels) {
    truth.voxels.push_back({map::VoxelKey(std::get<0>(k), std::get<1>(k), std::get<2>(k)), axes});
  }
  truth.observable.assign(truth.voxels.size(), 1);
  truth.observable_voxels = truth.voxels.size();
  return truth;
}

/// Collision-free grid poses 4-connected to the start (breadth-first).
std::vector<Eigen::Vector2d> reachableGrid(const SimWorld& world, const SpotParams& spot, double spacing) {
  const SceneSpec& s = world.spec;
  const int nx = std::max(1, static_cast<int>(s.size_m.x() / spacing));
  const int ny = std::max(1, static_cast<int>(s.size_m.y() / spacing));
  const double ox = (s.size_m.x() - (nx - 1) * spacing) / 2, oy = (s.size_m.y() - (ny - 1) * spacing) / 2;
  auto centre = [&](int i, int j) { return Eigen::Vector2d(ox + i * spacing, oy + j * spacing); };
  auto free_at = [&](const Eigen::Vector2d& p) {
    return !footprintCollides(world.scene, spot, p.x(), p.y(), 0.0) &&
           !footprintCollides(world.scene, spot, p.x(), p.y(), kPi / 2);
  };
  std::vector<int8_t> state(static_cast<size_t>(nx) * static_cast<size_t>(ny), -1);  // -1 unknown, 0 blocked, 1 free
  auto free_cell = [&](int i, int j) {
    int8_t& st = state[static_cast<size_t>(j) * static_cast<size_t>(nx) + static_cast<size_t>(i)];
    if (st < 0) st = free_at(centre(i, j)) ? 1 : 0;
    return st == 1;
  };
  // Start from the grid cell nearest to the first start pose that is free.
  const Eigen::Vector2d start(s.starts.front().x_m, s.starts.front().y_m);
  int si = -1, sj = -1;
  double best = 1e300;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      if ((centre(i, j) - start).norm() < best && free_cell(i, j)) {
        best = (centre(i, j) - start).norm();
        si = i;
        sj = j;
      }
  std::vector<Eigen::Vector2d> out;
  if (si < 0) return out;
  std::vector<uint8_t> seen(state.size(), 0);
  std::deque<std::pair<int, int>> queue = {{si, sj}};
  seen[static_cast<size_t>(sj) * static_cast<size_t>(nx) + static_cast<size_t>(si)] = 1;
  while (!queue.empty()) {
    const auto [i, j] = queue.front();
    queue.pop_front();
    out.push_back(centre(i, j));
    const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
    for (int k = 0; k < 4; ++k) {
      const int a = i + di[k], b = j + dj[k];
      if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
      uint8_t& sn = seen[static_cast<size_t>(b) * static_cast<size_t>(nx) + static_cast<size_t>(a)];
      if (sn || !free_cell(a, b) || !free_at((centre(i, j) + centre(a, b)) / 2)) continue;
      sn = 1;
      queue.emplace_back(a, b);
    }
  }
  return out;
}

}  // namespace

size_t GroundTruth::targetVoxels() const {
  size_t n = 0;
  for (const TargetTruth& t : targets) n += t.voxels.size();
  return n;
}
size_t GroundTruth::observableVoxels() const {
  size_t n = 0;
  for (const TargetTruth& t : targets) n += t.observable_voxels;
  return n;
}
double GroundTruth::coMax() const {
  const size_t n = targetVoxels();
  return n == 0 ? 0.0 : static_cast<double>(observableVoxels()) / static_cast<double>(n);
}
double TargetTruth::coMax() const {
  return voxels.empty() ? 0.0 : static_cast<double>(observable_voxels) / static_cast<double>(voxels.size());
}

GroundTruth buildSurfaceTruth(const SimWorld& world, const SpotParams& spot, const GroundTruthOptions& options) {
  requireArgument(options.oracle_spacing_m > 0, "GroundTruthOptions", "oracle_spacing_m", options.oracle_spacing_m,
                  "must be > 0");
  requireArgument(options.range_noise_std_m >= 0 && std::isfinite(options.range_noise_std_m), "GroundTruthOptions",
                  "range_noise_std_m", options.range_noise_std_m, "must be finite and >= 0");
  GroundTruth truth;
  truth.resolution_m = options.resolution_m;
  map::OccupancyMap keys(map::OccupancyMapOptions{.resolution_m = options.resolution_m});
  // S_o*: exterior surface of every target; S_o,res: what the oracle cannot observe.
  auto t0 = std::chrono::steady_clock::now();
  auto lap = [&t0] {
    const auto now = std::chrono::steady_clock::now();
    const double s = std::chrono::duration<double>(now - t0).count();
    t0 = now;
    return s;
  };
  const std::vector<Eigen::Vector2d> positions = reachablePositions(world, spot, options.oracle_spacing_m);
  const double lidar_z = spot.body_height_m + spot.lidar_offset_B.z();
  std::vector<Vector3d> seeds;
  for (const Eigen::Vector2d& p : positions) seeds.emplace_back(p.x(), p.y(), lidar_z);
  for (const PlanarPose& s : world.spec.starts) seeds.emplace_back(s.x_m, s.y_m, lidar_z);  // even if boxed in
  const SceneSolids solids(world, seeds, SceneSolidsOptions{.cell_m = options.flood_cell_m});
  GroundTruthStats& st = truth.stats;
  st.solids_s = lap();
  st.closed_components = solids.closedComponents();
  st.open_components = solids.openComponents();
  st.exterior_cells = solids.exteriorCells();
  st.flood_cell_m = options.flood_cell_m;
  st.oracle_positions = positions.size();
  std::vector<uint16_t> target_classes;
  for (const ObjectSpec& o : world.spec.objects) {
    if (o.target) target_classes.push_back(world.classId(o.semantic_class));
  }
  std::vector<SurfaceSample> samples;  // exterior samples of every object of a target class
  for (size_t i = 0; i < world.spec.objects.size(); ++i) {
    const ObjectSpec& o = world.spec.objects[i];
    const uint16_t cls = world.classId(o.semantic_class);
    if (!o.target && std::find(target_classes.begin(), target_classes.end(), cls) == target_classes.end()) continue;
    GroundTruthStats scratch;
    TargetTruth t = surfaceTruth(o, cls, solids.surface(i), solids, keys, o.target ? &st : &scratch, &samples);
    if (o.target) truth.targets.push_back(std::move(t));
  }
  st.surface_s = lap();
  st.observe_range_m = options.observe_range_m > 0 ? options.observe_range_m : options.ray_range_m;
  if (options.observability) {
    ObservabilityOptions oo;
    oo.resolution_m = options.resolution_m;
    oo.range_m = st.observe_range_m;
    oo.lidar_half_fov_rad = options.sweep_lidar.elevation_max_rad;
    oo.noise_margin_m = 4.0 * options.range_noise_std_m;
    oo.aim_spacing_m = options.resolution_m / 3.0;
    st.c_o_max_noise_free = markObservable(world, spot, positions, samples, oo, &truth.targets);
  } else {
    st.c_o_max_noise_free = truth.coMax();
  }
  st.observable_s = lap();
  return truth;
}

GroundTruth buildGroundTruth(const SimWorld& world, const SpotParams& spot, const GroundTruthOptions& options) {
  GroundTruth truth = buildSurfaceTruth(world, spot, options);
  const auto t0 = std::chrono::steady_clock::now();
  map::OccupancyMap reference(map::OccupancyMapOptions{.resolution_m = options.resolution_m});
  // V: reference sweep from the reachable grid, level body.
  const std::vector<Eigen::Vector2d> poses = reachableGrid(world, spot, options.sweep_spacing_m);
  truth.sweep_poses = poses.size();
  const sensors::LidarModel lidar(options.sweep_lidar);
  raycast::ScanInserter inserter({.max_range_m = options.ray_range_m});
  for (size_t k = 0; k < poses.size(); ++k) {
    const robot::BodyState pose_k{poses[k].x(), poses[k].y(), 0.0, 0.0, 0.0};
    const sensors::LidarScan scan = lidar.simulate(world.scene, lidarPose(pose_k, spot), 0, k);
    if (!scan.points_W.empty()) inserter.insert(scan.origin_W, scan.points_W, &reference);
  }
  const AlignedBox3d bounds = world.spec.bounds();
  reference.forEachKnownVoxel([&](const map::VoxelKey& key, int16_t) {
    if (!bounds.contains(reference.centerOf(key))) return;
    auto& mask = truth.scene_volume[map::packBlock(map::blockOf(key))];
    const int off = map::voxelOffset(key);
    mask[static_cast<size_t>(off >> 6)] |= uint64_t{1} << (off & 63);
    ++truth.scene_volume_voxels;
  });
  truth.stats.volume_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return truth;
}

CoverageTracker::CoverageTracker(const GroundTruth& truth, ObjectSource source) : truth_(&truth), source_(source) {
  observed_.resize(truth.targets.size());
  observed_count_.assign(truth.targets.size(), 0);
  for (uint32_t t = 0; t < truth.targets.size(); ++t) {
    const auto& voxels = truth.targets[t].voxels;
    observed_[t].assign(voxels.size(), 0);
    surface_total_ += voxels.size();
    observable_total_ += truth.targets[t].observable_voxels;
    for (uint32_t v = 0; v < voxels.size(); ++v) {
      // Register under every block holding one of the keys that can confirm the voxel.
      std::vector<uint64_t> blocks = {map::packBlock(map::blockOf(voxels[v].key))};
      for (int axis = 0; axis < 3; ++axis) {
        if (!(voxels[v].normal_axes & (1u << axis))) continue;
        for (int sgn : {-1, 1}) {
          map::VoxelKey k = voxels[v].key;
          k[axis] += sgn;
          blocks.push_back(map::packBlock(map::blockOf(k)));
        }
      }
      std::sort(blocks.begin(), blocks.end());
      blocks.erase(std::unique(blocks.begin(), blocks.end()), blocks.end());
      if (source_ == ObjectSource::kMapOccupancy) {
        for (uint64_t b : blocks) surface_by_block_[b].push_back({t, v});
        continue;
      }
      // Object mode: index by every key that confirms the voxel.
      surface_by_key_[semantic::packVoxelKey(voxels[v].key)].push_back({t, v});
      for (int axis = 0; axis < 3; ++axis) {
        if (!(voxels[v].normal_axes & (1u << axis))) continue;
        for (int sgn : {-1, 1}) {
          map::VoxelKey k = voxels[v].key;
          k[axis] += sgn;
          surface_by_key_[semantic::packVoxelKey(k)].push_back({t, v});
        }
      }
    }
  }
}

void CoverageTracker::update(const map::OccupancyMap& map, const std::vector<uint64_t>& touched_blocks) {
  map::OccupancyMap::ConstAccessor acc(map);
  for (const uint64_t packed : touched_blocks) {
    if (const auto it = surface_by_block_.find(packed); it != surface_by_block_.end()) {
      for (const Ref& r : it->second) {
        if (observed_[r.target][r.voxel]) continue;
        const SurfaceVoxel& sv = truth_->targets[r.target].voxels[r.voxel];
        bool seen = acc.state(sv.key) == map::VoxelState::kOccupied;
        for (int axis = 0; axis < 3 && !seen; ++axis) {
          if (!(sv.normal_axes & (1u << axis))) continue;
          for (int sgn : {-1, 1}) {
            map::VoxelKey k = sv.key;
            k[axis] += sgn;
            seen = seen || acc.state(k) == map::VoxelState::kOccupied;
          }
        }
        if (seen) markObserved(r.target, r.voxel);
      }
    }
    if (const auto it = truth_->scene_volume.find(packed); it != truth_->scene_volume.end()) {
      const map::OccupancyBlock* block = map.findBlock(map::unpackBlock(packed));
      if (block == nullptr) continue;
      uint32_t known = 0;
      for (int v = 0; v < map::kVoxelsPerBlock; ++v) {
        const bool in_v = (it->second[static_cast<size_t>(v >> 6)] >> (v & 63)) & 1u;
        known += in_v && block->log_odds()[static_cast<size_t>(v)] != map::kUnknownLogOdds;
      }
      uint32_t& before = known_in_block_[packed];
      known_total_ = known_total_ + known - before;  // known voxels never become unknown
      before = known;
    }
  }
}

void CoverageTracker::markObserved(uint32_t target, uint32_t voxel) {
  if (observed_[target][voxel]) return;
  observed_[target][voxel] = 1;
  ++observed_count_[target];
  ++observed_total_;
  const std::vector<uint8_t>& obs = truth_->targets[target].observable;
  observed_observable_ += voxel < obs.size() ? obs[voxel] : 1;

}

void CoverageTracker::markReconstructed(const std::vector<map::VoxelKey>& voxels, uint16_t class_id) {
  for (const map::VoxelKey& k : voxels) {
    const auto it = surface_by_key_.find(semantic::packVoxelKey(k));
    if (it == surface_by_key_.end()) continue;
    for (const Ref& r : it->second) {
      if (truth_->targets[r.target].class_id == class_id) markObserved(r.target, r.voxel);
    }
  }
}

double CoverageTracker::objectCoverage() const {
  return surface_total_ == 0 ? 0.0 : static_cast<double>(observed_total_) / static_cast<double>(surface_total_);
}
double CoverageTracker::objectCoverage(size_t t) const {
  const size_t n = truth_->targets[t].voxels.size();
  return n == 0 ? 0.0 : static_cast<double>(observed_count_[t]) / static_cast<double>(n);
}
double CoverageTracker::observableCoverage() const {
  return observable_total_ == 0 ? 0.0
                                : static_cast<double>(observed_observable_) / static_cast<double>(observable_total_);
}
double CoverageTracker::sceneCoverage() const {
  return truth_->scene_volume_voxels == 0
             ? 0.0
             : static_cast<double>(known_total_) / static_cast<double>(truth_->scene_volume_voxels);
}

}  // namespace pose::sim
