// Posture gain grid (eq. 4) against per-posture references, and aim-aligned execution
// (eqs. 5-8) against a brute-force search.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>
#include <random>

#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"
#include "pose/planning/candidate_table.hpp"
#include "pose/planning/posture.hpp"
#include "pose/raycast/simd.hpp"
#include "internal/posture_rays.hpp"  // white-box: the kernel without its reach clip

namespace pose::planning {
namespace {

constexpr double kRes = 0.1;

/// Random map around a box: each voxel of the region unknown, free or occupied.
map::OccupancyMap randomMap(uint32_t seed, const AlignedBox3d& region, double p_occ, double p_free) {
  map::OccupancyMap m({.resolution_m = kRes});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  map::VoxelKey lo, hi;
  EXPECT_TRUE(m.keyRangeOfBox(region, &lo, &hi));
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const double r = u(rng);
        if (r < p_occ) {
          for (int k = 0; k < 4; ++k) m.update({x, y, z}, true);
        } else if (r < p_occ + p_free) {
          m.update({x, y, z}, false);
        }
      }
  return m;
}

Vector3d bandAxis(double yaw, double pitch, double roll) { return rotationYawPitchRoll(yaw, pitch, roll) * Vector3d::UnitZ(); }

/// The kernel as #16 made it, before the reach clip: one group's whole inflated box
/// indexed, from the same internal pieces evaluatePostureGrid is made of.
std::vector<PostureGains> evaluateUnclipped(const map::OccupancyMap& m, std::span<const PostureQuery> group,
                                            const PostureGridOptions& o) {
  const AlignedBox3d box(group[0].object_box_W.min() - Vector3d::Constant(o.box_inflation_m),
                         group[0].object_box_W.max() + Vector3d::Constant(o.box_inflation_m));
  const internal::BoxIndex index(m, box, box);
  internal::PostureRegion region;
  if (index.valid) {
    map::VoxelKey lo, hi;
    for (size_t k = 0; k < group.size(); ++k) {
      map::VoxelKey a, b;
      internal::postureWalkKeys(index, m.keyOf(group[k].sensor_W), &a, &b);
      lo = k == 0 ? a : lo.cwiseMin(a);
      hi = k == 0 ? b : hi.cwiseMax(b);
    }
    internal::buildPostureRegion(m, index, lo, hi, &region);
  }
  std::vector<PostureGains> out;
  for (const PostureQuery& q : group) out.push_back(internal::evaluateInRegion(m, region, q, index, o));
  return out;
}

AlignedBox3d inflatedBox(const AlignedBox3d& b, const PostureGridOptions& o) {
  return AlignedBox3d(b.min() - Vector3d::Constant(o.box_inflation_m), b.max() + Vector3d::Constant(o.box_inflation_m));
}

void expectSameGains(const PostureGains& a, const PostureGains& b) {
  EXPECT_EQ(a.gains, b.gains);
  EXPECT_EQ(a.level_gain, b.level_gain);
  EXPECT_EQ(a.best, b.best);
  EXPECT_EQ(a.adopt, b.adopt);
  EXPECT_EQ(a.pitch_rad, b.pitch_rad);
  EXPECT_EQ(a.roll_rad, b.roll_rad);
  EXPECT_EQ(a.rays_cast, b.rays_cast);
}

}  // namespace

