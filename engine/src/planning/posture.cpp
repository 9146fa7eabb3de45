#include "pose/planning/posture.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include <tbb/parallel_for.h>

#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"
#include "pose/raycast/ray_queries.hpp"
#include "pose/raycast/ray_walker.hpp"
#include "internal/posture_rays.hpp"

namespace pose::planning {
namespace {

using internal::BoxIndex;

void validate(const PostureGridOptions& o) {
  if (o.pitches_rad.empty() || o.rolls_rad.empty()) throw InvalidArgument("PostureGridOptions: empty posture grid");
  requireArgument(o.azimuth_step_rad > 0, "PostureGridOptions", "azimuth_step_rad", o.azimuth_step_rad, "must be > 0");
  requireArgument(o.elevation_step_rad > 0, "PostureGridOptions", "elevation_step_rad", o.elevation_step_rad,
                  "must be > 0");
  requireArgument(o.range_m > 0, "PostureGridOptions", "range_m", o.range_m, "must be > 0");
  requireArgument(o.half_fov_rad > 0 && o.half_fov_rad <= kPi / 2, "PostureGridOptions", "half_fov_rad",
                  o.half_fov_rad, "must lie in (0, pi/2]");
  requireArgument(std::isfinite(o.box_inflation_m) && o.box_inflation_m >= 0, "PostureGridOptions",
                  "box_inflation_m", o.box_inflation_m, "must be finite and >= 0");
  requireArgument(std::isfinite(o.range_m), "PostureGridOptions", "range_m", o.range_m, "must be finite");
}

/// Parameter range of origin + t·dir inside box, within [0, t_max].
bool clip(const Vector3d& o, const Vector3d& d, const AlignedBox3d& b, double t_max, double* t0, double* t1) {
  *t0 = 0.0;
  *t1 = t_max;
  return raycast::clipRayToBox(o, d, b, t0, t1);
}

double maxTilt(const PostureGridOptions& o) {
  double m = 0.0;
  for (double p : o.pitches_rad)
    for (double r : o.rolls_rad) m = std::max(m, std::acos(std::clamp(std::cos(p) * std::cos(r), -1.0, 1.0)));
  return m;
}

/// The lattice window towards a box: azimuth steps k_lo..k_hi (from the corners, when the
/// sensor is outside the box's footprint; all around otherwise) and elevations -j_max..j_max.
struct LatticeWindow {
  int k_lo = 0, k_hi = 0, j_max = 0;
  LatticeWindow(const Vector3d& origin, const AlignedBox3d& box, const PostureGridOptions& o) {
    const double el_max = std::min(kPi / 2, o.half_fov_rad + maxTilt(o));
    j_max = static_cast<int>(std::floor(el_max / o.elevation_step_rad + 1e-9));
    const int n_az = static_cast<int>(std::lround(2.0 * kPi / o.azimuth_step_rad));
    k_lo = 0;
    k_hi = n_az - 1;
    const bool inside_xy = origin.x() >= box.min().x() && origin.x() <= box.max().x() &&
                           origin.y() >= box.min().y() && origin.y() <= box.max().y();
    if (!inside_xy) {
      const Vector3d c = box.center() - origin;
      const double a0 = std::atan2(c.y(), c.x());
      double lo = 0.0, hi = 0.0;
      for (int i = 0; i < 4; ++i) {
        const double x = (i & 1) ? box.max().x() : box.min().x(), y = (i & 2) ? box.max().y() : box.min().y();
        const double da = wrapAngle(std::atan2(y - origin.y(), x - origin.x()) - a0);
        lo = std::min(lo, da);
        hi = std::max(hi, da);
      }
      k_lo = static_cast<int>(std::floor((a0 + lo) / o.azimuth_step_rad)) - 1;
      k_hi = static_cast<int>(std::ceil((a0 + hi) / o.azimuth_step_rad)) + 1;
    }
  }
  size_t size() const { return static_cast<size_t>(k_hi - k_lo + 1) * static_cast<size_t>(2 * j_max + 1); }
};

/// Lattice directions (az = k·step, el = j·step) that can reach the box from `origin`, with
/// their lattice cells and the parameter where each leaves the box (or ρ_max).
internal::LatticeRays latticeTowards(const Vector3d& origin, const AlignedBox3d& box, const PostureGridOptions& o) {
  const LatticeWindow w(origin, box, o);
  const int j_max = w.j_max;
  std::vector<double> cos_el, sin_el;  // per elevation row, computed once
  for (int j = -j_max; j <= j_max; ++j) {
    const double el = j * o.elevation_step_rad;
    cos_el.push_back(std::cos(el));
    sin_el.push_back(std::sin(el));
  }
  internal::LatticeRays out{{}, {}, {}, o.azimuth_step_rad, o.elevation_step_rad};
  for (int k = w.k_lo; k <= w.k_hi; ++k) {
    const double az = k * o.azimuth_step_rad;
    const double ca = std::cos(az), sa = std::sin(az);
    for (int j = -j_max; j <= j_max; ++j) {
      const size_t row = static_cast<size_t>(j + j_max);
      const Vector3d d(cos_el[row] * ca, cos_el[row] * sa, sin_el[row]);
      double t0, t1;
      if (!clip(origin, d, box, o.range_m, &t0, &t1)) continue;
      out.dirs.push_back(d);
      out.cells.emplace_back(k, j);
      out.exit_t.push_back(t1);
    }
  }
  return out;
}

/// Walks one ray from the origin to where it leaves the box (or ρ_max); appends the box
/// indices of the unknown voxels it reaches; stops at the first occupied voxel.
void castIntoBox(const map::OccupancyMap& map, map::OccupancyMap::ConstAccessor& acc, const Vector3d& origin,
                 const Vector3d& d, const BoxIndex& box, double range, std::vector<uint32_t>* out) {
  double t0, t1;
  if (!clip(origin, d, box.box_W, range, &t0, &t1)) return;
  raycast::RayWalker walker(origin, origin + d * t1, 1.0 / map.resolution());
  map::VoxelKey key;
  while (walker.step(&key)) {
    const map::VoxelState s = acc.state(key);
    if (s == map::VoxelState::kOccupied) return;
    if (s == map::VoxelState::kUnknown && box.contains(key)) out->push_back(box.index(key));
  }
}

std::vector<Vector3d> bandAxes(const PostureQuery& q, const PostureGridOptions& o) {
  std::vector<Vector3d> axes;
  for (double p : o.pitches_rad)
    for (double r : o.rolls_rad) axes.push_back(rotationYawPitchRoll(q.yaw_rad, p, r) * Vector3d::UnitZ());
  return axes;
}

void finish(PostureGains* g, const PostureGridOptions& o) {
  const size_t nr = o.rolls_rad.size();
  g->best = 0;
  for (size_t i = 0; i < g->gains.size(); ++i) {
    if (g->gains[i] > g->gains[static_cast<size_t>(g->best)]) g->best = static_cast<int>(i);
    const double p = o.pitches_rad[i / nr], r = o.rolls_rad[i % nr];
    if (p == 0.0 && r == 0.0) g->level_gain = g->gains[i];
  }
  const size_t b = static_cast<size_t>(g->best);
  g->adopt = g->gains[b] > g->level_gain;
  if (g->adopt) {
    g->pitch_rad = o.pitches_rad[b / nr];
    g->roll_rad = o.rolls_rad[b % nr];
  }
}

/// The grid index of the posture eq. (4) adopts (the argmax if adopted, else level; −1
/// when neither: a grid without the level posture whose argmax does not beat 0).
int adoptedIndex(const PostureGains& g, const PostureGridOptions& o) {
  if (g.adopt) return g.best;
  const size_t nr = o.rolls_rad.size();
  for (size_t i = 0; i < g.gains.size(); ++i) {
    if (o.pitches_rad[i / nr] == 0.0 && o.rolls_rad[i % nr] == 0.0) return static_cast<int>(i);
  }
  return -1;
}

/// The packed keys of the box voxels whose mask has `bit`, ascending.
std::vector<uint64_t> reachKeys(const std::vector<uint32_t>& voxel_masks, uint32_t bit, const BoxIndex& box) {
  std::vector<uint64_t> keys;
  for (size_t i = 0; i < voxel_masks.size(); ++i) {
    if ((voxel_masks[i] & bit) == 0) continue;
    const int x = static_cast<int>(i % static_cast<size_t>(box.nx));
    const int y = static_cast<int>(i / static_cast<size_t>(box.nx) % static_cast<size_t>(box.ny));
    const int z = static_cast<int>(i / (static_cast<size_t>(box.nx) * static_cast<size_t>(box.ny)));
    keys.push_back(map::packVoxelKey(box.lo + map::VoxelKey(x, y, z)));
  }
  std::sort(keys.begin(), keys.end());
  return keys;
}

/// The sensor must have a voxel key (and rays from it keys along their range).
void requireSensorInRange(const map::OccupancyMap& map, const Vector3d& sensor_W) {
  map::VoxelKey key;
  if (!sensor_W.allFinite() || !map.tryKeyOf(sensor_W, &key)) {
    throw InvalidArgument("evaluatePostureGrid: the sensor position is not finite or beyond the map's key range");
  }
}

AlignedBox3d inflated(const AlignedBox3d& b, double m) {
  return AlignedBox3d(b.min() - Vector3d::Constant(m), b.max() + Vector3d::Constant(m));
}

}  // namespace

namespace {

/// Bit p of each direction's mask: the direction lies in posture p's band (postures
/// [first, first + 32)).
std::vector<uint32_t> bandMasks(const std::vector<Vector3d>& dirs, const std::vector<Vector3d>& axes, size_t first,
                                double sin_fov) {
  std::vector<uint32_t> masks(dirs.size(), 0);
  const size_t last = std::min(axes.size(), first + 32);
  for (size_t r = 0; r < dirs.size(); ++r) {
    for (size_t p = first; p < last; ++p) {
      if (!(std::abs(dirs[r].dot(axes[p])) > sin_fov)) masks[r] |= uint32_t{1} << (p - first);  // as the reference
    }
  }
  return masks;
}

}  // namespace

namespace internal {
namespace {

/// For each bit position, how many of the masks have it set. Four bits of each counter live
/// in a nibble of an accumulator word (a table spreads a mask byte over 8 nibbles), flushed
/// before a nibble can overflow: a few operations per mask instead of one per bit.
std::array<size_t, 32> countBits(const std::vector<uint32_t>& masks) {
  static const std::array<uint32_t, 256> spread = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t b = 0; b < 256; ++b)
      for (int i = 0; i < 8; ++i) t[b] |= ((b >> i) & 1u) << (4 * i);
    return t;
  }();
  std::array<size_t, 32> counts{};
  uint32_t acc[4] = {0, 0, 0, 0};
  auto flush = [&] {
    for (int byte = 0; byte < 4; ++byte) {
      for (int i = 0; i < 8; ++i) counts[static_cast<size_t>(8 * byte + i)] += (acc[byte] >> (4 * i)) & 15u;
      acc[byte] = 0;
    }
  };
  size_t pending = 0;
  for (uint32_t m : masks) {
    for (int byte = 0; byte < 4; ++byte) acc[byte] += spread[(m >> (8 * byte)) & 255u];
    if (++pending == 15) {  // a nibble holds up to 15
      flush();
      pending = 0;
    }
  }
  flush();
  return counts;
}

}  // namespace

