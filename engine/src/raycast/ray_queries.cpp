#include "pose/raycast/ray_queries.hpp"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pose/core/error.hpp"
#include "pose/raycast/block_walk.hpp"
#include "pose/raycast/internal/key_bitset.hpp"
#include "pose/raycast/internal/voxel_marks.hpp"
#include "raycast/internal/bundle_walk.hpp"
#include "raycast/internal/unknown_walk.hpp"

namespace pose::raycast {
namespace {

using internal::clampedEnd;
using internal::CountWindow;
using internal::countWindow;
using internal::unknownWalkEnd;
using internal::walkUnknown;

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

void requireDirection(const Vector3d& direction_W, const std::string& what) {
  const double norm = direction_W.norm();
  if (!(std::isfinite(norm) && norm > 0.0)) throw InvalidArgument(what + ": direction must be finite and non-zero");
}

/// castRay after validation: a two-level walk that crosses every block whose summary says
/// the ray cannot stop in it (no occupied voxel; for kStop also no unknown one).
RayCastResult castValidRay(MapBlocks& blocks, const Vector3d& origin_W, const Vector3d& direction_W,
                           double max_range_m, UnknownPolicy policy) {
  const map::OccupancyMap& map = blocks.map();
  const Vector3d dir = direction_W / direction_W.norm();
  const Vector3d end = clampedEnd(map, origin_W, dir, max_range_m);
  RayWalker walker(origin_W, end, 1.0 / map.resolution());
  const bool stop_unknown = policy == UnknownPolicy::kStop;
  const int16_t occupied_raw = map.occupiedThresholdRaw();
  RayCastResult result;
  auto decide = [&](const map::OccupancyBlock* block, const map::BlockIndex&) {
    if (block == nullptr) return stop_unknown ? BlockAction::kVisit : BlockAction::kCross;
    const map::BlockSummary& s = block->summary();
    const bool may_stop = s.hasOccupied() || (stop_unknown && s.hasUnknown());
    return may_stop ? BlockAction::kVisit : BlockAction::kCross;
  };
  auto visit = [&](const map::VoxelKey& key, int16_t raw) {
    const bool unknown = raw == map::kUnknownLogOdds;
    if (raw < occupied_raw && !(unknown && stop_unknown)) return true;
    result.outcome = unknown ? RayCastResult::Outcome::kUnknown : RayCastResult::Outcome::kOccupied;
    result.key = key;
    result.distance_m = walker.entryParameter() * (end - origin_W).norm();
    return false;
  };
  walkTwoLevel(walker, blocks, decide, visit);
  return result;
}

}  // namespace

RayCastResult castRay(const map::OccupancyMap& map, const Vector3d& origin_W,
                      const Vector3d& direction_W, double max_range_m, UnknownPolicy policy) {
  requireOrigin(map, origin_W, "castRay");
  requireDirection(direction_W, "castRay");
  requireArgument(max_range_m > 0.0 && std::isfinite(max_range_m), "castRay", "max_range_m",
                  max_range_m, "must be finite and > 0");
  MapBlocks blocks(map);
  return castValidRay(blocks, origin_W, direction_W, max_range_m, policy);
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
  // Validate every ray first, so that a bad one is named and nothing half-done is returned
  // (the message is only built for a bad ray).
  for (size_t i = 0; i < origins_W.size(); ++i) {
    map::VoxelKey key;
    const double norm = directions_W[i].norm();
    if (map.tryKeyOf(origins_W[i], &key) && std::isfinite(norm) && norm > 0.0) continue;
    const std::string what = "castRays: ray " + std::to_string(i);
    requireOrigin(map, origins_W[i], what.c_str());
    requireDirection(directions_W[i], what);
  }
  std::vector<RayCastResult> out;
  {
    // The SIMD path takes the same ends and lengths as castValidRay computes.
    std::vector<Vector3d> ends(origins_W.size());
    std::vector<double> lengths(origins_W.size());
    for (size_t i = 0; i < origins_W.size(); ++i) {
      const Vector3d dir = directions_W[i] / directions_W[i].norm();
      ends[i] = clampedEnd(map, origins_W[i], dir, max_range_m);
      lengths[i] = (ends[i] - origins_W[i]).norm();
    }
    if (internal::castRaysSimd(map, origins_W, ends, lengths, policy, parallel, &out)) return out;
  }
  out.resize(origins_W.size());
  auto cast = [&](size_t begin, size_t end) {
    MapBlocks blocks(map);
    for (size_t i = begin; i < end; ++i) {
      out[i] = castValidRay(blocks, origins_W[i], directions_W[i], max_range_m, policy);
    }
  };
  if (parallel) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, out.size(), 256),
                      [&](const tbb::blocked_range<size_t>& r) { cast(r.begin(), r.end()); });
  } else {
    cast(0, out.size());
  }
  return out;
}