TEST(PostureGrid, SharedRaysGiveTheReferenceCountsOnEverySimdPath) {
  const AlignedBox3d object(Vector3d(4.0, -1.0, 0.0), Vector3d(6.0, 1.0, 3.5));
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    const map::OccupancyMap m =
        randomMap(seed, AlignedBox3d(Vector3d(0.5, -3, 0), Vector3d(7.5, 3, 5)), 0.01, 0.5);
    // Three candidates of the object (they share its box and region grid), one from inside
    // the inflated box's footprint, one below the box (its walks start at a negative box
    // row: the AVX-512 walk once indexed 2^32 · nx past the box there and crashed).
    const std::vector<PostureQuery> qs = {{Vector3d(0.0, 0.2 * seed - 0.5, 0.7), 0.05 * seed, object},
                                          {Vector3d(3.7, 0.3 * seed - 0.6, 0.7), -0.5 * seed, object},
                                          {Vector3d(2.5, 0.1 * seed, -1.0), 0.3 * seed, object}};
    PostureGridOptions o;
    for (raycast::SimdPath p : {raycast::SimdPath::kScalar, raycast::SimdPath::kAvx2, raycast::SimdPath::kAvx512}) {
      if (!raycast::cpuSupports(p)) continue;  // a CPU without it runs the others
      const std::string path = raycast::simdPathName(p);
      setenv("POSE_SIMD", path.c_str(), 1);
      const std::vector<PostureGains> fast = evaluatePostureGrid(m, qs, o);
      ASSERT_EQ(fast.size(), qs.size());
      for (size_t i = 0; i < qs.size(); ++i) {
        const PostureGains ref = evaluatePostureGridReference(m, qs[i], o);
        EXPECT_EQ(fast[i].gains, ref.gains) << "seed " << seed << " candidate " << i << " path " << path;
        EXPECT_EQ(fast[i].best, ref.best);
        EXPECT_LT(fast[i].rays_cast * 3, ref.rays_cast) << "the shared walk casts each direction once";
      }
    }
    unsetenv("POSE_SIMD");
  }
}

TEST(PostureGrid, ReachSetsAreTheAdoptedPosturesVoxels) {
  const AlignedBox3d object(Vector3d(4.0, -1.0, 0.0), Vector3d(6.0, 1.0, 3.5));
  const map::OccupancyMap m = randomMap(7, AlignedBox3d(Vector3d(0.5, -3, 0), Vector3d(7.5, 3, 5)), 0.01, 0.5);
  const std::vector<PostureQuery> qs = {{Vector3d(0.0, 0.2, 0.7), 0.05, object}, {Vector3d(3.7, -0.4, 0.7), -0.6, object}};
  PostureGridOptions o;
  const std::vector<PostureGains> plain = evaluatePostureGrid(m, qs, o);
  o.reach_sets = true;
  const std::vector<PostureGains> with = evaluatePostureGrid(m, qs, o);
  const AlignedBox3d box = inflatedBox(object, o);
  for (size_t i = 0; i < qs.size(); ++i) {
    expectSameGains(with[i], plain[i]);  // the reach sets change no count
    EXPECT_TRUE(plain[i].reach_keys.empty());
    // The adopted posture's voxels: G of that posture of them, each unknown, in the box, once.
    const size_t nr = o.rolls_rad.size();
    size_t adopted = 0;
    if (with[i].adopt) {
      adopted = static_cast<size_t>(with[i].best);
    } else {
      while (!(o.pitches_rad[adopted / nr] == 0.0 && o.rolls_rad[adopted % nr] == 0.0)) ++adopted;
    }
    EXPECT_EQ(with[i].reach_keys.size(), with[i].gains[adopted]) << i;
    EXPECT_GT(with[i].reach_keys.size(), 0u);
    EXPECT_TRUE(std::is_sorted(with[i].reach_keys.begin(), with[i].reach_keys.end()));
    EXPECT_EQ(std::adjacent_find(with[i].reach_keys.begin(), with[i].reach_keys.end()), with[i].reach_keys.end());
    for (uint64_t packed : with[i].reach_keys) {
      const map::VoxelKey k = map::unpackVoxelKey(packed);
      EXPECT_EQ(m.state(k), map::VoxelState::kUnknown);
      EXPECT_TRUE(box.contains(m.centerOf(k))) << k.transpose();
    }
  }
}

