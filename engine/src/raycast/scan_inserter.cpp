#include "pose/raycast/scan_inserter.hpp"

#include <tbb/blocked_range.h>
#include <tbb/combinable.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <sstream>

#include "pose/core/error.hpp"
#include "pose/raycast/block_walk.hpp"
#include "pose/raycast/internal/dense_mark_window.hpp"
#include "pose/raycast/internal/free_space_kernels.hpp"
#include "pose/raycast/internal/voxel_marks.hpp"
#include "pose/raycast/simd.hpp"

namespace pose::raycast {
namespace {

using internal::DenseMarkWindow;
constexpr size_t kRayGrain = 1024;

enum class RayKind : uint8_t { kEndpoint, kTruncated, kNonFinite, kOutOfRange };

/// Where one ray ends after the max-range cut.
struct RayEnd {
  RayKind kind = RayKind::kNonFinite;
  Vector3d end_W = Vector3d::Zero();
  map::VoxelKey end_key = map::VoxelKey::Zero();
};

RayEnd rayEnd(const map::OccupancyMap& map, const Vector3d& origin_W, const Vector3f& point, double max_range_m) {
  RayEnd r;
  const Vector3d p = point.cast<double>();
  if (!p.allFinite()) return r;
  const Vector3d delta = p - origin_W;
  const double length = delta.norm();
  const bool cut = length > max_range_m;
  r.end_W = cut ? Vector3d(origin_W + delta * (max_range_m / length)) : p;
  if (!map.tryKeyOf(r.end_W, &r.end_key)) {
    r.kind = RayKind::kOutOfRange;
    return r;
  }
  r.kind = cut ? RayKind::kTruncated : RayKind::kEndpoint;
  return r;
}

/// Per-thread counters merged after the parallel pass.
struct RayCounts {
  size_t endpoint = 0, truncated = 0, non_finite = 0, out_of_range = 0;
  void count(RayKind kind) {
    switch (kind) {
      case RayKind::kEndpoint: ++endpoint; break;
      case RayKind::kTruncated: ++truncated; break;
      case RayKind::kNonFinite: ++non_finite; break;
      case RayKind::kOutOfRange: ++out_of_range; break;
    }
  }
  void add(const RayCounts& o) {
    endpoint += o.endpoint;
    truncated += o.truncated;
    non_finite += o.non_finite;
    out_of_range += o.out_of_range;
  }
};

/// Box of keys covering the origin and every valid ray end (the walks stay inside it).
struct KeyBox {
  map::VoxelKey lo = map::VoxelKey::Constant(std::numeric_limits<int>::max());
  map::VoxelKey hi = map::VoxelKey::Constant(std::numeric_limits<int>::min());
  void extend(const map::VoxelKey& k) {
    lo = lo.cwiseMin(k);
    hi = hi.cwiseMax(k);
  }
  void extend(const KeyBox& o) {
    lo = lo.cwiseMin(o.lo);
    hi = hi.cwiseMax(o.hi);
  }
};

/// Runs body(begin, end) over [0, n) on TBB workers or inline.
template <typename Body>
void forRange(size_t n, size_t grain, bool parallel, Body&& body) {
  if (parallel) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, grain),
                      [&](const tbb::blocked_range<size_t>& r) { body(r.begin(), r.end()); });
  } else {
    body(size_t{0}, n);
  }
}

}  // namespace

/// Per-ray results of pass 0 and the marking scratch, kept between scans.
struct ScanInserter::Scratch {
  // Pass 0, one entry per point: the walk's end in voxel units (the origin itself for a
  // skipped point: an empty walk) and, for endpoints, the end voxel.
  std::vector<double> end_x, end_y, end_z;
  std::vector<uint8_t> is_endpoint;
  std::vector<map::VoxelKey> end_key;
  KeyBox box;
  DenseMarkWindow window;
  std::vector<uint32_t> local_blocks;  // dense: touched window blocks
  internal::VoxelMarks merged;         // sparse path
  tbb::enumerable_thread_specific<internal::VoxelMarks> per_thread;
  // What pass 2 applies: blocks in ascending packed order and their marks.
  std::vector<uint64_t> packed_blocks;
  std::vector<const uint8_t*> block_marks;
};

ScanInserter::ScanInserter(const ScanInsertOptions& options)
    : options_(options), scratch_(std::make_unique<Scratch>()) {
  requireArgument(options.max_range_m > 0.0 && !std::isnan(options.max_range_m),
                  "ScanInsertOptions", "max_range_m", options.max_range_m,
                  "must be > 0 (use infinity for no limit)");
}
ScanInserter::~ScanInserter() = default;
ScanInserter::ScanInserter(ScanInserter&&) noexcept = default;
ScanInserter& ScanInserter::operator=(ScanInserter&&) noexcept = default;

