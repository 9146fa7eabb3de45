#include "pose/raycast/ray_walker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <tuple>
#include <vector>

namespace pose::raycast {
namespace {

using map::VoxelKey;
constexpr double kRes = 0.1;
constexpr double kTouchToleranceVox = 1e-9;  // segment-to-voxel tolerance (voxel units)

std::tuple<int, int, int> tup(const VoxelKey& k) { return {k.x(), k.y(), k.z()}; }

std::vector<VoxelKey> walk(const Vector3d& a, const Vector3d& b) {
  RayWalker w(a, b, 1.0 / kRes);
  std::vector<VoxelKey> out;
  VoxelKey k;
  while (w.step(&k)) out.push_back(k);
  EXPECT_EQ(static_cast<int>(out.size()), w.numVoxels());
  return out;
}

/// The engine's key convention (OccupancyMap::tryKeyOf): floor(p · (1 / res)). At exact
/// lattice points this differs from floor(p / res) (2.4 / 0.1 < 24 but 2.4 · 10 == 24).
VoxelKey keyOf(const Vector3d& p) {
  const Vector3d scaled = p * (1.0 / kRes);
  return VoxelKey(static_cast<int>(std::floor(scaled.x())),
                  static_cast<int>(std::floor(scaled.y())),
                  static_cast<int>(std::floor(scaled.z())));
}

/// True if segment a→b passes within `tol` voxels of voxel `k` (slab test on the inflated box).
bool segmentTouches(const Vector3d& a, const Vector3d& b, const VoxelKey& k, double tol) {
  const Vector3d p0 = a / kRes, d = (b - a) / kRes;
  double t0 = 0.0, t1 = 1.0;
  for (int i = 0; i < 3; ++i) {
    const double lo = k[i] - tol, hi = k[i] + 1 + tol;
    if (std::abs(d[i]) < 1e-300) {
      if (p0[i] < lo || p0[i] > hi) return false;
      continue;
    }
    double ta = (lo - p0[i]) / d[i], tb = (hi - p0[i]) / d[i];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

/// True if p lies (within 1e-9 voxel) on two or more voxel boundary planes, i.e. on an
/// edge or a corner of the lattice. A face-connected walk through such a point legitimately
/// passes either side, so the voxel that floor() picks there is not a required visit.
bool onLatticeEdge(const Vector3d& p) {
  const Vector3d scaled = p * (1.0 / kRes);
  int on_planes = 0;
  for (int i = 0; i < 3; ++i) on_planes += std::abs(scaled[i] - std::round(scaled[i])) < 1e-9;
  return on_planes >= 2;
}

/// Brute-force reference: dense sampling along the segment (1000 samples per voxel length).
std::set<std::tuple<int, int, int>> sampledVoxels(const Vector3d& a, const Vector3d& b) {
  std::set<std::tuple<int, int, int>> out;
  const int n = 2 + static_cast<int>(1000.0 * (b - a).norm() / kRes);
  for (int i = 0; i <= n; ++i) {
    // The ends exactly: a + (b - a) · 1 can round to the other side of a lattice plane.
    const Vector3d p = i == 0 ? a : (i == n ? b : a + (b - a) * (static_cast<double>(i) / n));
    if (i == 0 || i == n || !onLatticeEdge(p)) out.insert(tup(keyOf(p)));
  }
  return out;
}

/// Checks every property that characterises a correct traversal.
void expectValidTraversal(const Vector3d& a, const Vector3d& b) {
  const std::vector<VoxelKey> path = walk(a, b);
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(path.front(), keyOf(a));
  EXPECT_EQ(path.back(), keyOf(b));
  EXPECT_EQ(static_cast<int>(path.size()), (keyOf(b) - keyOf(a)).cwiseAbs().sum() + 1);
  std::set<std::tuple<int, int, int>> visited;
  for (size_t i = 0; i < path.size(); ++i) {
    visited.insert(tup(path[i]));
    EXPECT_TRUE(segmentTouches(a, b, path[i], kTouchToleranceVox))
        << "voxel " << path[i].transpose() << " is not on the segment";
    if (i > 0) {
      EXPECT_EQ((path[i] - path[i - 1]).cwiseAbs().sum(), 1) << "not a face step";
    }
  }
  EXPECT_EQ(visited.size(), path.size()) << "a voxel was visited twice";
  for (const auto& k : sampledVoxels(a, b)) {
    EXPECT_TRUE(visited.count(k)) << "sampled voxel (" << std::get<0>(k) << ", "
                                  << std::get<1>(k) << ", " << std::get<2>(k) << ") missed";
  }
}

TEST(RayWalkerTest, RandomRaysMatchDenseSamplingReference) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> coord(-5.0, 5.0);
  for (int i = 0; i < 3000; ++i) {
    const Vector3d a(coord(rng), coord(rng), coord(rng));
    const Vector3d dir = Vector3d(coord(rng), coord(rng), coord(rng)).normalized();
    const Vector3d b = a + dir * std::uniform_real_distribution<double>(0.0, 2.5)(rng);
    SCOPED_TRACE(::testing::Message() << "ray " << i);
    expectValidTraversal(a, b);
    if (::testing::Test::HasFailure()) return;
  }
}

TEST(RayWalkerTest, GenericRayEqualsSampledSequenceExactly) {
  // Away from corners, the traversal is exactly the ordered list of sampled voxels.
  const Vector3d a(0.0123, 0.0371, 0.0457), b(1.9321, 0.7717, -0.6123);
  const std::vector<VoxelKey> path = walk(a, b);
  std::vector<VoxelKey> sampled;
  const int n = 200000;
  for (int i = 0; i <= n; ++i) {
    const VoxelKey k = keyOf(a + (b - a) * (static_cast<double>(i) / n));
    if (sampled.empty() || sampled.back() != k) sampled.push_back(k);
  }
  EXPECT_EQ(path, sampled);
}

TEST(RayWalkerTest, AxisAlignedRays) {
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {1.0, -1.0}) {
      Vector3d a(0.05, 0.05, 0.05), b = a;
      b[axis] += sign * 1.0;
      const std::vector<VoxelKey> path = walk(a, b);
      ASSERT_EQ(path.size(), 11u);
      for (size_t i = 0; i < path.size(); ++i) {
        VoxelKey expected = VoxelKey::Zero();
        expected[axis] = static_cast<int>(sign * static_cast<double>(i));
        EXPECT_EQ(path[i], expected);
      }
    }
  }
}

TEST(RayWalkerTest, ZeroLengthRayVisitsOneVoxel) {
  const Vector3d a(-0.33, 1.27, 0.0);
  const std::vector<VoxelKey> path = walk(a, a);
  ASSERT_EQ(path.size(), 1u);
  EXPECT_EQ(path[0], keyOf(a));
}

TEST(RayWalkerTest, RaysThroughVoxelAndBlockCorners) {
  // Exact lattice points (voxel corners; 0.8 m is a block corner) and diagonals through them.
  const std::vector<Vector3d> corners = {{0, 0, 0}, {0.8, 0.8, 0.8}, {-0.8, 0.8, 0}, {0.1, 0.2, 0.3}};
  const std::vector<Vector3d> steps = {{1, 1, 1}, {1, 1, 0}, {-1, 1, 1}, {1, 0, 0}, {0.5, -1, 2}};
  for (const Vector3d& c : corners) {
    for (const Vector3d& s : steps) {
      for (double len : {0.8, 1.6, 2.4}) {
        SCOPED_TRACE(::testing::Message() << "from " << c.transpose() << " along " << s.transpose());
        expectValidTraversal(c, c + s * len);
        expectValidTraversal(c + s * len, c);
      }
    }
  }
}

}  // namespace
}  // namespace pose::raycast