// Sensors on every side of a raised box, below its lower face (the box key range lies
// above the sensor's key in z, beside it in x and y): the SIMD walks keep a voxel's linear
// index in the box by adds from the sensor's, which lies outside the box, so those indices
// are negative there; signed arithmetic keeps them exact (an unsigned 32-bit multiply once
// made them wild and wrote outside the box's masks in a warehouse mission).
TEST(PostureGrid, SensorsBelowAndBesideARaisedBoxOnEverySimdPath) {
  const AlignedBox3d shelf_item(Vector3d(4.0, 4.0, 2.0), Vector3d(5.0, 4.6, 2.8));
  const map::OccupancyMap m = randomMap(7, AlignedBox3d(Vector3d(0.0, 0.0, 0.0), Vector3d(9.0, 9.0, 4.0)), 0.005, 0.6);
  std::vector<PostureQuery> qs;
  for (double x : {1.0, 4.5, 8.0})
    for (double y : {1.0, 4.3, 8.0}) {
      if (x == 4.5 && y == 4.3) continue;
      qs.push_back({Vector3d(x, y, 0.7), std::atan2(4.3 - y, 4.5 - x), shelf_item});
    }
  PostureGridOptions o;
  for (raycast::SimdPath p : {raycast::SimdPath::kScalar, raycast::SimdPath::kAvx2, raycast::SimdPath::kAvx512}) {
    if (!raycast::cpuSupports(p)) continue;
    const std::string path = raycast::simdPathName(p);
    setenv("POSE_SIMD", path.c_str(), 1);
    const std::vector<PostureGains> fast = evaluatePostureGrid(m, qs, o);
    for (size_t i = 0; i < qs.size(); ++i) {
      const PostureGains ref = evaluatePostureGridReference(m, qs[i], o);
      EXPECT_EQ(fast[i].gains, ref.gains) << "candidate " << i << " path " << path;
      EXPECT_GT(ref.gains[static_cast<size_t>(ref.best)], 0u) << "candidate " << i << " sees the box";
    }
  }
  unsetenv("POSE_SIMD");
}

TEST(PostureGrid, CloseToAFourTimesDenserRayBundle) {
  const AlignedBox3d object(Vector3d(4.0, -1.0, 0.0), Vector3d(6.0, 1.0, 3.5));
  const map::OccupancyMap m = randomMap(7, AlignedBox3d(Vector3d(0.5, -3, 0), Vector3d(7.5, 3, 5)), 0.002, 0.6);
  PostureQuery q{Vector3d(0.0, 0.0, 0.7), 0.0, object};
  PostureGridOptions o;
  PostureGridOptions dense = o;
  dense.azimuth_step_rad /= 2;
  dense.elevation_step_rad /= 2;
  const PostureGains a = evaluatePostureGrid(m, {&q, 1}, o)[0];
  const PostureGains b = evaluatePostureGrid(m, {&q, 1}, dense)[0];
  for (size_t i = 0; i < a.gains.size(); ++i) {
    ASSERT_GT(b.gains[i], 100u);
    EXPECT_NEAR(static_cast<double>(a.gains[i]) / static_cast<double>(b.gains[i]), 1.0, 0.05) << "posture " << i;
  }
}

TEST(PostureGrid, ATallObjectIsWorthANoseUpTiltAKnownOneNone) {
  // Nothing known yet: the object's upper part lies above the level band at 4 m.
  const AlignedBox3d object(Vector3d(4.0, -0.5, 0.0), Vector3d(5.0, 0.5, 4.0));
  map::OccupancyMap empty({.resolution_m = kRes});
  PostureQuery q{Vector3d(0.0, 0.0, 0.7), 0.0, object};
  const PostureGains g = evaluatePostureGrid(empty, {&q, 1}, {})[0];
  EXPECT_TRUE(g.adopt);
  EXPECT_GT(g.gains[static_cast<size_t>(g.best)], g.level_gain);
  EXPECT_LT(g.pitch_rad, 0.0);  // nose up
  // Everything in the inflated box known: no posture gains anything, none is adopted.
  const map::OccupancyMap known =
      randomMap(3, AlignedBox3d(Vector3d(3.4, -1.1, -0.6), Vector3d(5.6, 1.1, 4.6)), 0.0, 1.0);
  const PostureGains k = evaluatePostureGrid(known, {&q, 1}, {})[0];
  EXPECT_FALSE(k.adopt);
  EXPECT_EQ(k.pitch_rad, 0.0);
  EXPECT_EQ(k.roll_rad, 0.0);
  for (size_t v : k.gains) EXPECT_EQ(v, 0u);
}

