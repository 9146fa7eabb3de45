// The posture grid's ray casting: the region grid (a dense copy of the voxel codes the walk
// needs), the per-ray setup, the scalar two-level walk, and the dispatch to the SIMD walks.
#include "internal/posture_rays.hpp"

#include <algorithm>
#include <stdexcept>
#include <cmath>
#include <climits>
#include <cstring>
#include <limits>

#include "internal/posture_kernel.hpp"
#include "pose/core/rotation.hpp"
#include "pose/raycast/block_walk.hpp"
#include "pose/raycast/ray_queries.hpp"
#include "pose/raycast/ray_walker.hpp"
#include "pose/raycast/simd.hpp"

namespace pose::planning::internal {
namespace {

/// One ray to walk: its lattice cell, end in voxel units, posture bits.
struct Ray {
  int steps;  ///< |end key - origin key|₁
  std::pair<int, int> cell;
  Vector3d end_vox;
  uint64_t bits;
};

/// The rays in voxel units.
struct Bundle {
  std::vector<Ray> rays;
  std::vector<double> end_x, end_y, end_z;
  std::vector<uint64_t> ray_bits;
  map::VoxelKey key_lo, key_hi;  // keys any walk visits
};

/// Rays with a non-zero mask, ended where they leave the box (or at ρ_max), and the key
/// range they walk. The end is origin + d · t1 in metres, then scaled, exactly as the
/// reference walk RayWalker(origin, origin + d · t1, 1 / res) does.
void setupRays(const map::OccupancyMap& map, const Vector3d& sensor_W, const LatticeRays& lattice,
               std::span<const uint32_t> masks, Bundle* b) {
  const double inv = 1.0 / map.resolution();
  const map::VoxelKey origin_key = map.keyOf(sensor_W);
  b->key_lo = b->key_hi = origin_key;
  b->rays.reserve(lattice.dirs.size());
  for (size_t i = 0; i < lattice.dirs.size(); ++i) {
    if (masks[i] == 0) continue;
    // The reference's clip of [0, ρ_max] to the box, done once by the lattice.
    const Vector3d end_vox = Vector3d(sensor_W + lattice.dirs[i] * lattice.exit_t[i]) * inv;
    const map::VoxelKey k(static_cast<int>(std::floor(end_vox.x())), static_cast<int>(std::floor(end_vox.y())),
                          static_cast<int>(std::floor(end_vox.z())));
    b->key_lo = b->key_lo.cwiseMin(k);
    b->key_hi = b->key_hi.cwiseMax(k);
    b->rays.push_back({(k - origin_key).cwiseAbs().sum(), lattice.cells[i], end_vox, masks[i]});
  }
}

}  // namespace

void postureWalkKeys(const BoxIndex& box, const map::VoxelKey& sensor_key, map::VoxelKey* lo, map::VoxelKey* hi) {
  *lo = (box.lo - map::VoxelKey::Constant(2)).cwiseMin(sensor_key);
  *hi = (box.hi + map::VoxelKey::Constant(2)).cwiseMax(sensor_key);
}

/// Codes of the region's voxels from the map's blocks, a row of 8 at a time.
void buildPostureRegion(const map::OccupancyMap& map, const BoxIndex& box, const map::VoxelKey& key_lo,
                        const map::VoxelKey& key_hi, PostureRegion* b) {
  const map::BlockIndex blo = map::blockOf(key_lo), bhi = map::blockOf(key_hi);
  const Eigen::Vector3i nb = bhi - blo + Eigen::Vector3i::Ones();
  b->lo = blo * map::kBlockSize;
  b->dims = nb * map::kBlockSize;
  const size_t nx = static_cast<size_t>(b->dims.x()), ny = static_cast<size_t>(b->dims.y());
  b->codes.assign(nx * ny * static_cast<size_t>(b->dims.z()) + 4, kPass);  // + gather padding
  b->pass_blocks.assign(static_cast<size_t>(nb.x()) * nb.y() * nb.z(), 1);
  const int16_t thr = map.occupiedThresholdRaw();
  size_t block_index = 0;
  map::BlockIndex bi;
  for (bi.z() = blo.z(); bi.z() <= bhi.z(); ++bi.z())
    for (bi.y() = blo.y(); bi.y() <= bhi.y(); ++bi.y())
      for (bi.x() = blo.x(); bi.x() <= bhi.x(); ++bi.x(), ++block_index) {
        const map::OccupancyBlock* blk = map.findBlock(bi);
        const map::BlockSummary& s = blk != nullptr ? blk->summary() : map::kUnallocatedSummary;
        const map::VoxelKey first = bi * map::kBlockSize;
        const bool overlaps = (first.array() <= box.hi.array()).all() &&
                              ((first.array() + map::kBlockSize - 1) >= box.lo.array()).all();
        if (!s.hasOccupied() && (!s.hasUnknown() || !overlaps)) continue;  // all kPass
        uint8_t any = 0;
        for (int zz = 0; zz < map::kBlockSize; ++zz)
          for (int yy = 0; yy < map::kBlockSize; ++yy) {
            const int y = first.y() + yy, z = first.z() + zz;
            const bool row_in = y >= box.lo.y() && y <= box.hi.y() && z >= box.lo.z() && z <= box.hi.z();
            const int16_t* src = blk != nullptr ? blk->log_odds().data() + (zz * 64 + yy * 8) : nullptr;
            uint8_t* dst = b->codes.data() + (static_cast<size_t>(z - b->lo.z()) * ny +
                                              static_cast<size_t>(y - b->lo.y())) * nx +
                           static_cast<size_t>(first.x() - b->lo.x());
            for (int xx = 0; xx < map::kBlockSize; ++xx) {
              const int16_t raw = src != nullptr ? src[xx] : map::kUnknownLogOdds;
              const int x = first.x() + xx;
              const bool in = row_in && x >= box.lo.x() && x <= box.hi.x();
              dst[xx] = raw >= thr ? kStop : (raw == map::kUnknownLogOdds && in) ? kCount : kPass;
              any |= dst[xx];
            }
          }
        b->pass_blocks[block_index] = any == 0;
      }
}

namespace {

/// The lattice cells (azimuth, elevation) that an occupied region voxel outside the box may
/// shadow: per block, the angular extent of the box around its occupied voxels outside the
/// box, widened by one cell. Conservative: a walk that visits a voxel passes through (or
/// within 1e-9 voxel of) its cube, so its direction lies in the cube's angular extent.
class ShadowMap {
 public:
  ShadowMap(const LatticeRays& lattice) : lattice_(lattice) {
    n_az_ = std::max(1, static_cast<int>(std::lround(2.0 * kPi / lattice.azimuth_step_rad)));
    for (const auto& c : lattice.cells) j_max_ = std::max(j_max_, std::abs(c.second));
    bits_.assign(static_cast<size_t>(n_az_) * static_cast<size_t>(2 * j_max_ + 1), 0);
  }
  /// Marks the cells the key box [lo, hi] (inclusive voxel keys) may shadow from `sensor`.
  void markKeys(const Vector3d& sensor, const map::VoxelKey& lo, const map::VoxelKey& hi, double res) {
    const Vector3d a = lo.cast<double>() * res - sensor, b = (hi.cast<double>() + Vector3d::Ones()) * res - sensor;
    // Elevation range over the box: from its nearest and farthest horizontal distance.
    const double dx = std::max({a.x(), -b.x(), 0.0}), dy = std::max({a.y(), -b.y(), 0.0});
    const double r_min = std::hypot(dx, dy);
    const double r_max = std::hypot(std::max(std::abs(a.x()), std::abs(b.x())), std::max(std::abs(a.y()), std::abs(b.y())));
    const double el_hi = std::atan2(b.z(), b.z() > 0 ? r_min : r_max);
    const double el_lo = std::atan2(a.z(), a.z() > 0 ? r_max : r_min);
    const int j0 = static_cast<int>(std::floor(el_lo / lattice_.elevation_step_rad)) - 1;
    const int j1 = static_cast<int>(std::floor(el_hi / lattice_.elevation_step_rad)) + 1;
    // Azimuth range from the four footprint corners; all of it when the footprint (widened
    // by a voxel) holds the sensor.
    int k0 = 0, k1 = n_az_ - 1;
    if (!(a.x() < res && b.x() > -res && a.y() < res && b.y() > -res)) {
      const double c0 = std::atan2(a.y() + b.y(), a.x() + b.x());
      double lo_da = 0.0, hi_da = 0.0;
      for (int i = 0; i < 4; ++i) {
        const double da = wrapAngle(std::atan2(i & 2 ? b.y() : a.y(), i & 1 ? b.x() : a.x()) - c0);
        lo_da = std::min(lo_da, da);
        hi_da = std::max(hi_da, da);
      }
      k0 = static_cast<int>(std::floor((c0 + lo_da) / lattice_.azimuth_step_rad)) - 1;
      k1 = static_cast<int>(std::floor((c0 + hi_da) / lattice_.azimuth_step_rad)) + 1;
    }
    for (int j = std::max(j0, -j_max_); j <= std::min(j1, j_max_); ++j) {
      uint8_t* row = bits_.data() + static_cast<size_t>(j + j_max_) * static_cast<size_t>(n_az_);
      if (k1 - k0 + 1 >= n_az_) {
        std::memset(row, 1, static_cast<size_t>(n_az_));
        continue;
      }
      // [k0, k1] modulo n_az: at most two runs.
      const int start = ((k0 % n_az_) + n_az_) % n_az_, len = k1 - k0 + 1;
      const int first = std::min(len, n_az_ - start);
      std::memset(row + start, 1, static_cast<size_t>(first));
      if (len > first) std::memset(row, 1, static_cast<size_t>(len - first));
    }
  }
  bool shadowed(const std::pair<int, int>& cell) const { return bits_[index(cell.first, cell.second)] != 0; }

