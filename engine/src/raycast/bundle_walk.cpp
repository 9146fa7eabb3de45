// The ray queries' SIMD path: a dense table of block pointers over the keys a bundle of
// rays can reach, and the AVX-512 lockstep walk (map_walk_avx512.cpp) over it.
#include "raycast/internal/bundle_walk.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <array>
#include <algorithm>
#include <cmath>

#include "pose/raycast/internal/map_walk_kernels.hpp"
#include "pose/raycast/simd.hpp"

namespace pose::raycast::internal {
namespace {

/// Stands in for every unallocated block: all voxels unknown.
const std::array<int16_t, map::kVoxelsPerBlock>& unknownBlock() {
  static const std::array<int16_t, map::kVoxelsPerBlock> block = [] {
    std::array<int16_t, map::kVoxelsPerBlock> b;
    b.fill(map::kUnknownLogOdds);
    return b;
  }();
  return block;
}

/// Block pointers over the blocks of keys [lo, hi].
struct DenseBlocks {
  map::BlockIndex lo = map::BlockIndex::Zero();
  Eigen::Vector3i dims = Eigen::Vector3i::Zero();
  std::vector<const int16_t*> ptrs;
  /// False when that is more than max_entries blocks. With reach_vox > 0, blocks farther
  /// than that from `origin_vox` (voxel units) are not looked up: no walk gets there.
  bool build(const map::OccupancyMap& map, const map::VoxelKey& key_lo, const map::VoxelKey& key_hi,
             size_t max_entries, const Vector3d& origin_vox = Vector3d::Zero(), double reach_vox = 0.0) {
    lo = map::blockOf(key_lo);
    dims = map::blockOf(key_hi) - lo + Eigen::Vector3i::Ones();
    const size_t n = static_cast<size_t>(dims.x()) * static_cast<size_t>(dims.y()) * static_cast<size_t>(dims.z());
    if (n > max_entries) return false;
    ptrs.resize(n);
    size_t i = 0;
    map::BlockIndex b;
    for (b.z() = lo.z(); b.z() < lo.z() + dims.z(); ++b.z())
      for (b.y() = lo.y(); b.y() < lo.y() + dims.y(); ++b.y())
        for (b.x() = lo.x(); b.x() < lo.x() + dims.x(); ++b.x(), ++i) {
          if (reach_vox > 0.0) {
            const Vector3d first = (b * map::kBlockSize).cast<double>();
            const Vector3d gap = (first - origin_vox).cwiseMax(origin_vox - (first.array() + map::kBlockSize).matrix());
            if (gap.cwiseMax(0.0).norm() > reach_vox) {
              ptrs[i] = unknownBlock().data();
              continue;
            }
          }
          const map::OccupancyBlock* block = map.findBlock(b);
          ptrs[i] = block != nullptr ? block->log_odds().data() : unknownBlock().data();
        }
    return true;
  }
  void fill(MapWalkJob* job) const {
    for (int a = 0; a < 3; ++a) {
      job->block_lo[a] = lo[a];
      job->block_dims[a] = dims[a];
    }
    job->blocks = ptrs.data();
  }
};

/// The table may hold this many blocks per ray (and at least kMinTable): building it costs a
/// hash lookup per block, which the batch must amortise.
constexpr size_t kTablePerRay = 16, kMinTable = 4096, kMaxTable = size_t{1} << 22;
constexpr size_t kMinRays = 32;

map::VoxelKey floorKey(const Vector3d& vox) {
  return {static_cast<int>(std::floor(vox.x())), static_cast<int>(std::floor(vox.y())), static_cast<int>(std::floor(vox.z()))};
}

bool simdApplies(size_t rays) { return rays >= kMinRays && simdPath() == SimdPath::kAvx512; }

}  // namespace

bool castRaysSimd(const map::OccupancyMap& map, std::span<const Vector3d> origins_W, std::span<const Vector3d> ends_W,
                  std::span<const double> lengths, UnknownPolicy policy, bool parallel, std::vector<RayCastResult>* out) {
  const size_t n = origins_W.size();
  if (!simdApplies(n)) return false;
  const double inv = 1.0 / map.resolution();
  std::vector<double> o[3], e[3];
  for (int a = 0; a < 3; ++a) o[a].resize(n), e[a].resize(n);
  map::VoxelKey lo = map::VoxelKey::Constant(INT32_MAX), hi = map::VoxelKey::Constant(INT32_MIN);
  for (size_t i = 0; i < n; ++i) {
    // The products RayWalker(origin, end, 1 / res) forms.
    const Vector3d ov = origins_W[i] * inv, ev = ends_W[i] * inv;
    for (int a = 0; a < 3; ++a) o[a][i] = ov[a], e[a][i] = ev[a];
    lo = lo.cwiseMin(floorKey(ov)).cwiseMin(floorKey(ev));
    hi = hi.cwiseMax(floorKey(ov)).cwiseMax(floorKey(ev));
  }
  DenseBlocks table;
  if (!table.build(map, lo, hi, std::min(kMaxTable, std::max(kMinTable, kTablePerRay * n)))) return false;
  std::vector<uint8_t> outcome(n, kWalkNoHit);
  std::vector<int32_t> keys(3 * n);
  std::vector<double> t(n);
  auto walk = [&](size_t begin, size_t end) {
    MapWalkJob job;
    table.fill(&job);
    job.origin_x = o[0].data() + begin, job.origin_y = o[1].data() + begin, job.origin_z = o[2].data() + begin;
    job.end_x = e[0].data() + begin, job.end_y = e[1].data() + begin, job.end_z = e[2].data() + begin;
    job.num_rays = end - begin;
    job.occupied_raw = map.occupiedThresholdRaw();
    job.stop_at_unknown = policy == UnknownPolicy::kStop;
    job.outcome = outcome.data() + begin;
    job.hit_key = keys.data() + 3 * begin;
    job.hit_t = t.data() + begin;
    walkMapAvx512(job);
  };
  if (parallel) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 4096),
                      [&](const tbb::blocked_range<size_t>& r) { walk(r.begin(), r.end()); });
  } else {
    walk(0, n);
  }
  out->assign(n, RayCastResult{});
  for (size_t i = 0; i < n; ++i) {
    if (outcome[i] == kWalkNoHit) continue;
    RayCastResult& r = (*out)[i];
    r.outcome = outcome[i] == kWalkOccupied ? RayCastResult::Outcome::kOccupied : RayCastResult::Outcome::kUnknown;
    r.key = map::VoxelKey(keys[3 * i], keys[3 * i + 1], keys[3 * i + 2]);
    r.distance_m = t[i] * lengths[i];  // entryParameter() · length, as castRay
  }
  return true;
}

