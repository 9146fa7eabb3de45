#include "pose/raycast/triangle_mesh.hpp"

#include <cmath>

#include "pose/core/error.hpp"

namespace pose::raycast {

void TriangleMesh::append(const TriangleMesh& other) {
  const auto base = static_cast<uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const Triangle& t : other.triangles) triangles.push_back(t.array() + base);
}

void TriangleMesh::transform(const Isometry3d& T) {
  const Eigen::Isometry3f Tf = T.cast<float>();
  for (Vector3f& v : vertices) v = Tf * v;
}

AlignedBox3f TriangleMesh::bounds() const {
  AlignedBox3f box;
  for (const Vector3f& v : vertices) box.extend(v);
  return box;
}

TriangleMesh makeBoxMesh(const Vector3d& size_m) {
  requireArgument((size_m.array() > 0.0).all() && size_m.allFinite(), "makeBoxMesh",
                  "size_m.minCoeff()", size_m.minCoeff(), "every side must be finite and > 0");
  const Vector3f h = (0.5 * size_m).cast<float>();
  TriangleMesh m;
  for (int i = 0; i < 8; ++i) {
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(),
                            (i & 4) ? h.z() : -h.z());
  }
  // Two triangles per face, counter-clockwise seen from outside.
  const uint32_t faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    m.triangles.emplace_back(f[0], f[1], f[2]);
    m.triangles.emplace_back(f[0], f[2], f[3]);
  }
  return m;
}

TriangleMesh makeBoxMesh(const Vector3d& size_m, const Isometry3d& T_W_B) {
  TriangleMesh m = makeBoxMesh(size_m);
  m.transform(T_W_B);
  return m;
}

TriangleMesh makeCylinderMesh(double radius_m, double height_m, int segments) {
  requireArgument(radius_m > 0.0 && std::isfinite(radius_m), "makeCylinderMesh", "radius_m",
                  radius_m, "must be finite and > 0");
  requireArgument(height_m > 0.0 && std::isfinite(height_m), "makeCylinderMesh", "height_m",
                  height_m, "must be finite and > 0");
  requireArgument(segments >= 3, "makeCylinderMesh", "segments", segments, "must be >= 3");
  TriangleMesh m;
  const auto h = static_cast<float>(0.5 * height_m);
  const auto n = static_cast<uint32_t>(segments);
  for (uint32_t i = 0; i < n; ++i) {
    const double a = 2.0 * kPi * i / n;
    const auto x = static_cast<float>(radius_m * std::cos(a));
    const auto y = static_cast<float>(radius_m * std::sin(a));
    m.vertices.emplace_back(x, y, -h);
    m.vertices.emplace_back(x, y, h);
  }
  const uint32_t bottom = 2 * n, top = 2 * n + 1;
  m.vertices.emplace_back(0.0f, 0.0f, -h);
  m.vertices.emplace_back(0.0f, 0.0f, h);
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t j = (i + 1) % n;
    m.triangles.emplace_back(2 * i, 2 * j, 2 * j + 1);
    m.triangles.emplace_back(2 * i, 2 * j + 1, 2 * i + 1);
    m.triangles.emplace_back(bottom, 2 * j, 2 * i);
    m.triangles.emplace_back(top, 2 * i + 1, 2 * j + 1);
  }
  return m;
}

}  // namespace pose::raycast
