// Posture gain grid (eq. 4) against per-posture references, and aim-aligned execution
// (eqs. 5-8) against a brute-force search.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <random>

#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"
#include "pose/planning/candidate_table.hpp"
#include "pose/planning/posture.hpp"
#include "pose/raycast/simd.hpp"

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

}  // namespace

TEST(PostureGrid, SharedRaysGiveTheReferenceCountsOnEverySimdPath) {
  const AlignedBox3d object(Vector3d(4.0, -1.0, 0.0), Vector3d(6.0, 1.0, 3.5));
  for (uint32_t seed = 1; seed <= 4; ++seed) {
    const map::OccupancyMap m =
        randomMap(seed, AlignedBox3d(Vector3d(0.5, -3, 0), Vector3d(7.5, 3, 5)), 0.01, 0.5);
    // Two candidates of the object (they share its box and region grid), one from inside
    // the inflated box's footprint.
    const std::vector<PostureQuery> qs = {{Vector3d(0.0, 0.2 * seed - 0.5, 0.7), 0.05 * seed, object},
                                          {Vector3d(3.7, 0.3 * seed - 0.6, 0.7), -0.5 * seed, object}};
    PostureGridOptions o;
    for (raycast::SimdPath p : {raycast::SimdPath::kScalar, raycast::SimdPath::kAvx2, raycast::SimdPath::kAvx512}) {
      if (!raycast::cpuSupports(p)) continue;  // a CPU without it runs the others
      const std::string path = raycast::simdPathName(p);
      setenv("POSE_SIMD", path.c_str(), 1);
      const std::vector<PostureGains> fast = evaluatePostureGrid(m, qs, o);
      ASSERT_EQ(fast.size(), 2u);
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
  const auto rows = candidateTable(m, model, {v, v}, {level, nose_up}, book, grid, view, 0.7);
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
