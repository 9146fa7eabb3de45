#include "pose/raycast/ray_queries.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pose/core/error.hpp"
#include "pose/raycast/internal/voxel_marks.hpp"
#include "pose/raycast/ray_walker.hpp"

namespace pose::raycast {
namespace {

void requireOrigin(const map::OccupancyMap& map, const Vector3d& origin_W, const char* what) {
  if (!origin_W.allFinite()) {
    std::ostringstream os;
    os << what << ": origin (" << origin_W.transpose() << ") is not finite";
    throw InvalidArgument(os.str());
  }
  (void)map.keyOf(origin_W);  // throws OutOfRange naming the point
}

}  // namespace

bool clipRayToBox(const Vector3d& origin, const Vector3d& dir, const AlignedBox3d& box, double* t0, double* t1) {
  for (int i = 0; i < 3; ++i) {
    if (dir[i] == 0.0) {
      if (origin[i] < box.min()[i] || origin[i] > box.max()[i]) return false;
      continue;
    }
    double a = (box.min()[i] - origin[i]) / dir[i];
    double b = (box.max()[i] - origin[i]) / dir[i];
    if (a > b) std::swap(a, b);
    *t0 = std::max(*t0, a);
    *t1 = std::min(*t1, b);
    if (*t0 > *t1) return false;
  }
  return true;
}

namespace {

/// Cuts `end` so that the key stays in range (rays near the edge of the key space).
Vector3d clampedEnd(const map::OccupancyMap& map, const Vector3d& origin, const Vector3d& dir,
                    double length) {
  Vector3d end = origin + dir * length;
  map::VoxelKey key;
  while (!map.tryKeyOf(end, &key) && length > 0.0) {
    length *= 0.5;
    end = origin + dir * length;
  }
  return end;
}

}  // namespace

RayCastResult castRay(const map::OccupancyMap& map, const Vector3d& origin_W,
                      const Vector3d& direction_W, double max_range_m, UnknownPolicy policy) {
  requireOrigin(map, origin_W, "castRay");
  const double norm = direction_W.norm();
  if (!(std::isfinite(norm) && norm > 0.0)) {
    throw InvalidArgument("castRay: direction must be finite and non-zero");
  }
  requireArgument(max_range_m > 0.0 && std::isfinite(max_range_m), "castRay", "max_range_m",
                  max_range_m, "must be finite and > 0");
  const Vector3d dir = direction_W / norm;
  const Vector3d end = clampedEnd(map, origin_W, dir, max_range_m);
  RayWalker walker(origin_W, end, 1.0 / map.resolution());
  map::OccupancyMap::ConstAccessor accessor(map);
  map::VoxelKey key;
  RayCastResult result;
  const double length = (end - origin_W).norm();
  while (walker.step(&key)) {
    const map::VoxelState s = accessor.state(key);
    const bool stop = s == map::VoxelState::kOccupied ||
                      (s == map::VoxelState::kUnknown && policy == UnknownPolicy::kStop);
    if (!stop) continue;
    result.outcome = s == map::VoxelState::kOccupied ? RayCastResult::Outcome::kOccupied
                                                     : RayCastResult::Outcome::kUnknown;
    result.key = key;
    result.distance_m = walker.entryParameter() * length;
    return result;
  }
  return result;
}

std::vector<RayCastResult> castRays(const map::OccupancyMap& map, std::span<const Vector3d> origins_W,
                                    std::span<const Vector3d> directions_W, double max_range_m, UnknownPolicy policy,
                                    bool parallel) {
  if (origins_W.size() != directions_W.size()) {
    throw InvalidArgument("castRays: " + std::to_string(origins_W.size()) + " origins but " +
                          std::to_string(directions_W.size()) + " directions");
  }
  requireArgument(max_range_m > 0.0 && std::isfinite(max_range_m), "castRays", "max_range_m", max_range_m,
                  "must be finite and > 0");
  // Validate every ray first, so that a bad one is named and nothing half-done is returned.
  for (size_t i = 0; i < origins_W.size(); ++i) {
    const std::string what = "castRays: ray " + std::to_string(i);
    requireOrigin(map, origins_W[i], what.c_str());
    const double norm = directions_W[i].norm();
    if (!(std::isfinite(norm) && norm > 0.0)) throw InvalidArgument(what + ": direction must be finite and non-zero");
  }
  std::vector<RayCastResult> out(origins_W.size());
  auto cast = [&](size_t i) { out[i] = castRay(map, origins_W[i], directions_W[i], max_range_m, policy); };
  if (parallel) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, out.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) cast(i);
    });
  } else {
    for (size_t i = 0; i < out.size(); ++i) cast(i);
  }
  return out;
}

