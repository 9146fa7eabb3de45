#pragma once
/// Plain indexed triangle meshes and the primitive shapes scenes are built from.
#include <cstdint>
#include <vector>

#include "pose/core/types.hpp"

namespace pose::raycast {

using Triangle = Eigen::Matrix<uint32_t, 3, 1>;  ///< vertex indices, counter-clockwise outward

struct TriangleMesh {
  std::vector<Vector3f> vertices;  ///< metres, in the frame the mesh is given in
  std::vector<Triangle> triangles;

  /// Appends `other` (re-indexing its triangles).
  void append(const TriangleMesh& other);
  /// Applies T to every vertex.
  void transform(const Isometry3d& T);
  AlignedBox3f bounds() const;
};

/// Axis-aligned box of full size `size_m` centred at the origin (12 triangles).
TriangleMesh makeBoxMesh(const Vector3d& size_m);
/// Box of size `size_m` placed by T_W_B (box centre at T's translation).
TriangleMesh makeBoxMesh(const Vector3d& size_m, const Isometry3d& T_W_B);
/// Closed cylinder along z, centred at the origin, `segments` facets around.
TriangleMesh makeCylinderMesh(double radius_m, double height_m, int segments = 24);

}  // namespace pose::raycast
