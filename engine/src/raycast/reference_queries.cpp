// The plain voxel-by-voxel ray queries (the code the two-level walk replaced), kept as the
// reference that tests and benchmarks compare against.
#include "pose/raycast/reference_queries.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "pose/core/error.hpp"
#include "pose/raycast/internal/voxel_marks.hpp"
#include "pose/raycast/ray_walker.hpp"

namespace pose::raycast::reference {
namespace {

Vector3d clampedEnd(const map::OccupancyMap& map, const Vector3d& origin, const Vector3d& dir, double length) {
  Vector3d end = origin + dir * length;
  map::VoxelKey key;
  while (!map.tryKeyOf(end, &key) && length > 0.0) {
    length *= 0.5;
    end = origin + dir * length;
  }
  return end;
}

}  // namespace

RayCastResult castRay(const map::OccupancyMap& map, const Vector3d& origin_W, const Vector3d& direction_W,
                      double max_range_m, UnknownPolicy policy) {
  if (!origin_W.allFinite()) throw InvalidArgument("castRay: origin is not finite");
  (void)map.keyOf(origin_W);
  const double norm = direction_W.norm();
  if (!(std::isfinite(norm) && norm > 0.0)) throw InvalidArgument("castRay: direction must be finite and non-zero");
  requireArgument(max_range_m > 0.0 && std::isfinite(max_range_m), "castRay", "max_range_m", max_range_m,
                  "must be finite and > 0");
  const Vector3d dir = direction_W / norm;
  const Vector3d end = clampedEnd(map, origin_W, dir, max_range_m);
  RayWalker walker(origin_W, end, 1.0 / map.resolution());
  map::OccupancyMap::ConstAccessor accessor(map);
  map::VoxelKey key;
  RayCastResult result;
  const double length = (end - origin_W).norm();
  while (walker.step(&key)) {
    const map::VoxelState s = accessor.state(key);
    const bool stop = s == map::VoxelState::kOccupied || (s == map::VoxelState::kUnknown && policy == UnknownPolicy::kStop);
    if (!stop) continue;
    result.outcome = s == map::VoxelState::kOccupied ? RayCastResult::Outcome::kOccupied : RayCastResult::Outcome::kUnknown;
    result.key = key;
    result.distance_m = walker.entryParameter() * length;
    return result;
  }
  return result;
}

std::vector<RayCastResult> castRays(const map::OccupancyMap& map, std::span<const Vector3d> origins_W,
                                    std::span<const Vector3d> directions_W, double max_range_m, UnknownPolicy policy,
                                    bool parallel) {
  if (origins_W.size() != directions_W.size()) throw InvalidArgument("castRays: origins and directions differ in count");
  std::vector<RayCastResult> out(origins_W.size());
  auto cast = [&](size_t i) { out[i] = reference::castRay(map, origins_W[i], directions_W[i], max_range_m, policy); };
  if (parallel) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, out.size(), 256), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) cast(i);
    });
  } else {
    for (size_t i = 0; i < out.size(); ++i) cast(i);
  }
  return out;
}

std::vector<uint64_t> collectUnknownReached(const map::OccupancyMap& map, const Vector3d& origin_W,
                                            std::span<const Vector3d> directions_W,
                                            const UnknownCountOptions& options) {
  internal::VoxelMarks marks;
  map::OccupancyMap::ConstAccessor accessor(map);
  for (const Vector3d& dir : directions_W) {
    double t0 = 0.0, t1 = options.max_range_m;
    if (options.region_W && !clipRayToBox(origin_W, dir, *options.region_W, &t0, &t1)) continue;
    RayWalker walker(origin_W, clampedEnd(map, origin_W, dir, t1), 1.0 / map.resolution());
    map::VoxelKey key;
    while (walker.step(&key)) {
      const map::VoxelState s = accessor.state(key);
      if (s == map::VoxelState::kOccupied) break;
      if (s != map::VoxelState::kUnknown) continue;
      if (options.region_W && !options.region_W->contains(map.centerOf(key))) continue;
      marks.testAndSet(key);
    }
  }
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

}  // namespace pose::raycast::reference
