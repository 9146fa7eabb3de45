#include "pose/raycast/reach_cache.hpp"

#include <tsl/robin_map.h>

#include <algorithm>

#include "pose/core/error.hpp"
#include "pose/raycast/internal/key_bitset.hpp"
#include "raycast/internal/unknown_walk.hpp"

namespace pose::raycast {
namespace {

bool sameRegion(const std::optional<AlignedBox3d>& a, const std::optional<AlignedBox3d>& b) {
  if (a.has_value() != b.has_value()) return false;
  return !a || (a->min() == b->min() && a->max() == b->max());
}

}  // namespace

UnknownReachCache::UnknownReachCache(size_t max_origins) : max_origins_(max_origins) {
  requireArgument(max_origins > 0, "UnknownReachCache", "max_origins", 0.0, "must be > 0");
}

UnknownReachCache::Entry* UnknownReachCache::find(const map::OccupancyMap& map, const Vector3d& origin_W,
                                                  std::span<const Vector3d> directions_W,
                                                  const UnknownCountOptions& o) {
  for (auto it = entries_.begin(); it != entries_.end(); ++it) {
    if (it->origin_W != origin_W || it->max_range_m != o.max_range_m || it->resolution_m != map.resolution() ||
        !sameRegion(it->region_W, o.region_W) || it->directions_W.size() != directions_W.size() ||
        !std::equal(directions_W.begin(), directions_W.end(), it->directions_W.begin())) {
      continue;
    }
    entries_.splice(entries_.begin(), entries_, it);  // most recently used first
    return &entries_.front();
  }
  return nullptr;
}

std::vector<uint64_t> UnknownReachCache::collect(const map::OccupancyMap& map, const Vector3d& origin_W,
                                                 std::span<const Vector3d> directions_W,
                                                 const UnknownCountOptions& o) {
  // Validate and bound the query exactly as collectUnknownReached does.
  if (!origin_W.allFinite()) throw InvalidArgument("UnknownReachCache::collect: origin is not finite");
  (void)map.keyOf(origin_W);
  requireArgument(o.max_range_m > 0.0 && std::isfinite(o.max_range_m), "UnknownCountOptions", "max_range_m",
                  o.max_range_m, "must be finite and > 0");
  ++stats_.calls;
  const internal::CountWindow window = internal::countWindow(map, origin_W, o);
  if (window.empty) return {};
  Entry* e = find(map, origin_W, directions_W, o);
  if (e == nullptr) {
    ++stats_.cold;
    if (entries_.size() >= max_origins_) entries_.pop_back();
    entries_.push_front(Entry{origin_W, std::vector<Vector3d>(directions_W.begin(), directions_W.end()),
                              o.max_range_m, o.region_W, map.resolution(), std::vector<Ray>(directions_W.size())});
    e = &entries_.front();
  }
  // Which blocks changed since the rays were walked: each looked up once per call.
  tsl::robin_map<uint64_t, bool, map::PackedBlockHash> changed;
  auto blockChanged = [&](uint64_t packed, uint64_t generation) {
    auto [it, fresh] = changed.try_emplace(packed, false);
    if (fresh) it.value() = map.generationOf(map::unpackBlock(packed)) != generation;
    return it->second;
  };
  MapBlocks blocks(map);
  for (size_t i = 0; i < e->rays.size(); ++i) {
    Ray& r = e->rays[i];
    const bool dirty = !r.walked || std::any_of(r.blocks.begin(), r.blocks.end(), [&](const auto& b) {
      return blockChanged(b.first, b.second);
    });
    if (!dirty) {
      ++stats_.rays_reused;
      continue;
    }
    ++stats_.rays_walked;
    r.keys.clear();
    r.blocks.clear();
    r.walked = true;
    internal::walkUnknown(
        blocks, origin_W, directions_W[i], o, window, [&](const map::VoxelKey& k) { r.keys.push_back(map::packVoxelKey(k)); },
        [&](const map::OccupancyBlock* block, const map::BlockIndex& b) {
          r.blocks.emplace_back(map::packBlock(b), block != nullptr ? block->generation() : 0);
        });
  }
  // The union, in ascending packed order (the bitset's layout), as collectUnknownReached.
  std::vector<uint64_t> keys;
  thread_local internal::KeyBitset bits;
  if (bits.reset(window.lo, window.hi, size_t{1} << 27)) {
    for (const Ray& r : e->rays)
      for (uint64_t k : r.keys) bits.set(map::unpackVoxelKey(k));
    bits.collectAndClear(&keys);
    return keys;
  }
  for (const Ray& r : e->rays) keys.insert(keys.end(), r.keys.begin(), r.keys.end());
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  return keys;
}

}  // namespace pose::raycast
