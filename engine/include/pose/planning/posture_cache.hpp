#pragma once
/// Posture gain grids (eq. 4) of semantic candidates across planning cycles: candidates
/// persist while the map around them barely changes, so a candidate's grid is kept with the
/// generations of the map blocks its rays can cross (the box it looks into and the way from
/// its sensor there) and reused while none of them changed. Candidates of one object that
/// miss share one inflated box and one region grid (evaluatePostureGrid). Exact: a cached
/// grid equals a cold evaluation.
///
/// Not thread-safe. At most `max_entries` candidates, the least recently used dropped first.
#include <list>
#include <span>
#include <vector>

#include "pose/planning/posture.hpp"

namespace pose::planning {

class PostureGridCache {
 public:
  /// Throws InvalidArgument for bad options (as evaluatePostureGrid).
  explicit PostureGridCache(const PostureGridOptions& options, size_t max_entries = 1024);

  /// evaluatePostureGrid(map, queries, options()), reusing the grid of every query seen
  /// before whose blocks are unchanged.
  std::vector<PostureGains> evaluate(const map::OccupancyMap& map, std::span<const PostureQuery> queries);

  const PostureGridOptions& options() const { return options_; }
  size_t hits() const { return hits_; }
  size_t misses() const { return misses_; }
  size_t size() const { return entries_.size(); }
  void clear() { entries_.clear(); }

 private:
  struct Entry {
    PostureQuery query;
    double resolution_m = 0.0;
    map::BlockIndex lo, hi;              ///< blocks its walks can cross
    std::vector<uint64_t> generations;   ///< of those blocks, x fastest
    PostureGains gains;
  };
  bool current(const map::OccupancyMap& map, const Entry& e) const;
  void footprint(const map::OccupancyMap& map, const PostureQuery& q, Entry* e) const;

  PostureGridOptions options_;
  size_t max_entries_;
  std::list<Entry> entries_;  // most recently used first
  size_t hits_ = 0, misses_ = 0;
};

}  // namespace pose::planning
