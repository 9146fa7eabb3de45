#include "pose/raycast/mesh_scene.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"

namespace pose::raycast {
namespace {

constexpr double kDistanceToleranceM = 1e-4;  // 0.1 mm (float precision of Embree)

/// Analytic ray–box distance in the box frame (slab method); infinity if missed.
double analyticBoxDistance(const Vector3d& o, const Vector3d& d, const Vector3d& half) {
  double t0 = 0.0, t1 = INFINITY;
  for (int i = 0; i < 3; ++i) {
    double a = (-half[i] - o[i]) / d[i], b = (half[i] - o[i]) / d[i];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  if (t0 > t1) return INFINITY;
  return t0 > 0.0 ? t0 : t1;  // from inside, the exit face
}

TEST(MeshSceneTest, RaysHitARotatedBoxAtTheAnalyticDistance) {
  const Vector3d size(2.0, 1.0, 0.6);
  const Isometry3d T_W_B = isometryFromYawPitchRoll({1.0, -2.0, 0.5}, 0.7, 0.2, -0.1);
  MeshScene scene;
  scene.addMesh(makeBoxMesh(size, T_W_B), {7, 3});
  scene.commit();
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hits = 0;
  for (int i = 0; i < 5000; ++i) {
    const Vector3d o_W(u(rng) * 4, u(rng) * 4, u(rng) * 4);
    const Vector3d target = T_W_B * Vector3d(u(rng) * 0.9, u(rng) * 0.45, u(rng) * 0.27);
    const Vector3d d_W = (target - o_W).normalized();
    const double expected = analyticBoxDistance(T_W_B.inverse() * o_W,
                                                T_W_B.linear().transpose() * d_W, size / 2);
    const MeshHit hit = scene.castRay(o_W.cast<float>(), d_W.cast<float>(), 100.0f);
    ASSERT_TRUE(hit.hit());
    ++hits;
    EXPECT_NEAR(hit.distance_m, expected, kDistanceToleranceM * std::max(1.0, expected));
    EXPECT_EQ(hit.instance_id, 7u);
    EXPECT_EQ(hit.semantic_class, 3u);
    EXPECT_NEAR(hit.normal_W.norm(), 1.0f, 1e-5f);
    EXPECT_LE(hit.normal_W.dot(d_W.cast<float>()), 0.0f);
  }
  EXPECT_EQ(hits, 5000);
}

TEST(MeshSceneTest, RaysHitAnAnalyticSphere) {
  const Vector4f sphere(0.5f, 1.0f, -0.5f, 1.5f);
  MeshScene scene;
  scene.addSpheres(std::vector<Vector4f>{sphere}, {9, 1});
  scene.commit();
  const Vector3d c = sphere.head<3>().cast<double>();
  const double r = sphere.w();
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 5000; ++i) {
    const Vector3d o = c + Vector3d(u(rng), u(rng), u(rng)).normalized() * (r + 0.5 + 3 * std::abs(u(rng)));
    const Vector3d d = (c + Vector3d(u(rng), u(rng), u(rng)) * 0.5 * r - o).normalized();
    // |o + t d - c|² = r²  →  t = -b - sqrt(b² - q)
    const double b = d.dot(o - c), q = (o - c).squaredNorm() - r * r;
    const double expected = -b - std::sqrt(b * b - q);
    const MeshHit hit = scene.castRay(o.cast<float>(), d.cast<float>(), 100.0f);
    ASSERT_TRUE(hit.hit());
    EXPECT_NEAR(hit.distance_m, expected, kDistanceToleranceM * std::max(1.0, expected));
    const Vector3d normal = (o + d * expected - c) / r;
    EXPECT_NEAR(hit.normal_W.cast<double>().dot(normal), 1.0, 1e-3);
    EXPECT_EQ(hit.instance_id, 9u);
  }
  EXPECT_FALSE(scene.castRay({5, 5, 5}, {1, 0, 0}, 100.0f).hit());
  EXPECT_FALSE(scene.castRay({5.0f, 1.0f, -0.5f}, {-1, 0, 0}, 1.0f).hit());  // beyond range
}

TEST(MeshSceneTest, BatchedCastEqualsSingleCasts) {
  MeshScene scene;
  scene.addMesh(makeBoxMesh({1, 1, 1}, isometryFromYawPitchRoll({3, 0, 0}, 0.3, 0, 0)), {1, 1});
  scene.addMesh(makeCylinderMesh(0.4, 2.0), {2, 2});
  scene.commit();
  std::vector<Vector3f> dirs;
  for (int i = 0; i < 4096; ++i) {
    const double a = 2 * kPi * i / 4096.0;
    dirs.emplace_back(static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)), 0.1f);
  }
  const Vector3f origin(-2.0f, 0.3f, 0.0f);
  std::vector<MeshHit> hits(dirs.size());
  scene.castRays(origin, dirs, 20.0f, hits);
  for (size_t i = 0; i < dirs.size(); ++i) {
    const MeshHit single = scene.castRay(origin, dirs[i], 20.0f);
    ASSERT_EQ(hits[i].geometry_id, single.geometry_id);
    ASSERT_EQ(hits[i].distance_m, single.distance_m);
  }
  std::vector<MeshHit> wrong(3);
  EXPECT_THROW(scene.castRays(origin, dirs, 20.0f, wrong), InvalidArgument);
}

