#include "pose/raycast/scan_inserter.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <sstream>

#include "pose/core/error.hpp"
#include "pose/raycast/internal/voxel_marks.hpp"
#include "pose/raycast/ray_walker.hpp"

namespace pose::raycast {
namespace {

constexpr uint8_t kMarkFree = 1;
constexpr uint8_t kMarkOccupied = 2;  // larger: occupied wins when marks are merged by max

/// Per-thread counters merged after the parallel pass.
struct RayCounts {
  size_t endpoint = 0, truncated = 0, non_finite = 0, out_of_range = 0;
  void add(const RayCounts& o) {
    endpoint += o.endpoint;
    truncated += o.truncated;
    non_finite += o.non_finite;
    out_of_range += o.out_of_range;
  }
};

/// Marks the voxels of one ray. NOTE: free voxels exclude the endpoint voxel, also for cut
/// rays, exactly as OctoMap's computeRayKeys does.
void markRay(const map::OccupancyMap& map, const Vector3d& origin_W, const Vector3f& point,
             double max_range_m, internal::VoxelMarks* marks, RayCounts* counts) {
  const Vector3d p = point.cast<double>();
  if (!p.allFinite()) {
    ++counts->non_finite;
    return;
  }
  Vector3d end = p;
  const Vector3d delta = p - origin_W;
  const double length = delta.norm();
  const bool cut = length > max_range_m;
  if (cut) end = origin_W + delta * (max_range_m / length);
  map::VoxelKey end_key;
  if (!map.tryKeyOf(end, &end_key)) {
    ++counts->out_of_range;
    return;
  }
  RayWalker walker(origin_W, end, 1.0 / map.resolution());
  map::VoxelKey key = map::VoxelKey::Zero();
  for (int n = walker.numVoxels() - 1; n > 0; --n) {
    walker.step(&key);
    marks->raise(key, kMarkFree);
  }
  if (cut) {
    ++counts->truncated;
  } else {
    marks->raise(end_key, kMarkOccupied);
    ++counts->endpoint;
  }
}

}  // namespace

struct ScanInserter::Scratch {
  internal::VoxelMarks merged;
  tbb::enumerable_thread_specific<internal::VoxelMarks> per_thread;
  tbb::enumerable_thread_specific<RayCounts> per_thread_counts;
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
  (void)map->keyOf(origin_W);  // throws OutOfRange with the coordinates

  ScanInsertStats stats;
  stats.points_total = points_W.size();
  internal::VoxelMarks& merged = scratch_->merged;
  merged.clear();
  RayCounts counts;

  // Phase 1: collect marks (read-only on the map).
  if (options_.parallel) {
    for (auto& m : scratch_->per_thread) m.clear();
    for (auto& c : scratch_->per_thread_counts) c = RayCounts{};
    tbb::parallel_for(tbb::blocked_range<size_t>(0, points_W.size(), 1024),
                      [&](const tbb::blocked_range<size_t>& range) {
                        internal::VoxelMarks& marks = scratch_->per_thread.local();
                        RayCounts& local = scratch_->per_thread_counts.local();
                        for (size_t i = range.begin(); i != range.end(); ++i) {
                          markRay(*map, origin_W, points_W[i], options_.max_range_m, &marks,
                                  &local);
                        }
                      });
    for (const auto& m : scratch_->per_thread) merged.mergeFrom(m);
    for (const auto& c : scratch_->per_thread_counts) counts.add(c);
  } else {
    for (const Vector3f& p : points_W) {
      markRay(*map, origin_W, p, options_.max_range_m, &merged, &counts);
    }
  }
  stats.points_endpoint = counts.endpoint;
  stats.points_truncated = counts.truncated;
  stats.points_non_finite = counts.non_finite;
  stats.points_out_of_range = counts.out_of_range;

  // Phase 2: allocate blocks in sorted order (map layout independent of threads), then
  // apply each voxel's single update.
  const std::vector<size_t> order = merged.sortedSlots();
  std::vector<map::OccupancyBlock*> blocks(order.size());
  for (size_t i = 0; i < order.size(); ++i) {
    blocks[i] = &map->getOrCreateBlock(map::unpackBlock(merged.packedIndex(order[i])));
  }
  std::atomic<size_t> voxels_free{0}, voxels_occupied{0};
  auto apply = [&](size_t begin, size_t end) {
    size_t n_free = 0, n_occ = 0;
    for (size_t i = begin; i < end; ++i) {
      const auto& marks = merged.marks(order[i]);
      auto& log_odds = blocks[i]->log_odds;
      for (int v = 0; v < map::kVoxelsPerBlock; ++v) {
        if (marks[v] == 0) continue;
        const bool hit = marks[v] == kMarkOccupied;
        log_odds[v] = map->updatedValue(log_odds[v], hit);
        (hit ? n_occ : n_free) += 1;
      }
    }
    voxels_free += n_free;
    voxels_occupied += n_occ;
  };
  if (options_.parallel) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, order.size(), 64),
                      [&](const tbb::blocked_range<size_t>& r) { apply(r.begin(), r.end()); });
  } else {
    apply(0, order.size());
  }
  stats.voxels_free = voxels_free;
  stats.voxels_occupied = voxels_occupied;
  stats.blocks_touched = order.size();
  return stats;
}

}  // namespace pose::raycast