PostureGains evaluateInRegion(const map::OccupancyMap& map, const PostureRegion& region, const PostureQuery& q,
                              const BoxIndex& box, const PostureGridOptions& o) {
  PostureGains g;
  g.gains.assign(o.pitches_rad.size() * o.rolls_rad.size(), 0);
  if (box.valid) {
    // Each direction is walked once; a box voxel's mask collects the postures whose band
    // holds a direction that reaches it, so G(p) = the voxels with bit p.
    const LatticeRays rays = latticeTowards(q.sensor_W, box.box_W, o);
    g.rays_cast = rays.dirs.size();
    const std::vector<Vector3d> axes = bandAxes(q, o);
    const double sin_fov = std::sin(o.half_fov_rad);
    std::vector<uint32_t> voxel_masks;
    size_t held = 0;  // the first posture of the pass voxel_masks holds
    for (size_t first = 0; first < axes.size(); first += 32) {
      const std::vector<uint32_t> masks = bandMasks(rays.dirs, axes, first, sin_fov);
      castPostureRays(map, region, q.sensor_W, rays, masks, box, &voxel_masks);
      held = first;
      const std::array<size_t, 32> counts = countBits(voxel_masks);
      for (size_t p = 0; p < std::min<size_t>(32, axes.size() - first); ++p) g.gains[first + p] = counts[p];
    }
    finish(&g, o);
    if (o.reach_sets) {
      const int a = adoptedIndex(g, o);
      if (a >= 0) {
        const size_t pass = static_cast<size_t>(a) / 32 * 32;
        if (pass != held) castPostureRays(map, region, q.sensor_W, rays, bandMasks(rays.dirs, axes, pass, sin_fov), box, &voxel_masks);
        g.reach_keys = reachKeys(voxel_masks, uint32_t{1} << (static_cast<size_t>(a) - pass), box);
      }
    }
    return g;
  }
  finish(&g, o);
  return g;
}

