#pragma once
/// Ray casting against triangle meshes and analytic spheres on Embree 3.
///
/// The only wrapper around Embree: no RTC type appears in any other header. Build the scene
/// with add*() calls, commit(), then cast rays from any number of threads.
/// Thread safety: add*() and commit() need exclusive access; castRay()/castRays() are
/// thread-safe after commit().
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "pose/core/types.hpp"
#include "pose/raycast/triangle_mesh.hpp"

namespace pose::raycast {

/// Semantic labels carried by every geometry (returned with each hit).
struct GeometryLabel {
  uint32_t instance_id = 0;     ///< object instance (0 = background)
  uint16_t semantic_class = 0;  ///< class index (0 = background)
};

/// One ray's result; `hit()` is false when nothing lies within the range.
struct MeshHit {
  float distance_m = std::numeric_limits<float>::infinity();
  Vector3f normal_W = Vector3f::Zero();  ///< unit geometric normal facing the ray origin
  uint32_t geometry_id = kNoGeometry;
  uint32_t instance_id = 0;
  uint16_t semantic_class = 0;
  bool hit() const { return geometry_id != kNoGeometry; }
  static constexpr uint32_t kNoGeometry = std::numeric_limits<uint32_t>::max();
};

class MeshScene {
 public:
  MeshScene();
  ~MeshScene();
  MeshScene(MeshScene&&) noexcept;
  MeshScene& operator=(MeshScene&&) noexcept;
  MeshScene(const MeshScene&) = delete;
  MeshScene& operator=(const MeshScene&) = delete;

  /// Adds a world-frame triangle mesh; returns its geometry id. Throws InvalidArgument for an
  /// empty mesh, non-finite vertices or out-of-range indices.
  uint32_t addMesh(const TriangleMesh& mesh_W, const GeometryLabel& label);
  /// Adds analytic spheres (centre xyz, radius w, metres) as one geometry.
  uint32_t addSpheres(std::span<const Vector4f> centers_radii_W, const GeometryLabel& label);
  /// Builds the acceleration structure; call after the last add*() and before casting.
  void commit();
  bool committed() const;

  /// Closest hit along origin + t·direction for t in (0, max_range_m]; direction is
  /// normalised here.
  MeshHit castRay(const Vector3f& origin_W, const Vector3f& direction_W, float max_range_m) const;
  /// Casts rays from one origin, in parallel (oneTBB); hits_out.size() == directions_W.size().
  void castRays(const Vector3f& origin_W, std::span<const Vector3f> directions_W,
                float max_range_m, std::span<MeshHit> hits_out) const;

  size_t numGeometries() const;
  const GeometryLabel& label(uint32_t geometry_id) const;
  /// World-frame bounds of everything added.
  AlignedBox3f bounds() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pose::raycast