/// Bit-for-bit equality of two hits (distance, normal, ids).
void expectSameHit(const MeshHit& a, const MeshHit& b) {
  ASSERT_EQ(a.geometry_id, b.geometry_id);
  ASSERT_EQ(std::bit_cast<uint32_t>(a.distance_m), std::bit_cast<uint32_t>(b.distance_m));
  for (int k = 0; k < 3; ++k) ASSERT_EQ(std::bit_cast<uint32_t>(a.normal_W[k]), std::bit_cast<uint32_t>(b.normal_W[k]));
  ASSERT_EQ(a.instance_id, b.instance_id);
  ASSERT_EQ(a.semantic_class, b.semantic_class);
}

/// Rays from random origins: coherent bundles (as image tiles give) and random directions,
/// not unit length, in counts that leave partial last packets.
struct RaySet {
  Vector3f origin_W;
  std::vector<Vector3f> directions_W;
};
std::vector<RaySet> packetTestRays(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> g;
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  std::vector<RaySet> sets;
  for (const size_t n : {1u, 15u, 16u, 17u, 1000u, 4096u, 4096u}) {
    RaySet s{Vector3f(u(rng), u(rng), u(rng) * 0.3f + 1.0f), {}};
    const bool coherent = n >= 1000 && sets.size() % 2 == 0;
    const Vector3f axis = Vector3f(g(rng), g(rng), g(rng)).normalized();
    for (size_t i = 0; i < n; ++i) {
      const Vector3f jitter(g(rng), g(rng), g(rng));
      s.directions_W.push_back(coherent ? Vector3f(axis + 0.05f * jitter) : Vector3f(2.0f * jitter));
    }
    sets.push_back(std::move(s));
  }
  return sets;
}

void expectPacketsEqualSingleCasts(const MeshScene& scene, uint64_t seed) {
  int hits = 0;
  for (const RaySet& s : packetTestRays(seed)) {
    SCOPED_TRACE(s.directions_W.size());
    for (const float range_m : {20.0f, 2.0f}) {  // 2 m: rays end short of surfaces
      std::vector<MeshHit> packets(s.directions_W.size());
      scene.castRayPackets(s.origin_W, s.directions_W, range_m, packets);
      for (size_t i = 0; i < s.directions_W.size(); ++i) {
        expectSameHit(packets[i], scene.castRay(s.origin_W, s.directions_W[i], range_m));
        hits += packets[i].hit();
      }
    }
  }
  EXPECT_GT(hits, 10000);
}