TEST(PostureGrid, ABoxBeyondTheReachCostsNoMoreThanTheReach) {
  // A box of +-10 km around the sensor once sized the kernel's marks by the box (crashed or
  // threw bad_alloc); only the part within reach is indexed, so it answers what a box just
  // enclosing the reach does (the same lattice, every ray cut at the range).
  const map::OccupancyMap m = randomMap(11, AlignedBox3d(Vector3d(-4, -4, 0), Vector3d(4, 4, 3)), 0.01, 0.4);
  const Vector3d sensor(0.3, -0.2, 0.7);
  PostureQuery huge{sensor, 0.4, AlignedBox3d(Vector3d::Constant(-1e4), Vector3d::Constant(1e4))};
  PostureQuery enclosing{sensor, 0.4, AlignedBox3d(Vector3d::Constant(-20), Vector3d::Constant(20))};
  PostureGridOptions coarse;  // a sparser lattice keeps the all-round reference quick
  coarse.azimuth_step_rad *= 4;
  coarse.elevation_step_rad *= 4;
  const PostureGains a = evaluatePostureGrid(m, {&huge, 1}, coarse)[0];
  const PostureGains b = evaluatePostureGrid(m, {&enclosing, 1}, coarse)[0];
  EXPECT_EQ(a.gains, b.gains);
  EXPECT_GT(a.level_gain, 0u);
  EXPECT_EQ(evaluatePostureGridReference(m, huge, coarse).gains, a.gains);
  EXPECT_EQ(postureDirectionsBound(huge, coarse), postureDirectionsBound(enclosing, coarse));
  // A half field of view of 90 degrees (the band is the whole sphere) is allowed.
  PostureGridOptions wide = coarse;
  wide.half_fov_rad = kPi / 2;
  const PostureGains w = evaluatePostureGrid(m, {&enclosing, 1}, wide)[0];
  for (size_t v : w.gains) EXPECT_EQ(v, w.gains[0]) << "every posture sees the whole sphere";
  // A box that is not finite, or a sensor beyond the key range, is refused.
  PostureQuery infinite = enclosing;
  infinite.object_box_W.max().x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(evaluatePostureGrid(m, {&infinite, 1}, {}), InvalidArgument);
  PostureQuery far = enclosing;
  far.sensor_W.x() = 1e7;
  EXPECT_THROW(evaluatePostureGrid(m, {&far, 1}, {}), InvalidArgument);
}

TEST(PostureGrid, TheReachClipChangesNoCountAndAGroupSharesItsSensorsReach) {
  // Boxes within, across and far beyond the reach of one to three sensors per object: the
  // clipped kernel answers exactly what the whole box indexed does.
  PostureGridOptions o;
  o.range_m = 3.0;
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const map::OccupancyMap m = randomMap(29, AlignedBox3d(Vector3d(-6, -6, -1), Vector3d(6, 6, 4)), 0.01, 0.45);
  size_t clipped_boxes = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const Vector3d c(-4 + 8 * u(rng), -4 + 8 * u(rng), 1.5 * u(rng));
    const Vector3d half(0.2 + (trial % 3 == 0 ? 5.0 : 1.5) * u(rng), 0.2 + 3.0 * u(rng), 0.2 + 2.0 * u(rng));
    const AlignedBox3d object(c - half, c + half);
    std::vector<PostureQuery> group;
    const int sensors = 1 + trial % 3;
    for (int s = 0; s < sensors; ++s) {
      group.push_back({Vector3d(-5 + 10 * u(rng), -5 + 10 * u(rng), 0.3 + u(rng)), 6.28 * u(rng), object});
    }
    const std::vector<PostureGains> got = evaluatePostureGrid(m, group, o), want = evaluateUnclipped(m, group, o);
    for (size_t k = 0; k < group.size(); ++k) {
      SCOPED_TRACE("trial " + std::to_string(trial) + " sensor " + std::to_string(k));
      expectSameGains(got[k], want[k]);
      expectSameGains(evaluatePostureGrid(m, {&group[k], 1}, o)[0], want[k]);  // alone: its own reach
    }
    const std::vector<PostureBoxGroup> groups = postureBoxGroups(m, group, o);
    ASSERT_EQ(groups.size(), 1u);
    EXPECT_EQ(groups[0].queries.size(), group.size());
    const internal::BoxIndex whole(m, inflatedBox(object, o), inflatedBox(object, o));
    EXPECT_LE(groups[0].voxels, static_cast<double>(whole.size()));
    clipped_boxes += groups[0].voxels < static_cast<double>(whole.size()) ? 1 : 0;
  }
  EXPECT_GE(clipped_boxes, 4u) << "the trials must exercise the clip";
  // One huge box, two candidates 40 m apart: the group's grid is the union of two reach
  // cubes' parts (not the box), each candidate answers as alone.
  const double reach = o.range_m + m.resolution();
  const AlignedBox3d huge(Vector3d::Constant(-1e6), Vector3d::Constant(1e6));
  const std::vector<PostureQuery> apart = {{Vector3d(0.5, 0.2, 0.7), 0.3, huge}, {Vector3d(40.5, 0.2, 0.7), 1.1, huge}};
  const std::vector<PostureBoxGroup> g = postureBoxGroups(m, apart, o);
  ASSERT_EQ(g.size(), 1u);
  const double cells = 2 * reach / m.resolution();
  EXPECT_LE(g[0].voxels, (cells + 40.0 / m.resolution() + 2) * (cells + 2) * (cells + 2));
  EXPECT_GE(g[0].voxels, (cells + 40.0 / m.resolution() - 2) * (cells - 2) * (cells - 2));
  const std::vector<PostureGains> both = evaluatePostureGrid(m, apart, o);
  for (size_t k = 0; k < apart.size(); ++k) expectSameGains(both[k], evaluatePostureGrid(m, {&apart[k], 1}, o)[0]);
  EXPECT_GT(both[0].level_gain, 0u);
}