bool unknownReachedSimd(const map::OccupancyMap& map, const Vector3d& origin_W, std::span<const Vector3d> ends_W,
                        const map::VoxelKey& count_lo, const map::VoxelKey& count_hi, std::vector<uint64_t>* found) {
  const size_t n = ends_W.size();
  if (!simdApplies(n)) return false;
  const double inv = 1.0 / map.resolution();
  const Vector3d ov = origin_W * inv;
  std::vector<double> e[3];
  for (int a = 0; a < 3; ++a) e[a].resize(n);
  const map::VoxelKey origin_key = floorKey(ov);
  map::VoxelKey lo = origin_key, hi = origin_key;
  size_t voxels = 0;
  double reach = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Vector3d ev = ends_W[i] * inv;
    reach = std::max(reach, (ev - ov).norm());
    for (int a = 0; a < 3; ++a) e[a][i] = ev[a];
    const map::VoxelKey k = floorKey(ev);
    lo = lo.cwiseMin(k);
    hi = hi.cwiseMax(k);
    voxels += static_cast<size_t>((k - origin_key).cwiseAbs().sum()) + 1;
  }
  DenseBlocks table;
  // Every walk stays within its length of the origin (plus the voxel it starts in).
  if (!table.build(map, lo, hi, std::min(kMaxTable, std::max(kMinTable, kTablePerRay * n)), ov, reach + 2.0)) {
    return false;
  }
  std::vector<uint64_t>& packed = *found;
  packed.resize(voxels + 8);  // every voxel of every walk, and the compress slack
  MapWalkJob job;
  table.fill(&job);
  for (int a = 0; a < 3; ++a) {
    job.origin[a] = ov[a];
    job.count_lo[a] = count_lo[a];
    job.count_hi[a] = count_hi[a];
  }
  job.end_x = e[0].data(), job.end_y = e[1].data(), job.end_z = e[2].data();
  job.num_rays = n;
  job.occupied_raw = map.occupiedThresholdRaw();
  job.found = packed.data();
  job.found_capacity = packed.size();
  packed.resize(walkMapAvx512(job));
  return true;
}

}  // namespace pose::raycast::internal