/// A room with a box, a cylinder and a soup of small random triangles.
void addTriangleScene(MeshScene* scene) {
  scene->addMesh(makeBoxMesh({1, 1, 1}, isometryFromYawPitchRoll({3, 0, 0}, 0.3, 0, 0)), {1, 1});
  scene->addMesh(makeCylinderMesh(0.4, 2.0), {2, 2});
  scene->addMesh(makeBoxMesh({10, 10, 4}, isometryFromYawPitchRoll({0, 0, 1}, 0, 0, 0)), {0, 0});
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> u(-4.0f, 4.0f), e(-0.3f, 0.3f);
  TriangleMesh soup;
  for (uint32_t t = 0; t < 3000; ++t) {
    const Vector3f c(u(rng), u(rng), u(rng) * 0.4f + 1.0f);
    for (int k = 0; k < 3; ++k) soup.vertices.push_back(c + Vector3f(e(rng), e(rng), e(rng)));
    soup.triangles.push_back(Triangle(3 * t, 3 * t + 1, 3 * t + 2));
  }
  scene->addMesh(soup, {5, 6});
}

TEST(MeshSceneTest, PacketCastEqualsSingleCastsBitForBitOnEveryIsaOfTheCpu) {
  // Embree picks its kernels by instruction set; force each one this CPU has.
  std::vector<std::string> isas = {"sse2"};
  if (__builtin_cpu_supports("sse4.2")) isas.push_back("sse4.2");
  if (__builtin_cpu_supports("avx")) isas.push_back("avx");
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) isas.push_back("avx2");
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512cd")) {
    isas.push_back("avx512");
  }
  for (const std::string& isa : isas) {
    SCOPED_TRACE(isa);
    MeshScene scene(MeshSceneOptions{.embree_config = "isa=" + isa});
    addTriangleScene(&scene);
    scene.commit();
    expectPacketsEqualSingleCasts(scene, 3);
  }
  MeshScene defaults;
  addTriangleScene(&defaults);
  defaults.commit();
  expectPacketsEqualSingleCasts(defaults, 4);
}

TEST(MeshSceneTest, PacketCastEqualsSingleCastsWithSpheres) {
  MeshScene scene;
  addTriangleScene(&scene);
  scene.addSpheres(std::vector<Vector4f>{{-1.0f, 2.0f, 0.5f, 0.6f}, {1.5f, -2.0f, 0.0f, 0.3f}}, {3, 4});
  scene.commit();
  expectPacketsEqualSingleCasts(scene, 5);
  std::vector<MeshHit> wrong(3);
  EXPECT_THROW(scene.castRayPackets({0, 0, 0}, std::vector<Vector3f>(5, Vector3f::UnitX()), 20.0f, wrong),
               InvalidArgument);
  MeshScene uncommitted;
  EXPECT_THROW(uncommitted.castRayPackets({0, 0, 0}, {}, 1.0f, {}), Error);
}

TEST(MeshSceneTest, RejectsBadGeometry) {
  MeshScene scene;
  EXPECT_THROW(scene.addMesh(TriangleMesh{}, {1, 1}), InvalidArgument);
  TriangleMesh bad = makeBoxMesh({1, 1, 1});
  bad.triangles.push_back(Triangle(0, 1, 99));
  EXPECT_THROW(scene.addMesh(bad, {1, 1}), InvalidArgument);
  EXPECT_THROW(scene.addSpheres(std::vector<Vector4f>{{0, 0, 0, -1}}, {1, 1}), InvalidArgument);
  EXPECT_THROW(makeBoxMesh({1, 0, 1}), InvalidArgument);
  EXPECT_THROW(scene.castRay({0, 0, 0}, {1, 0, 0}, 1.0f), Error);  // not committed
  EXPECT_THROW(scene.label(5), OutOfRange);
}

}  // namespace
}  // namespace pose::raycast
