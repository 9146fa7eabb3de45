#pragma once
// Template bodies of OccupancyMap; included at the end of occupancy_map.hpp.
#include <algorithm>

namespace pose::map {

template <typename Fn>
void OccupancyMap::forEachVoxelInBox(const AlignedBox3d& box_W, Fn&& fn) const {
  VoxelKey lo, hi;
  if (!keyRangeOfBox(box_W, &lo, &hi)) return;
  ConstAccessor accessor(*this);
  VoxelKey key;
  for (key.z() = lo.z(); key.z() <= hi.z(); ++key.z())
    for (key.y() = lo.y(); key.y() <= hi.y(); ++key.y())
      for (key.x() = lo.x(); key.x() <= hi.x(); ++key.x())
        fn(static_cast<const VoxelKey&>(key), stateOf(accessor.rawLogOdds(key)));
}

template <typename Fn>
void OccupancyMap::forEachKnownVoxel(Fn&& fn) const {
  for (const BlockIndex& index : sortedBlockIndices()) {
    const OccupancyBlock& block = *blocks_.find(packBlock(index))->second;
    for (int i = 0; i < kVoxelsPerBlock; ++i) {
      if (block.log_odds_[i] != kUnknownLogOdds) fn(map::keyOf(index, i), block.log_odds_[i]);
    }
  }
}

}  // namespace pose::map