TEST(PostureGrid, BadOptionsAreRefused) {
  map::OccupancyMap m({.resolution_m = kRes});
  PostureQuery q{Vector3d(0, 0, 0.7), 0.0, AlignedBox3d(Vector3d(1, 1, 0), Vector3d(2, 2, 1))};
  PostureGridOptions o;
  o.azimuth_step_rad = 0.0;
  EXPECT_THROW(evaluatePostureGrid(m, {&q, 1}, o), InvalidArgument);
  o = {};
  o.pitches_rad.clear();
  EXPECT_THROW(evaluatePostureGrid(m, {&q, 1}, o), InvalidArgument);
  q.object_box_W = AlignedBox3d();
  EXPECT_THROW(evaluatePostureGrid(m, {&q, 1}, {}), InvalidArgument);
}

TEST(AimAligned, ReproducesTheBandAxisWithTheSmallestTurn) {
  const double step = 5 * kDegToRad, th_max = 30 * kDegToRad, ph_max = 20 * kDegToRad;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> yaw(-kPi, kPi), pitch(-th_max, th_max), roll(-ph_max, ph_max);
  int fallbacks = 0, turned_less = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const double psi_vp = yaw(rng), th = pitch(rng), ph = roll(rng), psi0 = yaw(rng);
    const AimAlignedPosture a = aimAlignedPosture(psi_vp, th, ph, psi0, step, th_max, ph_max);
    const Vector3d n = bandAxis(psi_vp, th, ph);
    EXPECT_LT((bandAxis(a.yaw_rad, a.pitch_rad, a.roll_rad) - n).norm(), 1e-9);
    EXPECT_LE(std::abs(a.pitch_rad), th_max + 1e-9);
    EXPECT_LE(std::abs(a.roll_rad), ph_max + 1e-9);
    const double beta0 = std::remainder(psi_vp - psi0, 2 * kPi);
    EXPECT_LE(std::abs(a.delta_yaw_rad), std::abs(beta0) + 1e-9);
    // Brute force over the same candidate set: every feasible Δψ, the smallest |Δψ| wins,
    // ties to the one turning towards β0.
    std::vector<double> cands{beta0};
    for (int k = -100; k <= 100; ++k)
      if (std::abs(k * step) <= std::abs(beta0) + 1e-12) cands.push_back(k * step);
    double best = 1e9;
    for (double d : cands) {
      double t, p;
      postureForHeading(n, psi0 + d, &t, &p);
      if (std::abs(t) > th_max + 1e-12 || std::abs(p) > ph_max + 1e-12) continue;
      const bool better = std::abs(d) < std::abs(best) - 1e-12 ||
                          (std::abs(std::abs(d) - std::abs(best)) <= 1e-12 && d * beta0 > 0 && best * beta0 < 0);
      if (better) best = d;
    }
    EXPECT_NEAR(a.delta_yaw_rad, best, 1e-9) << "trial " << trial;
    fallbacks += a.fallback;
    turned_less += std::abs(a.delta_yaw_rad) < std::abs(beta0) - 1e-9;
  }
  EXPECT_GT(fallbacks, 0);       // the β0 path is exercised
  EXPECT_GT(turned_less, 1000);  // and usually a smaller turn does it
}