ScanInsertStats ScanInserter::insert(const Vector3d& origin_W,
                                     std::span<const Vector3f> points_W,
                                     map::OccupancyMap* map) {
  if (map == nullptr) throw InvalidArgument("ScanInserter::insert: map is null");
  if (points_W.empty()) throw InvalidArgument("ScanInserter::insert: scan is empty (0 points)");
  if (!origin_W.allFinite()) {
    std::ostringstream os;
    os << "ScanInserter::insert: sensor origin (" << origin_W.transpose() << ") is not finite";
    throw InvalidArgument(os.str());
  }
  const map::VoxelKey origin_key = map->keyOf(origin_W);  // throws OutOfRange, names the point
  const SimdPath path = simdPath();                          // throws for a bad POSE_SIMD

  ScanInsertStats stats = classifyRays(origin_W, origin_key, points_W, *map);
  // Pass 1 marks voxels (map read-only); pass 2 allocates the touched blocks in sorted
  // packed order (map layout independent of threads and path) and applies each voxel's
  // single update: occupied wins over free.
  const bool dense = markDense(origin_W, *map, static_cast<int>(path));
  if (!dense) markSparse(origin_W, *map);
  applyMarks(dense, map, &stats);
  return stats;
}

ScanInsertStats ScanInserter::classifyRays(const Vector3d& origin_W, const map::VoxelKey& origin_key,
                                           std::span<const Vector3f> points_W, const map::OccupancyMap& map) {
  Scratch& s = *scratch_;
  const size_t n = points_W.size();
  s.end_x.resize(n);
  s.end_y.resize(n);
  s.end_z.resize(n);
  s.is_endpoint.resize(n);
  s.end_key.resize(n);
  const double inv_res = 1.0 / map.resolution();
  const Vector3d origin_vox = origin_W * inv_res;
  tbb::combinable<RayCounts> counts_of;
  tbb::combinable<KeyBox> box_of;
  forRange(n, kRayGrain, options_.parallel, [&](size_t begin, size_t end) {
    RayCounts& c = counts_of.local();
    KeyBox& b = box_of.local();
    for (size_t i = begin; i < end; ++i) {
      const RayEnd r = rayEnd(map, origin_W, points_W[i], options_.max_range_m);
      c.count(r.kind);
      const bool valid = r.kind == RayKind::kEndpoint || r.kind == RayKind::kTruncated;
      if (valid) b.extend(r.end_key);
      // The same products RayWalker(origin_W, end_W, inv_res) forms.
      const Vector3d end_vox = valid ? Vector3d(r.end_W * inv_res) : origin_vox;
      s.end_x[i] = end_vox.x();
      s.end_y[i] = end_vox.y();
      s.end_z[i] = end_vox.z();
      s.is_endpoint[i] = r.kind == RayKind::kEndpoint;
      s.end_key[i] = r.end_key;
    }
  });
  RayCounts counts;
  counts_of.combine_each([&](const RayCounts& c) { counts.add(c); });
  s.box = KeyBox{};
  s.box.extend(origin_key);
  box_of.combine_each([&](const KeyBox& b) { s.box.extend(b); });
  ScanInsertStats stats;
  stats.points_total = n;
  stats.points_endpoint = counts.endpoint;
  stats.points_truncated = counts.truncated;
  stats.points_non_finite = counts.non_finite;
  stats.points_out_of_range = counts.out_of_range;
  return stats;
}

