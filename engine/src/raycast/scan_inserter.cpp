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
#include "pose/raycast/internal/dense_mark_window.hpp"
#include "pose/raycast/internal/voxel_marks.hpp"
#include "pose/raycast/ray_walker.hpp"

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

RayEnd rayEnd(const map::OccupancyMap& map, const Vector3d& origin_W, const Vector3f& point,
              double max_range_m) {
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

/// Calls mark(key, is_endpoint) for the voxels of one valid ray. Free voxels exclude the
/// end voxel, also for cut rays, exactly as OctoMap's computeRayKeys does.
template <typename Mark>
POSE_ALWAYS_INLINE void walkRay(const Vector3d& origin_W, const RayEnd& r, double inv_resolution,
                                Mark&& mark) {
  RayWalker walker(origin_W, r.end_W, inv_resolution);
  map::VoxelKey key = map::VoxelKey::Zero();
  for (int n = walker.numVoxels() - 1; n > 0; --n) {
    walker.step(&key);
    mark(key, false);
  }
  if (r.kind == RayKind::kEndpoint) mark(r.end_key, true);
}

/// Walks the valid rays of points [begin, end). (Stepping 4 rays in lockstep to overlap
/// their DDA dependency chains was measured at +4 %, within noise: not kept.)
template <typename Mark>
POSE_ALWAYS_INLINE void walkRange(const map::OccupancyMap& map, const Vector3d& origin_W,
                                  std::span<const Vector3f> points_W, double max_range_m,
                                  size_t begin, size_t end, Mark&& mark) {
  const double inv_resolution = 1.0 / map.resolution();
  for (size_t i = begin; i < end; ++i) {
    const RayEnd r = rayEnd(map, origin_W, points_W[i], max_range_m);
    if (r.kind == RayKind::kEndpoint || r.kind == RayKind::kTruncated) {
      walkRay(origin_W, r, inv_resolution, mark);
    }
  }
}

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

}  // namespace

struct ScanInserter::Scratch {
  DenseMarkWindow window;
  tbb::enumerable_thread_specific<std::vector<uint32_t>> touched;  // dense: local blocks
  internal::VoxelMarks merged;                                     // sparse path
  tbb::enumerable_thread_specific<internal::VoxelMarks> per_thread;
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
  const double max_range = options_.max_range_m;
  const bool parallel = options_.parallel;

  // Pass 0: classify every ray and bound the keys the walks can reach.
  tbb::combinable<RayCounts> counts_of;
  tbb::combinable<KeyBox> box_of;
  forRange(points_W.size(), kRayGrain, parallel, [&](size_t begin, size_t end) {
    RayCounts& c = counts_of.local();
    KeyBox& b = box_of.local();
    for (size_t i = begin; i < end; ++i) {
      const RayEnd r = rayEnd(*map, origin_W, points_W[i], max_range);
      c.count(r.kind);
      if (r.kind == RayKind::kEndpoint || r.kind == RayKind::kTruncated) b.extend(r.end_key);
    }
  });
  RayCounts counts;
  counts_of.combine_each([&](const RayCounts& c) { counts.add(c); });
  KeyBox box;
  box.extend(origin_key);
  box_of.combine_each([&](const KeyBox& b) { box.extend(b); });

  ScanInsertStats stats;
  stats.points_total = points_W.size();
  stats.points_endpoint = counts.endpoint;
  stats.points_truncated = counts.truncated;
  stats.points_non_finite = counts.non_finite;
  stats.points_out_of_range = counts.out_of_range;

