// CGAL is used here only (optimal oriented bounding boxes of object models).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/optimal_bounding_box.h>

#include <Eigen/Eigenvalues>

#include <array>
#include <cmath>

#include "internal/geometry_kernels.hpp"

namespace pose::semantic::internal {

namespace {

/// Box along the principal axes: the fallback for flat or thin point sets, on which the
/// convex hull that CGAL's optimiser starts from is degenerate.
OrientedBox principalAxesBox(const std::vector<Vector3d>& points) {
  Vector3d mean = Vector3d::Zero();
  for (const Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Matrix3d cov = Matrix3d::Zero();
  for (const Vector3d& p : points) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Matrix3d> eig(cov);
  OrientedBox box;
  box.axes = eig.eigenvectors();
  Vector3d lo = Vector3d::Constant(1e300), hi = Vector3d::Constant(-1e300);
  for (const Vector3d& p : points) {
    const Vector3d q = box.axes.transpose() * (p - mean);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  box.size = hi - lo;
  box.center = mean + box.axes * ((lo + hi) / 2);
  return box;
}

}  // namespace

OrientedBox optimalOrientedBox(const std::vector<Vector3d>& points) {
  if (points.empty()) return OrientedBox{};
  const OrientedBox pca = principalAxesBox(points);
  // Flat or thin (any extent under 1 mm), or too few points for a solid hull: PCA box.
  if (points.size() < 8 || pca.size.minCoeff() < 1e-3) return pca;
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Point = Kernel::Point_3;
  std::vector<Point> pts;
  pts.reserve(points.size());
  for (const Vector3d& p : points) pts.emplace_back(p.x(), p.y(), p.z());
  std::array<Point, 8> corners;
  // A fixed seed: CGAL's default draws from a process-wide generator, which made the box of
  // the same points depend on how many boxes were computed before (objects.json differed
  // between a server's export and the robot's).
  CGAL::oriented_bounding_box(pts, corners, CGAL::parameters::use_convex_hull(true).random_seed(1));
  // The three edges at corner 0 are the only mutually orthogonal triple of corner
  // differences (whatever CGAL's corner order); pick it by brute force over 35 triples.
  OrientedBox box;
  auto v = [&](size_t i) { return Vector3d(corners[i].x(), corners[i].y(), corners[i].z()); };
  const Vector3d o = v(0);
  double best = 1e300;
  std::array<Vector3d, 3> edges;
  for (size_t a = 1; a < 8; ++a)
    for (size_t b = a + 1; b < 8; ++b)
      for (size_t c = b + 1; c < 8; ++c) {
        const Vector3d ea = v(a) - o, eb = v(b) - o, ec = v(c) - o;
        const double scale = ea.norm() * eb.norm() * ec.norm() + 1e-300;
        const double err = (std::abs(ea.dot(eb)) * ec.norm() + std::abs(ea.dot(ec)) * eb.norm() +
                            std::abs(eb.dot(ec)) * ea.norm()) / scale;
        if (err < best) {
          best = err;
          edges = {ea, eb, ec};
        }
      }
  for (int i = 0; i < 3; ++i) {
    box.size[i] = edges[static_cast<size_t>(i)].norm();
    box.axes.col(i) = edges[static_cast<size_t>(i)] / std::max(box.size[i], 1e-12);
  }
  box.center = o + (edges[0] + edges[1] + edges[2]) / 2;
  return box;
}

}  // namespace pose::semantic::internal