AlignedBox3d postureReachedPart(const map::OccupancyMap& map, std::span<const PostureQuery> queries,
                                std::span<const size_t> group, const PostureGridOptions& o) {
  const PostureQuery& first = queries[group.front()];
  if (first.object_box_W.isEmpty()) throw InvalidArgument("evaluatePostureGrid: empty object box");
  const AlignedBox3d box = inflated(first.object_box_W, o.box_inflation_m);
  if (!box.min().allFinite() || !box.max().allFinite()) {
    throw InvalidArgument("evaluatePostureGrid: the inflated object box is not finite");
  }
  const Vector3d reach = Vector3d::Constant(o.range_m + map.resolution());
  AlignedBox3d part;  // empty
  for (size_t j : group) {
    const Vector3d& s = queries[j].sensor_W;
    requireSensorInRange(map, s);
    const AlignedBox3d within = box.intersection(AlignedBox3d(s - reach, s + reach));
    if (!within.isEmpty()) part.extend(within);
  }
  return part;
}

BoxIndex postureBox(const map::OccupancyMap& map, std::span<const PostureQuery> queries,
                    std::span<const size_t> group, const PostureGridOptions& o) {
  const AlignedBox3d part = postureReachedPart(map, queries, group, o);
  return BoxIndex(map, inflated(queries[group.front()].object_box_W, o.box_inflation_m), part);
}