 private:
  size_t index(int k, int j) const {
    const int kk = ((k % n_az_) + n_az_) % n_az_;
    return static_cast<size_t>(j + j_max_) * static_cast<size_t>(n_az_) + static_cast<size_t>(kk);
  }
  const LatticeRays& lattice_;
  int n_az_ = 1, j_max_ = 0;
  std::vector<uint8_t> bits_;
};

/// Marks the shadows of the region's occupied voxels outside the box, a block at a time.
void markShadows(const PostureRegion& b, const BoxIndex& box, const Vector3d& sensor, double res, ShadowMap* shadows,
                 const map::VoxelKey& key_lo, const map::VoxelKey& key_hi) {
  const Eigen::Vector3i nb = b.dims / map::kBlockSize;
  const size_t nx = static_cast<size_t>(b.dims.x()), ny = static_cast<size_t>(b.dims.y());
  const map::BlockIndex from = map::blockOf(key_lo) - map::blockOf(b.lo), to = map::blockOf(key_hi) - map::blockOf(b.lo);
  for (int bz = from.z(); bz <= to.z(); ++bz)
    for (int by = from.y(); by <= to.y(); ++by)
      for (int bx = from.x(); bx <= to.x(); ++bx) {
        const size_t block = (static_cast<size_t>(bz) * static_cast<size_t>(nb.y()) + static_cast<size_t>(by)) *
                                 static_cast<size_t>(nb.x()) + static_cast<size_t>(bx);
        if (b.pass_blocks[block] != 0) continue;
        const map::VoxelKey first = b.lo + map::VoxelKey(bx, by, bz) * map::kBlockSize;
        const map::VoxelKey last = first + map::VoxelKey::Constant(map::kBlockSize - 1);
        if ((first.array() >= box.lo.array()).all() && (last.array() <= box.hi.array()).all()) continue;  // all in the box
        int lo[3] = {INT32_MAX, INT32_MAX, INT32_MAX}, hi[3] = {INT32_MIN, INT32_MIN, INT32_MIN};
        for (int z = first.z(); z <= last.z(); ++z)
          for (int y = first.y(); y <= last.y(); ++y) {
            const uint8_t* row = b.codes.data() + (static_cast<size_t>(z - b.lo.z()) * ny +
                                                   static_cast<size_t>(y - b.lo.y())) * nx +
                                 static_cast<size_t>(first.x() - b.lo.x());
            const bool row_in = y >= box.lo.y() && y <= box.hi.y() && z >= box.lo.z() && z <= box.hi.z();
            for (int i = 0; i < map::kBlockSize; ++i) {
              const int x = first.x() + i;
              if (row[i] != kStop || (row_in && x >= box.lo.x() && x <= box.hi.x())) continue;
              lo[0] = std::min(lo[0], x), hi[0] = std::max(hi[0], x);
              lo[1] = std::min(lo[1], y), hi[1] = std::max(hi[1], y);
              lo[2] = std::min(lo[2], z), hi[2] = std::max(hi[2], z);
            }
          }
        if (lo[0] <= hi[0]) {
          shadows->markKeys(sensor, map::VoxelKey(lo[0], lo[1], lo[2]), map::VoxelKey(hi[0], hi[1], hi[2]), res);
        }
      }
}

/// Flags the rays no shadow reaches, sorts them by walk length (walks of similar length side
/// by side keep the SIMD lanes busy; the order of the ORs does not matter) and lays them out.
void finishRays(const ShadowMap& shadows, Bundle* b) {
  for (Ray& r : b->rays) {
    if (!shadows.shadowed(r.cell)) r.bits |= kSafeBit;
  }
  // Counting sort, longest first.
  int max_steps = 0;
  for (const Ray& r : b->rays) max_steps = std::max(max_steps, r.steps);
  std::vector<uint32_t> start(static_cast<size_t>(max_steps) + 2, 0);
  for (const Ray& r : b->rays) ++start[static_cast<size_t>(max_steps - r.steps) + 1];
  for (size_t i = 1; i < start.size(); ++i) start[i] += start[i - 1];
  const size_t n = b->rays.size();
  b->end_x.resize(n);
  b->end_y.resize(n);
  b->end_z.resize(n);
  b->ray_bits.resize(n);
  for (const Ray& r : b->rays) {
    const uint32_t at = start[static_cast<size_t>(max_steps - r.steps)]++;
    b->end_x[at] = r.end_vox.x();
    b->end_y[at] = r.end_vox.y();
    b->end_z[at] = r.end_vox.z();
    b->ray_bits[at] = r.bits;
  }
}

}  // namespace

void walkPostureRaysScalar(const PostureWalkJob& job) {
  const Vector3d origin(job.origin[0], job.origin[1], job.origin[2]);
  const map::VoxelKey lo(job.region_lo[0], job.region_lo[1], job.region_lo[2]);
  const int bx = job.dims[0] / map::kBlockSize, by = job.dims[1] / map::kBlockSize;
  const size_t nx = static_cast<size_t>(job.dims[0]), ny = static_cast<size_t>(job.dims[1]);
  const map::VoxelKey box_lo(job.box_lo[0], job.box_lo[1], job.box_lo[2]);
  const map::VoxelKey box_hi(job.box_hi[0], job.box_hi[1], job.box_hi[2]);
  for (size_t i = 0; i < job.num_rays; ++i) {
    raycast::RayWalker walker(origin, Vector3d(job.end_x[i], job.end_y[i], job.end_z[i]), 1.0);
    const uint32_t mask = static_cast<uint32_t>(job.ray_bits[i]);
    // A safe ray cannot stop before the box: it crosses every block without box voxels.
    const bool safe = (job.ray_bits[i] & kSafeBit) != 0;
    map::VoxelKey key = map::VoxelKey::Zero();
    bool stopped = false;
    while (!stopped && !walker.done()) {
      const map::BlockIndex b = map::blockOf(walker.peek());
      const map::BlockIndex l = b - map::blockOf(lo);
      if (job.pass_blocks[static_cast<size_t>((l.z() * by + l.y()) * bx + l.x())] != 0 ||
          (safe && !raycast::blockOverlapsKeys(b, box_lo, box_hi))) {
        walker.skipBlock();
        continue;
      }
      do {
        walker.step(&key);
        const map::VoxelKey r = key - lo;
        const uint8_t code = job.codes[(static_cast<size_t>(r.z()) * ny + static_cast<size_t>(r.y())) * nx +
                                       static_cast<size_t>(r.x())];
        if (code == kStop) {
          stopped = true;
          break;
        }
        if (code == kCount) {
          const size_t bi = (static_cast<size_t>(key.z() - job.box_lo[2]) * static_cast<size_t>(job.box_dims[1]) +
                             static_cast<size_t>(key.y() - job.box_lo[1])) *
                                static_cast<size_t>(job.box_dims[0]) +
                            static_cast<size_t>(key.x() - job.box_lo[0]);
          job.voxel_masks[bi] |= mask;
        }
      } while (!walker.done() && map::blockOf(walker.peek()) == b);
    }
  }
}

void castPostureRays(const map::OccupancyMap& map, const PostureRegion& region, const Vector3d& sensor_W,
                     const LatticeRays& rays, std::span<const uint32_t> masks, const BoxIndex& box,
                     std::vector<uint32_t>* voxel_masks) {
  voxel_masks->assign(box.size(), 0);
  Bundle b;
  setupRays(map, sensor_W, rays, masks, &b);
  if (b.rays.empty()) return;
  if (!region.covers(b.key_lo, b.key_hi)) {
    throw std::logic_error("castPostureRays: the region does not hold the walks (see postureWalkKeys)");
  }
  // The shadows depend on the sensor position: per query, only over the blocks it walks.
  ShadowMap shadows(rays);
  markShadows(region, box, sensor_W, map.resolution(), &shadows, b.key_lo, b.key_hi);
  finishRays(shadows, &b);
  PostureWalkJob job;
  const Vector3d origin_vox = sensor_W * (1.0 / map.resolution());
  for (int a = 0; a < 3; ++a) {
    job.origin[a] = origin_vox[a];
    job.region_lo[a] = region.lo[a];
    job.dims[a] = region.dims[a];
    job.box_lo[a] = box.lo[a];
    job.box_hi[a] = box.hi[a];
  }
  job.box_dims[0] = box.nx;
  job.box_dims[1] = box.ny;
  job.box_dims[2] = box.nz;
  job.end_x = b.end_x.data();
  job.end_y = b.end_y.data();
  job.end_z = b.end_z.data();
  job.ray_bits = b.ray_bits.data();
  job.num_rays = b.ray_bits.size();
  job.codes = region.codes.data();
  job.pass_blocks = region.pass_blocks.data();
  job.voxel_masks = voxel_masks->data();
  switch (raycast::simdPath()) {
    case raycast::SimdPath::kAvx512: walkPostureRaysAvx512(job); break;
    case raycast::SimdPath::kAvx2: walkPostureRaysAvx2(job); break;
    case raycast::SimdPath::kScalar: walkPostureRaysScalar(job); break;
  }
}

}  // namespace pose::planning::internal