TEST(AimAligned, PosturesBeyondTheLimitsAreRefused) {
  EXPECT_THROW(aimAlignedPosture(0, 40 * kDegToRad, 0, 0, 0.1, 30 * kDegToRad, 20 * kDegToRad), InvalidArgument);
  EXPECT_THROW(aimAlignedPosture(0, 0, 0, 0, 0.0, 30 * kDegToRad, 20 * kDegToRad), InvalidArgument);
}

TEST(CandidateTable, ReachHeightsTiltedScoresAndSectorStates) {
  // A 3.7 m column at (5, 5) whose west face is mapped; one candidate 4 m west of it.
  map::OccupancyMap m({.resolution_m = kRes});
  const AlignedBox3d col(Vector3d(4.5, 4.5, 0.3), Vector3d(5.5, 5.5, 4.0));
  map::VoxelKey lo, hi;
  ASSERT_TRUE(m.keyRangeOfBox(AlignedBox3d(Vector3d(0, 0, 0), Vector3d(10, 10, 5)), &lo, &hi));
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const bool occ = col.contains(m.centerOf({x, y, z}));
        for (int k = 0; k < (occ ? 4 : 1); ++k) m.update({x, y, z}, occ);
      }
  semantic::ObjectModel model(1, 1, kRes, 8);
  sensors::Detection d;
  d.class_id = 1;
  d.mask_pixels = 100;
  for (double z = 0.35; z < 4.0; z += 0.1)
    for (double y = 4.55; y < 5.5; y += 0.1) d.points_W.emplace_back(4.55f, static_cast<float>(y), static_cast<float>(z));
  model.integrate(d, cv::Mat(), Isometry3d::Identity(), 0.0);
  SemanticViewpointOptions view;
  SemanticCandidate v;
  v.object_id = 1;
  v.sector = 4;
  v.standoff_m = 4.0;
  v.position_W = Vector2d(1.0, 5.0);
  v.yaw_rad = 0.0;
  v.score_px2 = visibilityScore(m, model, Vector3d(1.15, 5.0, view.camera_height_m), view);
  const PostureGridOptions grid;
  PostureGains level, nose_up;
  nose_up.adopt = true;
  nose_up.pitch_rad = -30 * kDegToRad;
  SectorBook book;
  book.retire(1, 4);
  SemanticCandidate level_v = v, nose_up_v = v;
  level_v.posture = level;
  nose_up_v.posture = nose_up;
  const auto rows = candidateTable(m, model, {level_v, nose_up_v}, book, grid, view, 0.7);
  ASSERT_EQ(rows.size(), 2u);
  const CandidateRow& r = rows[0];
  EXPECT_FALSE(r.sector_open);
  ASSERT_EQ(r.reach_height_m.size(), grid.pitches_rad.size());
  for (size_t k = 1; k < r.reach_height_m.size(); ++k) EXPECT_GE(r.reach_height_m[k - 1], r.reach_height_m[k]);
  EXPECT_NEAR(r.reach_height_m.front(), model.box().max().z(), 1e-9);  // -30°: clipped at the top
  EXPECT_NEAR(r.reach_height_m[2], 0.7 + 3.5 * std::tan(22.5 * kDegToRad), 0.11);  // level
  EXPECT_GT(v.score_px2, 0.0);
  EXPECT_LT(r.tilted_score_px2, v.score_px2);  // the level band misses the column's top
  EXPECT_GT(rows[1].tilted_score_px2, r.tilted_score_px2);  // nose up sees more of it
  EXPECT_DOUBLE_EQ(rows[1].pitch_rad, -30 * kDegToRad);
}

}  // namespace pose::planning