BoxIndex postureBox(const map::OccupancyMap& map, const PostureQuery& q, const PostureGridOptions& o) {
  const size_t only = 0;
  return postureBox(map, {&q, 1}, {&only, 1}, o);
}

}  // namespace internal

namespace {

/// The groups of queries with the same object box (each query's first occurrence starts
/// one), in order.
std::vector<std::vector<size_t>> groupsByBox(std::span<const PostureQuery> queries) {
  std::vector<std::vector<size_t>> groups;
  std::vector<uint8_t> done(queries.size(), 0);
  for (size_t i = 0; i < queries.size(); ++i) {
    if (done[i] != 0) continue;
    std::vector<size_t>& group = groups.emplace_back(1, i);
    done[i] = 1;
    const AlignedBox3d& bi = queries[i].object_box_W;
    for (size_t j = i + 1; j < queries.size(); ++j) {
      const AlignedBox3d& bj = queries[j].object_box_W;
      if (done[j] != 0 || bj.min() != bi.min() || bj.max() != bi.max()) continue;
      done[j] = 1;
      group.push_back(j);
    }
  }
  return groups;
}

}  // namespace

std::vector<PostureGains> evaluatePostureGrid(const map::OccupancyMap& map, std::span<const PostureQuery> queries,
                                              const PostureGridOptions& o) {
  validate(o);
  std::vector<PostureGains> out(queries.size());
  const std::vector<std::vector<size_t>> groups = groupsByBox(queries);
  // Objects, and the candidates of one object, over the cores: every result depends on its
  // query alone (the map and a group's region are only read), so the output is the same as
  // one after the other, and at most one region per thread is alive at a time.
  tbb::parallel_for(size_t{0}, groups.size(), [&](size_t g) {
    const std::vector<size_t>& group = groups[g];
    // The candidates of one object share its inflated box (within their reach) and one
    // region grid over all of their walks.
    const internal::BoxIndex box = internal::postureBox(map, queries, group, o);
    internal::PostureRegion region;
    if (box.valid) {
      map::VoxelKey lo, hi;
      for (size_t k = 0; k < group.size(); ++k) {
        map::VoxelKey a, b;
        internal::postureWalkKeys(box, map.keyOf(queries[group[k]].sensor_W), &a, &b);
        lo = k == 0 ? a : lo.cwiseMin(a);
        hi = k == 0 ? b : hi.cwiseMax(b);
      }
      internal::buildPostureRegion(map, box, lo, hi, &region);
    }
    tbb::parallel_for(size_t{0}, group.size(), [&](size_t k) {
      out[group[k]] = internal::evaluateInRegion(map, region, queries[group[k]], box, o);
    });
  });
  return out;
}

