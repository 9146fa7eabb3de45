// Gain-tolerant aim-aligned selection: with ε = 0 exactly eq. (4) + eqs. (5)–(8); with
// ε > 0 a posture within tolerance whose execution time is the minimum over all admissible
// (posture, heading) pairs — checked against an independent brute force on random cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"
#include "pose/planning/arrival_posture.hpp"

namespace pose::planning {
namespace {

constexpr double kTimeToleranceS = 1e-9;

/// Eqs. (5)–(8) written out again from the paper, independently of aimAlignedPosture:
/// candidate turns in increasing |Δψ| (towards β0 first at equal size, β0 in its place),
/// the first whose recovered θ, φ lie within the limits. Returns {Δψ, θ, φ}.
std::array<double, 3> bruteAim(double yaw_vp, double pitch, double roll, double yaw0, double step, double pmax,
                               double rmax) {
  const Vector3d n = rotationYawPitchRoll(yaw_vp, pitch, roll) * Vector3d::UnitZ();
  const double beta0 = wrapAngle(yaw_vp - yaw0);
  std::vector<double> cands;
  for (int k = -1000; k <= 1000; ++k) {
    if (std::abs(k * step) <= std::abs(beta0) + 1e-12) cands.push_back(k * step);
  }
  cands.push_back(beta0);
  std::stable_sort(cands.begin(), cands.end(), [&](double a, double b) {
    if (std::abs(std::abs(a) - std::abs(b)) > 1e-12) return std::abs(a) < std::abs(b);
    return (a * beta0 > 0) && !(b * beta0 > 0);  // towards β0 first
  });
  for (double d : cands) {
    const Matrix3d Rz = rotationYawPitchRoll(yaw0 + d, 0, 0);
    const Vector3d m = Rz.transpose() * n;
    const double ph = -std::asin(std::clamp(m.y(), -1.0, 1.0)), th = std::atan2(m.x(), m.z());
    if (std::abs(th) <= pmax + 1e-12 && std::abs(ph) <= rmax + 1e-12) return {d, th, ph};
  }
  return {beta0, pitch, roll};
}

PostureGains randomGains(std::mt19937& rng, const PostureGridOptions& grid) {
  PostureGains g;
  std::uniform_int_distribution<int> gain(0, 400);
  g.gains.resize(grid.pitches_rad.size() * grid.rolls_rad.size());
  for (auto& x : g.gains) x = static_cast<size_t>(gain(rng));
  const size_t level = 2 * grid.rolls_rad.size() + 1;  // θ = 0, φ = 0 in the default grid
  g.level_gain = g.gains[level];
  g.best = static_cast<int>(std::max_element(g.gains.begin(), g.gains.end()) - g.gains.begin());
  g.adopt = g.gains[static_cast<size_t>(g.best)] > g.level_gain;
  g.pitch_rad = grid.pitches_rad[static_cast<size_t>(g.best) / grid.rolls_rad.size()];
  g.roll_rad = grid.rolls_rad[static_cast<size_t>(g.best) % grid.rolls_rad.size()];
  return g;
}

TEST(TolerantPosture, EpsilonZeroIsEquationFourThenFiveToEight) {
  const PostureGridOptions grid;
  const RobotModel robot;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> yaw(-kPi, kPi);
  int cases = 0;
  while (cases < 2000) {
    const PostureGains g = randomGains(rng, grid);
    if (!g.adopt) continue;
    ++cases;
    const double vp = yaw(rng), arrival = yaw(rng);
    const TolerantChoice c = tolerantAimAlignedChoice(g, grid, vp, arrival, 0.0, 5 * kDegToRad, robot);
    const AimAlignedPosture a =
        aimAlignedPosture(vp, g.pitch_rad, g.roll_rad, arrival, 5 * kDegToRad, robot.pitch_max_rad, robot.roll_max_rad);
    ASSERT_EQ(c.index, g.best);
    ASSERT_FALSE(c.level);
    ASSERT_EQ(c.aim.yaw_rad, a.yaw_rad);
    ASSERT_EQ(c.aim.pitch_rad, a.pitch_rad);
    ASSERT_EQ(c.aim.roll_rad, a.roll_rad);
  }
}

TEST(TolerantPosture, WithinToleranceAndQuickestOverEveryAdmissiblePair) {
  const PostureGridOptions grid;
  const RobotModel robot;
  const double step = 5 * kDegToRad;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> yaw(-kPi, kPi);
  int cases = 0, level_cases = 0, cheaper_than_argmax = 0;
  for (double eps : {0.05, 0.1, 0.2}) {
    for (int n = 0; n < 3000; ++n) {
      const PostureGains g = randomGains(rng, grid);
      if (!g.adopt) continue;
      ++cases;
      const double vp = yaw(rng), arrival = yaw(rng);
      const TolerantChoice c = tolerantAimAlignedChoice(g, grid, vp, arrival, eps, step, robot);
      const double best = static_cast<double>(g.gains[static_cast<size_t>(g.best)]);
      ASSERT_GE(static_cast<double>(g.gains[static_cast<size_t>(c.index)]), (1.0 - eps) * best);
      // Brute force over every admissible posture: min execution time.
      double t_min = 1e18;
      bool level_admissible = false;
      for (size_t k = 0; k < g.gains.size(); ++k) {
        if (static_cast<double>(g.gains[k]) < (1.0 - eps) * best) continue;
        const double p = grid.pitches_rad[k / 3], r = grid.rolls_rad[k % 3];
        if (p == 0.0 && r == 0.0) {
          level_admissible = true;
          continue;
        }
        const auto [d, th, ph] = bruteAim(vp, p, r, arrival, step, robot.pitch_max_rad, robot.roll_max_rad);
        t_min = std::min(t_min, postureExecutionTime(d, th, ph, robot));
      }
      if (level_admissible) {
        ASSERT_TRUE(c.level) << "the level posture is within tolerance and costs nothing";
        ++level_cases;
        continue;
      }
      ASSERT_FALSE(c.level);
      ASSERT_NEAR(c.time_s, t_min, kTimeToleranceS);
      const auto [d0, th0, ph0] =
          bruteAim(vp, g.pitch_rad, g.roll_rad, arrival, step, robot.pitch_max_rad, robot.roll_max_rad);
      if (c.time_s < postureExecutionTime(d0, th0, ph0, robot) - kTimeToleranceS) ++cheaper_than_argmax;
    }
  }
  EXPECT_GT(cases, 1000);
  EXPECT_GT(level_cases, 0);
  EXPECT_GT(cheaper_than_argmax, 0) << "the tolerance never bought a quicker posture";
}

TEST(TolerantPosture, RefusesAToleranceOutsideZeroToOneAndANonAdoptedGrid) {
  const PostureGridOptions grid;
  PostureGains g;
  g.gains.assign(15, 10);
  g.best = 0;
  g.adopt = false;
  EXPECT_THROW(tolerantAimAlignedChoice(g, grid, 0, 0, 0.1, 0.1, {}), InvalidArgument);
  g.adopt = true;
  EXPECT_THROW(tolerantAimAlignedChoice(g, grid, 0, 0, 1.0, 0.1, {}), InvalidArgument);
  EXPECT_THROW(tolerantAimAlignedChoice(g, grid, 0, 0, -0.1, 0.1, {}), InvalidArgument);
}

}  // namespace
}  // namespace pose::planning