  // Pass 1 marks voxels (map read-only); pass 2 allocates the touched blocks in sorted
  // packed order (map layout independent of threads and path) and applies each voxel's
  // single update: occupied wins over free.
  std::vector<uint64_t> packed_blocks;
  std::vector<const uint8_t*> block_marks;
  DenseMarkWindow& window = scratch_->window;
  const bool dense = window.reset(box.lo, box.hi, options_.dense_window_max_voxels);
  std::vector<uint32_t> local_blocks;
  if (dense) {
    for (auto& t : scratch_->touched) t.clear();
    auto mark_rays = [&]<bool kAtomic>(size_t begin, size_t end) {
      std::vector<uint32_t>& touched = scratch_->touched.local();
      walkRange(*map, origin_W, points_W, max_range, begin, end,
                [&](const map::VoxelKey& key, bool endpoint) POSE_ALWAYS_INLINE_LAMBDA {
                  window.mark<kAtomic>(
                      key, endpoint ? DenseMarkWindow::kOccupiedBit : DenseMarkWindow::kFreeBit,
                      &touched);
                });
    };
    if (parallel) {
      forRange(points_W.size(), kRayGrain, true,
               [&](size_t b, size_t e) { mark_rays.template operator()<true>(b, e); });
    } else {
      mark_rays.template operator()<false>(0, points_W.size());
    }
    for (const auto& t : scratch_->touched) local_blocks.insert(local_blocks.end(), t.begin(), t.end());
    std::vector<std::pair<uint64_t, uint32_t>> order(local_blocks.size());
    for (size_t i = 0; i < local_blocks.size(); ++i) {
      order[i] = {map::packBlock(window.blockIndex(local_blocks[i])), local_blocks[i]};
    }
    std::sort(order.begin(), order.end());
    packed_blocks.resize(order.size());
    block_marks.resize(order.size());
    for (size_t i = 0; i < order.size(); ++i) {
      packed_blocks[i] = order[i].first;
      local_blocks[i] = order[i].second;
      block_marks[i] = window.blockMarks(order[i].second);
    }
  } else {
    internal::VoxelMarks& merged = scratch_->merged;
    merged.clear();
    auto mark_rays = [&](internal::VoxelMarks& marks, size_t begin, size_t end) {
      walkRange(*map, origin_W, points_W, max_range, begin, end,
                [&](const map::VoxelKey& key, bool endpoint) POSE_ALWAYS_INLINE_LAMBDA {
                  marks.raise(key, endpoint ? DenseMarkWindow::kOccupiedBit
                                            : DenseMarkWindow::kFreeBit);
                });
    };
    if (parallel) {
      for (auto& m : scratch_->per_thread) m.clear();
      forRange(points_W.size(), kRayGrain, true, [&](size_t b, size_t e) {
        mark_rays(scratch_->per_thread.local(), b, e);
      });
      for (const auto& m : scratch_->per_thread) merged.mergeFrom(m);
    } else {
      mark_rays(merged, 0, points_W.size());
    }
    for (const size_t slot : merged.sortedSlots()) {
      packed_blocks.push_back(merged.packedIndex(slot));
      block_marks.push_back(merged.marks(slot).data());
    }
  }

  std::vector<map::OccupancyBlock*> blocks(packed_blocks.size());
  for (size_t i = 0; i < packed_blocks.size(); ++i) {
    blocks[i] = &map->getOrCreateBlock(map::unpackBlock(packed_blocks[i]));
  }
  const uint64_t stamp = map->beginWrite();
  std::atomic<size_t> voxels_free{0}, voxels_occupied{0};
  forRange(blocks.size(), 16, parallel, [&](size_t begin, size_t end) {
    size_t n_free = 0, n_occ = 0;
    for (size_t i = begin; i < end; ++i) {
      // Marks are bit sets: kOccupiedBit (a hit) wins, kFreeBit alone is a miss; the map
      // keeps the block's summary and generation.
      const map::OccupancyMap::BlockUpdateResult r = map->applyUpdates(*blocks[i], block_marks[i], stamp);
      n_free += static_cast<size_t>(r.misses);
      n_occ += static_cast<size_t>(r.hits);
      if (dense) window.clearBlock(local_blocks[i]);
    }
    voxels_free += n_free;
    voxels_occupied += n_occ;
  });
  if (dense) window.markClean();
  last_touched_ = std::move(packed_blocks);
  stats.voxels_free = voxels_free;
  stats.voxels_occupied = voxels_occupied;
  stats.blocks_touched = blocks.size();
  return stats;
}

}  // namespace pose::raycast