std::vector<PostureBoxGroup> postureBoxGroups(const map::OccupancyMap& map, std::span<const PostureQuery> queries,
                                              const PostureGridOptions& o) {
  validate(o);
  std::vector<PostureBoxGroup> out;
  for (std::vector<size_t>& group : groupsByBox(queries)) {
    const AlignedBox3d part = internal::postureReachedPart(map, queries, group, o);
    PostureBoxGroup g;
    g.queries = std::move(group);
    map::VoxelKey lo, hi;
    if (!part.isEmpty() && map.keyRangeOfBox(part, &lo, &hi)) {
      g.voxels = ((hi.cast<double>() - lo.cast<double>()).array() + 1.0).prod();
    }
    out.push_back(std::move(g));
  }
  return out;
}

size_t postureDirectionsBound(const PostureQuery& q, const PostureGridOptions& o) {
  validate(o);
  return LatticeWindow(q.sensor_W, inflated(q.object_box_W, o.box_inflation_m), o).size();
}

namespace {

/// What the two reference kernels share: the box, the lattice towards it and the band axes;
/// `count(acc, box, dirs, axes, sin_fov, &g)` fills g.gains and g.rays_cast from them.
template <class Count>
PostureGains referenceGrid(const map::OccupancyMap& map, const PostureQuery& q, const PostureGridOptions& o,
                           Count count) {
  validate(o);
  const BoxIndex box = internal::postureBox(map, q, o);
  PostureGains g;
  g.gains.assign(o.pitches_rad.size() * o.rolls_rad.size(), 0);
  if (box.valid) {
    map::OccupancyMap::ConstAccessor acc(map);
    const std::vector<Vector3d> dirs = latticeTowards(q.sensor_W, box.box_W, o).dirs;
    count(acc, box, dirs, bandAxes(q, o), std::sin(o.half_fov_rad), &g);
  }
  finish(&g, o);
  return g;
}

}  // namespace

PostureGains evaluatePostureGridVoxelWalk(const map::OccupancyMap& map, const PostureQuery& q,
                                          const PostureGridOptions& o) {
  return referenceGrid(map, q, o,
                       [&](map::OccupancyMap::ConstAccessor& acc, const BoxIndex& box, const std::vector<Vector3d>& dirs,
                           const std::vector<Vector3d>& axes, double sin_fov, PostureGains* g) {
                         std::vector<uint32_t> voxels;  // all rays' box voxels, concatenated
                         std::vector<uint32_t> offsets(1, 0);
                         for (const Vector3d& d : dirs) {
                           castIntoBox(map, acc, q.sensor_W, d, box, o.range_m, &voxels);
                           offsets.push_back(static_cast<uint32_t>(voxels.size()));
                         }
                         g->rays_cast = dirs.size();
                         std::vector<uint16_t> stamp(box.size(), 0);
                         for (size_t p = 0; p < axes.size(); ++p) {
                           const auto tag = static_cast<uint16_t>(p + 1);
                           size_t count = 0;
                           for (size_t r = 0; r < dirs.size(); ++r) {
                             if (std::abs(dirs[r].dot(axes[p])) > sin_fov) continue;
                             for (uint32_t k = offsets[r]; k < offsets[r + 1]; ++k) {
                               uint16_t& s = stamp[voxels[k]];
                               if (s != tag) {
                                 s = tag;
                                 ++count;
                               }
                             }
                           }
                           g->gains[p] = count;
                         }
                       });
}

