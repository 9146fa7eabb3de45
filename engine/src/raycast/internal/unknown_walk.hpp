#pragma once
// The walk of the unknown-voxel queries (collectUnknownReached, countUnknownReached and the
// per-ray cache), shared by ray_queries.cpp and reach_cache.cpp.
#include <algorithm>
#include <cmath>

#include "pose/raycast/block_walk.hpp"
#include "pose/raycast/ray_queries.hpp"

namespace pose::raycast::internal {

/// Cuts `end` so that the key stays in range (rays near the edge of the key space).
inline Vector3d clampedEnd(const map::OccupancyMap& map, const Vector3d& origin, const Vector3d& dir, double length) {
  Vector3d end = origin + dir * length;
  map::VoxelKey key;
  while (!map.tryKeyOf(end, &key) && length > 0.0) {
    length *= 0.5;
    end = origin + dir * length;
  }
  return end;
}

/// The default block hook: nothing.
struct NoBlockHook {
  void operator()(const map::OccupancyBlock*, const map::BlockIndex&) const {}
};

/// Voxels an unknown-count query can count: within reach of the origin and, with a region,
/// within one voxel of the region's key range (the exact test is on voxel centres).
struct CountWindow {
  map::VoxelKey lo, hi;
  bool empty = false;
};

inline CountWindow countWindow(const map::OccupancyMap& map, const Vector3d& origin_W, const UnknownCountOptions& o) {
  CountWindow w;
  const map::VoxelKey origin = map.keyOf(origin_W);
  const double reach = std::min(std::ceil(o.max_range_m / map.resolution()) + 2.0, 2.0 * map::kMaxKeyAbs);
  const map::VoxelKey ext = map::VoxelKey::Constant(static_cast<int>(reach));
  w.lo = (origin - ext).cwiseMax(map::VoxelKey::Constant(-map::kMaxKeyAbs));
  w.hi = (origin + ext).cwiseMin(map::VoxelKey::Constant(map::kMaxKeyAbs - 1));
  if (o.region_W) {
    map::VoxelKey rlo, rhi;
    if (!map.keyRangeOfBox(*o.region_W, &rlo, &rhi)) {
      w.empty = true;
      return w;
    }
    w.lo = w.lo.cwiseMax(rlo - map::VoxelKey::Ones());
    w.hi = w.hi.cwiseMin(rhi + map::VoxelKey::Ones());
  }
  w.empty = (w.lo.array() > w.hi.array()).any();
  return w;
}

/// Where a ray of an unknown-count query ends: at max_range_m, cut where it leaves the
/// region; false when it misses the region.
inline bool unknownWalkEnd(const map::OccupancyMap& map, const Vector3d& origin_W, const Vector3d& dir,
                    const UnknownCountOptions& o, Vector3d* end_W) {
  double t0 = 0.0, t1 = o.max_range_m;
  if (o.region_W && !clipRayToBox(origin_W, dir, *o.region_W, &t0, &t1)) return false;
  *end_W = clampedEnd(map, origin_W, dir, t1);
  return true;
}

/// Walks one ray of an unknown-count query: stops at the first occupied voxel and calls
/// mark(key) for every unknown voxel before it that counts (centre inside the region).
/// Blocks without occupied voxels are crossed when they hold no unknown voxel or lie
/// outside the window. on_block(block, index) is called for every block the walk enters,
/// up to the one where it stops (what the result depends on).
template <typename Mark, typename OnBlock = NoBlockHook>
void walkUnknown(MapBlocks& blocks, const Vector3d& origin_W, const Vector3d& dir, const UnknownCountOptions& o,
                 const CountWindow& window, Mark&& mark, OnBlock&& on_block = {}) {
  const map::OccupancyMap& map = blocks.map();
  Vector3d end_W;
  if (!unknownWalkEnd(map, origin_W, dir, o, &end_W)) return;
  RayWalker walker(origin_W, end_W, 1.0 / map.resolution());
  const int16_t occupied_raw = map.occupiedThresholdRaw();
  auto decide = [&](const map::OccupancyBlock* block, const map::BlockIndex& b) {
    on_block(block, b);
    const map::BlockSummary& s = block != nullptr ? block->summary() : map::kUnallocatedSummary;
    if (s.hasOccupied()) return BlockAction::kVisit;
    if (!s.hasUnknown() || !blockOverlapsKeys(b, window.lo, window.hi)) return BlockAction::kCross;
    return BlockAction::kVisit;
  };
  auto visit = [&](const map::VoxelKey& key, int16_t raw) {
    if (raw >= occupied_raw) return false;
    if (raw == map::kUnknownLogOdds && (!o.region_W || o.region_W->contains(map.centerOf(key)))) mark(key);
    return true;
  };
  walkTwoLevel(walker, blocks, decide, visit);
}

}  // namespace pose::raycast::internal