namespace {

/// Walks one ray of an unknown-count query, marking the unknown voxels it reaches.
void walkUnknown(const map::OccupancyMap& map, const Vector3d& origin_W, const Vector3d& dir,
                 const UnknownCountOptions& options, map::OccupancyMap::ConstAccessor& accessor,
                 internal::VoxelMarks& marks) {
  double t0 = 0.0, t1 = options.max_range_m;
  if (options.region_W && !clipRayToBox(origin_W, dir, *options.region_W, &t0, &t1)) return;
  RayWalker walker(origin_W, clampedEnd(map, origin_W, dir, t1), 1.0 / map.resolution());
  map::VoxelKey key;
  while (walker.step(&key)) {
    const map::VoxelState s = accessor.state(key);
    if (s == map::VoxelState::kOccupied) return;
    if (s != map::VoxelState::kUnknown) continue;
    if (options.region_W && !options.region_W->contains(map.centerOf(key))) continue;
    marks.testAndSet(key);
  }
}

void requireUnknownQuery(const map::OccupancyMap& map, const Vector3d& origin_W, const UnknownCountOptions& options,
                         const char* what) {
  requireOrigin(map, origin_W, what);
  requireArgument(options.max_range_m > 0.0 && std::isfinite(options.max_range_m), "UnknownCountOptions",
                  "max_range_m", options.max_range_m, "must be finite and > 0");
}

}  // namespace

std::vector<uint64_t> collectUnknownReached(const map::OccupancyMap& map, const Vector3d& origin_W,
                                            std::span<const Vector3d> directions_W,
                                            const UnknownCountOptions& options) {
  requireUnknownQuery(map, origin_W, options, "collectUnknownReached");
  // Reused between calls: the planner asks this many times per cycle.
  thread_local internal::VoxelMarks marks;
  marks.clear();
  map::OccupancyMap::ConstAccessor accessor(map);
  for (const Vector3d& d : directions_W) walkUnknown(map, origin_W, d, options, accessor, marks);
  std::vector<uint64_t> keys;
  for (size_t i = 0; i < marks.numBlocks(); ++i) {
    const map::BlockIndex b = map::unpackBlock(marks.packedIndex(i));
    const auto& m = marks.marks(i);
    for (int v = 0; v < map::kVoxelsPerBlock; ++v) {
      if (m[static_cast<size_t>(v)] != 0) keys.push_back(map::packVoxelKey(map::keyOf(b, v)));
    }
  }
  std::sort(keys.begin(), keys.end());
  return keys;
}

size_t countUnknownReached(const map::OccupancyMap& map, const Vector3d& origin_W,
                           std::span<const Vector3d> directions_W,
                           const UnknownCountOptions& options) {
  requireUnknownQuery(map, origin_W, options, "countUnknownReached");

  auto walk = [&](const Vector3d& dir, map::OccupancyMap::ConstAccessor& accessor,
                  internal::VoxelMarks& marks) { walkUnknown(map, origin_W, dir, options, accessor, marks); };

  auto countMarks = [](const internal::VoxelMarks& marks) {
    size_t n = 0;
    for (size_t i = 0; i < marks.numBlocks(); ++i) {
      for (uint8_t m : marks.marks(i)) n += m != 0;
    }
    return n;
  };

  if (!options.parallel) {
    internal::VoxelMarks marks;
    map::OccupancyMap::ConstAccessor accessor(map);
    for (const Vector3d& d : directions_W) walk(d, accessor, marks);
    return countMarks(marks);
  }
  tbb::enumerable_thread_specific<internal::VoxelMarks> per_thread;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, directions_W.size(), 256),
                    [&](const tbb::blocked_range<size_t>& r) {
                      internal::VoxelMarks& marks = per_thread.local();
                      map::OccupancyMap::ConstAccessor accessor(map);
                      for (size_t i = r.begin(); i != r.end(); ++i) {
                        walk(directions_W[i], accessor, marks);
                      }
                    });
  internal::VoxelMarks merged;
  for (const auto& m : per_thread) merged.mergeFrom(m);
  return countMarks(merged);
}

}  // namespace pose::raycast