namespace {

void requireUnknownQuery(const map::OccupancyMap& map, const Vector3d& origin_W, const UnknownCountOptions& options,
                         const char* what) {
  requireOrigin(map, origin_W, what);
  requireArgument(options.max_range_m > 0.0 && std::isfinite(options.max_range_m), "UnknownCountOptions",
                  "max_range_m", options.max_range_m, "must be finite and > 0");
}

/// Windows larger than this (16 MiB of bits) fall back to sparse block marks.
constexpr size_t kMaxWindowBits = size_t{1} << 27;

size_t countMarks(const internal::VoxelMarks& marks) {
  size_t n = 0;
  for (size_t i = 0; i < marks.numBlocks(); ++i) {
    for (uint8_t m : marks.marks(i)) n += m != 0;
  }
  return n;
}

/// The SIMD path of the unknown counts: the bundle's unknown voxels in the window before
/// each ray's first occupied one, then the exact region test; false when it does not apply.
template <typename Mark>
bool markUnknownSimd(const map::OccupancyMap& map, const Vector3d& origin_W, std::span<const Vector3d> directions_W,
                     const UnknownCountOptions& o, const CountWindow& window, Mark&& mark) {
  std::vector<Vector3d> ends;
  ends.reserve(directions_W.size());
  for (const Vector3d& d : directions_W) {
    Vector3d end_W;
    if (unknownWalkEnd(map, origin_W, d, o, &end_W)) ends.push_back(end_W);
  }
  thread_local std::vector<uint64_t> found;  // reused: the planner asks many times per cycle
  if (!internal::unknownReachedSimd(map, origin_W, ends, window.lo, window.hi, &found)) return false;
  // Keys strictly inside the region's key range pass the centre test without computing it.
  map::VoxelKey inner_lo = window.lo, inner_hi = window.hi;
  if (o.region_W && map.keyRangeOfBox(*o.region_W, &inner_lo, &inner_hi)) {
    inner_lo += map::VoxelKey::Ones();
    inner_hi -= map::VoxelKey::Ones();
  }
  constexpr uint64_t kMask = (uint64_t{1} << 21) - 1;
  for (const uint64_t p : found) {
    const map::VoxelKey k(window.lo.x() + static_cast<int>(p & kMask), window.lo.y() + static_cast<int>((p >> 21) & kMask),
                          window.lo.z() + static_cast<int>(p >> 42));
    const bool inner = (k.array() >= inner_lo.array()).all() && (k.array() <= inner_hi.array()).all();
    if (inner || !o.region_W || o.region_W->contains(map.centerOf(k))) mark(k);
  }
  return true;
}

/// Runs body(begin, end) over the directions, on oneTBB workers or inline.
template <typename Body>
void forDirections(size_t n, bool parallel, Body&& body) {
  if (!parallel) {
    body(size_t{0}, n);
    return;
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 64),
                    [&](const tbb::blocked_range<size_t>& r) { body(r.begin(), r.end()); });
}

}  // namespace

std::vector<uint64_t> collectUnknownReached(const map::OccupancyMap& map, const Vector3d& origin_W,
                                            std::span<const Vector3d> directions_W,
                                            const UnknownCountOptions& options) {
  requireUnknownQuery(map, origin_W, options, "collectUnknownReached");
  const CountWindow window = countWindow(map, origin_W, options);
  std::vector<uint64_t> keys;
  if (window.empty) return keys;
  MapBlocks blocks(map);
  // Reused between calls: the planner asks this many times per cycle.
  thread_local internal::KeyBitset bits;
  if (bits.reset(window.lo, window.hi, kMaxWindowBits)) {
    auto mark = [&](const map::VoxelKey& k) { bits.set(k); };
    if (!markUnknownSimd(map, origin_W, directions_W, options, window, mark)) {
      for (const Vector3d& d : directions_W) walkUnknown(blocks, origin_W, d, options, window, mark);
    }
    bits.collectAndClear(&keys);  // ascending packed order by the bitset's layout
    return keys;
  }
  internal::VoxelMarks marks;
  for (const Vector3d& d : directions_W) {
    walkUnknown(blocks, origin_W, d, options, window, [&](const map::VoxelKey& k) { marks.testAndSet(k); });
  }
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
  const CountWindow window = countWindow(map, origin_W, options);
  if (window.empty) return 0;
  internal::KeyBitset bits;
  if (bits.reset(window.lo, window.hi, kMaxWindowBits)) {
    // The SIMD path walks the bundle on one thread (fast enough; the count is the same).
    if (markUnknownSimd(map, origin_W, directions_W, options, window, [&](const map::VoxelKey& k) { bits.set(k); })) {
      return bits.countAndClear();
    }
    forDirections(directions_W.size(), options.parallel, [&](size_t begin, size_t end) {
      MapBlocks blocks(map);
      for (size_t i = begin; i < end; ++i) {
        walkUnknown(blocks, origin_W, directions_W[i], options, window,
                    [&](const map::VoxelKey& k) { options.parallel ? bits.setAtomic(k) : bits.set(k); });
      }
    });
    return bits.countAndClear();
  }
  tbb::enumerable_thread_specific<internal::VoxelMarks> per_thread;
  forDirections(directions_W.size(), options.parallel, [&](size_t begin, size_t end) {
    MapBlocks blocks(map);
    internal::VoxelMarks& marks = per_thread.local();
    for (size_t i = begin; i < end; ++i) {
      walkUnknown(blocks, origin_W, directions_W[i], options, window, [&](const map::VoxelKey& k) { marks.testAndSet(k); });
    }
  });
  internal::VoxelMarks merged;
  for (const auto& m : per_thread) merged.mergeFrom(m);
  return countMarks(merged);
}

}  // namespace pose::raycast