bool ScanInserter::markDense(const Vector3d& origin_W, const map::OccupancyMap& map, int simd_path) {
  Scratch& s = *scratch_;
  DenseMarkWindow& window = s.window;
  if (!window.reset(s.box.lo, s.box.hi, options_.dense_window_max_voxels)) return false;
  window.assignBases(map);
  internal::FreeSpaceJob job;
  const Vector3d origin_vox = origin_W * (1.0 / map.resolution());
  for (int a = 0; a < 3; ++a) {
    job.origin[a] = origin_vox[a];
    job.window_key[a] = window.originKey()[a];
  }
  job.end_x = s.end_x.data();
  job.end_y = s.end_y.data();
  job.end_z = s.end_z.data();
  job.num_rays = s.end_x.size();
  job.blocks_x = window.blocksX();
  job.blocks_y = window.blocksY();
  job.bases = window.bases();
  job.sink = window.sinkOffset();
  job.marks = window.marks();
  const bool parallel = options_.parallel;
  auto kernel = internal::markFreeSpaceScalar;
  if (simd_path == static_cast<int>(SimdPath::kAvx2)) kernel = internal::markFreeSpaceAvx2;
  if (simd_path == static_cast<int>(SimdPath::kAvx512)) kernel = internal::markFreeSpaceAvx512;
  // Free space first (threads store the same bit), then the endpoints OR theirs in.
  forRange(job.num_rays, kRayGrain, parallel, [&](size_t b, size_t e) { kernel(job, b, e, parallel); });
  forRange(job.num_rays, kRayGrain, parallel, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      if (!s.is_endpoint[i]) continue;
      if (parallel) {
        window.markOccupied<true>(s.end_key[i]);
      } else {
        window.markOccupied<false>(s.end_key[i]);
      }
    }
  });
  window.touchedBlocks(&s.local_blocks);
  std::vector<std::pair<uint64_t, uint32_t>> order(s.local_blocks.size());
  for (size_t i = 0; i < order.size(); ++i) {
    order[i] = {map::packBlock(window.blockIndex(s.local_blocks[i])), s.local_blocks[i]};
  }
  std::sort(order.begin(), order.end());
  s.packed_blocks.resize(order.size());
  s.block_marks.resize(order.size());
  for (size_t i = 0; i < order.size(); ++i) {
    s.packed_blocks[i] = order[i].first;
    s.local_blocks[i] = order[i].second;
    s.block_marks[i] = window.blockMarks(order[i].second);
  }
  return true;
}

void ScanInserter::markSparse(const Vector3d& origin_W, const map::OccupancyMap& map) {
  Scratch& s = *scratch_;
  internal::VoxelMarks& merged = s.merged;
  merged.clear();
  const Vector3d origin_vox = origin_W * (1.0 / map.resolution());
  auto mark_rays = [&](internal::VoxelMarks& marks, size_t begin, size_t end) {
    MapBlocks blocks(map);
    for (size_t i = begin; i < end; ++i) {
      RayWalker walker(origin_vox, Vector3d(s.end_x[i], s.end_y[i], s.end_z[i]), 1.0);
      internal::walkFreeSpace(
          walker,
          [&](const map::BlockIndex& b) {
            const map::OccupancyBlock* block = blocks.find(b);
            return block != nullptr && block->summary().allClampedFree();
          },
          [&](const map::VoxelKey& k) { marks.raise(k, DenseMarkWindow::kFreeBit); });
      if (s.is_endpoint[i]) marks.raise(s.end_key[i], DenseMarkWindow::kOccupiedBit);
    }
  };
  const size_t n = s.end_x.size();
  if (options_.parallel) {
    for (auto& m : s.per_thread) m.clear();
    forRange(n, kRayGrain, true, [&](size_t b, size_t e) { mark_rays(s.per_thread.local(), b, e); });
    for (const auto& m : s.per_thread) merged.mergeFrom(m);
  } else {
    mark_rays(merged, 0, n);
  }
  s.packed_blocks.clear();
  s.block_marks.clear();
  for (const size_t slot : merged.sortedSlots()) {
    s.packed_blocks.push_back(merged.packedIndex(slot));
    s.block_marks.push_back(merged.marks(slot).data());
  }
}

void ScanInserter::applyMarks(bool dense, map::OccupancyMap* map, ScanInsertStats* stats) {
  Scratch& s = *scratch_;
  std::vector<map::OccupancyBlock*> blocks(s.packed_blocks.size());
  for (size_t i = 0; i < blocks.size(); ++i) blocks[i] = &map->getOrCreateBlock(map::unpackBlock(s.packed_blocks[i]));
  const uint64_t stamp = map->beginWrite();
  std::atomic<size_t> voxels_free{0}, voxels_occupied{0};
  forRange(blocks.size(), 16, options_.parallel, [&](size_t begin, size_t end) {
    size_t n_free = 0, n_occ = 0;
    for (size_t i = begin; i < end; ++i) {
      // Marks are bit sets: kOccupiedBit (a hit) wins, kFreeBit alone is a miss.
      const map::OccupancyMap::BlockUpdateResult r = map->applyUpdates(*blocks[i], s.block_marks[i], stamp);
      n_free += static_cast<size_t>(r.misses);
      n_occ += static_cast<size_t>(r.hits);
      if (dense) s.window.clearBlock(s.local_blocks[i]);
    }
    voxels_free += n_free;
    voxels_occupied += n_occ;
  });
  if (dense) s.window.markClean();
  last_touched_ = s.packed_blocks;
  stats->voxels_free = voxels_free;
  stats->voxels_occupied = voxels_occupied;
  stats->blocks_touched = blocks.size();
}

}  // namespace pose::raycast