PostureGains evaluatePostureGridReference(const map::OccupancyMap& map, const PostureQuery& q,
                                          const PostureGridOptions& o) {
  return referenceGrid(map, q, o,
                       [&](map::OccupancyMap::ConstAccessor& acc, const BoxIndex& box, const std::vector<Vector3d>& dirs,
                           const std::vector<Vector3d>& axes, double sin_fov, PostureGains* g) {
                         std::vector<uint8_t> seen(box.size());
                         std::vector<uint32_t> ray;
                         for (size_t p = 0; p < axes.size(); ++p) {
                           std::fill(seen.begin(), seen.end(), 0);
                           size_t count = 0;
                           for (const Vector3d& d : dirs) {
                             if (std::abs(d.dot(axes[p])) > sin_fov) continue;
                             ray.clear();
                             castIntoBox(map, acc, q.sensor_W, d, box, o.range_m, &ray);
                             ++g->rays_cast;
                             for (uint32_t k : ray) count += seen[k] == 0 ? (seen[k] = 1, 1) : 0;
                           }
                           g->gains[p] = count;
                         }
                       });
}

void postureForHeading(const Vector3d& n, double yaw, double* pitch, double* roll) {
  // m(ψ) = Rz(−ψ) n*; eq. (6).
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Vector3d m(c * n.x() + s * n.y(), -s * n.x() + c * n.y(), n.z());
  *roll = -std::asin(std::clamp(m.y(), -1.0, 1.0));
  *pitch = std::atan2(m.x(), m.z());
}

AimAlignedPosture aimAlignedPosture(double yaw_vp, double pitch, double roll, double yaw0, double step,
                                    double pitch_max, double roll_max) {
  requireArgument(step > 0, "aimAlignedPosture", "yaw_step_rad", step, "must be > 0");
  requireArgument(std::abs(pitch) <= pitch_max + 1e-12, "aimAlignedPosture", "pitch_rad", pitch,
                  "must lie within the pitch limit");
  requireArgument(std::abs(roll) <= roll_max + 1e-12, "aimAlignedPosture", "roll_rad", roll,
                  "must lie within the roll limit");
  const Vector3d n = rotationYawPitchRoll(yaw_vp, pitch, roll) * Vector3d::UnitZ();  // eq. (5)
  const double beta0 = wrapAngle(yaw_vp - yaw0);
  auto tryDelta = [&](double delta, AimAlignedPosture* out) {
    double th, ph;
    postureForHeading(n, yaw0 + delta, &th, &ph);
    if (std::abs(th) > pitch_max + 1e-12 || std::abs(ph) > roll_max + 1e-12) return false;
    *out = {wrapAngle(yaw0 + delta), th, ph, delta, false};
    return true;
  };
  // Eq. (7)-(8): increasing |Δψ| from zero, both directions (towards β0 first), β0 at its place.
  const double toward = beta0 >= 0 ? 1.0 : -1.0;
  const auto k_max = static_cast<int>(std::floor(std::abs(beta0) / step + 1e-12));
  AimAlignedPosture out;
  for (int k = 0; k <= k_max; ++k) {
    if (k > 0 && std::abs(beta0) < k * step - 1e-12) break;
    if (tryDelta(toward * k * step, &out)) return out;
    if (k > 0 && tryDelta(-toward * k * step, &out)) return out;
    // β0 lies between k·step and (k+1)·step: its turn comes before the next multiple.
    if (std::abs(beta0) < (k + 1) * step - 1e-12 && std::abs(beta0) > k * step + 1e-12 && tryDelta(beta0, &out)) {
      out.fallback = true;
      return out;
    }
  }
  // The target-facing turn β0 reproduces θ*, φ* by construction (reached here only when β0
  // is a multiple of δψ that rounding pushed past the limits).
  out = {wrapAngle(yaw_vp), pitch, roll, beta0, true};
  return out;
}

}  // namespace pose::planning
