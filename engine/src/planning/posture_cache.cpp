#include "pose/planning/posture_cache.hpp"

#include "internal/posture_rays.hpp"
#include "pose/core/error.hpp"

namespace pose::planning {
namespace {

bool sameQuery(const PostureQuery& a, const PostureQuery& b) {
  return a.sensor_W == b.sensor_W && a.yaw_rad == b.yaw_rad && a.object_box_W.min() == b.object_box_W.min() &&
         a.object_box_W.max() == b.object_box_W.max();
}

}  // namespace

PostureGridCache::PostureGridCache(const PostureGridOptions& options, size_t max_entries)
    : options_(options), max_entries_(max_entries) {
  requireArgument(max_entries > 0, "PostureGridCache", "max_entries", 0.0, "must be > 0");
  map::OccupancyMap probe;
  const PostureQuery none;
  (void)evaluatePostureGrid(probe, {&none, 0}, options_);  // validates the options
}

void PostureGridCache::footprint(const map::OccupancyMap& map, const PostureQuery& q, Entry* e) const {
  e->resolution_m = map.resolution();
  e->generations.clear();
  const internal::BoxIndex box = internal::postureBox(map, q, options_);
  if (!box.valid) {
    e->lo = e->hi = map::BlockIndex::Zero();
    return;  // nothing to walk: the grid does not depend on the map
  }
  map::VoxelKey lo, hi;
  internal::postureWalkKeys(box, map.keyOf(q.sensor_W), &lo, &hi);
  e->lo = map::blockOf(lo);
  e->hi = map::blockOf(hi);
  map::BlockIndex b;
  for (b.z() = e->lo.z(); b.z() <= e->hi.z(); ++b.z())
    for (b.y() = e->lo.y(); b.y() <= e->hi.y(); ++b.y())
      for (b.x() = e->lo.x(); b.x() <= e->hi.x(); ++b.x()) e->generations.push_back(map.generationOf(b));
}

bool PostureGridCache::current(const map::OccupancyMap& map, const Entry& e) const {
  if (e.resolution_m != map.resolution()) return false;
  size_t i = 0;
  map::BlockIndex b;
  for (b.z() = e.lo.z(); b.z() <= e.hi.z() && i < e.generations.size(); ++b.z())
    for (b.y() = e.lo.y(); b.y() <= e.hi.y(); ++b.y())
      for (b.x() = e.lo.x(); b.x() <= e.hi.x(); ++b.x(), ++i) {
        if (map.generationOf(b) != e.generations[i]) return false;
      }
  return true;
}

std::vector<PostureGains> PostureGridCache::evaluate(const map::OccupancyMap& map,
                                                     std::span<const PostureQuery> queries) {
  std::vector<PostureGains> out(queries.size());
  std::vector<PostureQuery> missing;
  std::vector<size_t> missing_at;
  for (size_t i = 0; i < queries.size(); ++i) {
    auto it = std::find_if(entries_.begin(), entries_.end(), [&](const Entry& e) { return sameQuery(e.query, queries[i]); });
    if (it != entries_.end() && current(map, *it)) {
      entries_.splice(entries_.begin(), entries_, it);
      out[i] = entries_.front().gains;
      ++hits_;
      continue;
    }
    if (it != entries_.end()) entries_.erase(it);
    missing.push_back(queries[i]);
    missing_at.push_back(i);
  }
  if (missing.empty()) return out;
  misses_ += missing.size();
  // One call: the missing candidates of an object share its box and region grid.
  const std::vector<PostureGains> fresh = evaluatePostureGrid(map, missing, options_);
  for (size_t k = 0; k < missing.size(); ++k) {
    out[missing_at[k]] = fresh[k];
    Entry e;
    e.query = missing[k];
    e.gains = fresh[k];
    footprint(map, missing[k], &e);
    if (entries_.size() >= max_entries_) entries_.pop_back();
    entries_.push_front(std::move(e));
  }
  return out;
}

}  // namespace pose::planning
