#pragma once
/// collectUnknownReached for ray bundles cast again and again from the same origins (the
/// exploration gain g(n) of a lattice square, re-evaluated as the map grows): per origin it
/// keeps what each ray found and the generations of the map blocks the ray entered up to
/// where it stopped. A later call re-walks only the rays that entered a block whose
/// generation changed since — a map change elsewhere cannot alter what they found — and
/// returns exactly what collectUnknownReached returns.
///
/// Not thread-safe. Memory: per origin, a ray's keys (8 bytes each) and blocks (16 bytes
/// each); at most `max_origins` origins, the least recently used dropped first.
#include <cstdint>
#include <list>
#include <optional>
#include <span>
#include <vector>

#include "pose/map/occupancy_map.hpp"
#include "pose/raycast/ray_queries.hpp"

namespace pose::raycast {

class UnknownReachCache {
 public:
  explicit UnknownReachCache(size_t max_origins = 256);

  /// collectUnknownReached(map, origin_W, directions_W, options) (sorted packed keys), from
  /// the cached rays where their blocks are unchanged. Throws like collectUnknownReached.
  std::vector<uint64_t> collect(const map::OccupancyMap& map, const Vector3d& origin_W,
                                std::span<const Vector3d> directions_W, const UnknownCountOptions& options);

  struct Stats {
    size_t calls = 0;
    size_t cold = 0;         ///< calls with no usable entry (every ray walked)
    size_t rays_reused = 0;  ///< rays whose blocks were all unchanged
    size_t rays_walked = 0;
  };
  const Stats& stats() const { return stats_; }
  size_t size() const { return entries_.size(); }
  void clear() { entries_.clear(); }

 private:
  struct Ray {
    std::vector<uint64_t> keys;                         ///< packed keys it reached (counted)
    std::vector<std::pair<uint64_t, uint64_t>> blocks;  ///< (packed block, generation) entered
    bool walked = false;
  };
  struct Entry {
    Vector3d origin_W;
    std::vector<Vector3d> directions_W;
    double max_range_m = 0.0;
    std::optional<AlignedBox3d> region_W;
    double resolution_m = 0.0;
    std::vector<Ray> rays;
  };
  Entry* find(const map::OccupancyMap& map, const Vector3d& origin_W, std::span<const Vector3d> directions_W,
              const UnknownCountOptions& options);

  size_t max_origins_;
  std::list<Entry> entries_;  // most recently used first
  Stats stats_;
};

}  // namespace pose::raycast
