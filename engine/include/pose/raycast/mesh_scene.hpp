#pragma once
/// Ray casting against triangle meshes and analytic spheres on Embree 3.
///
/// The only wrapper around Embree: no RTC type appears in any other header. Build the scene
/// with add*() calls, commit(), then cast rays from any number of threads.
/// Thread safety: add*() and commit() need exclusive access; castRay()/castRays()/
/// castRayPackets() are thread-safe after commit().
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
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

struct MeshSceneOptions {
  /// Embree device configuration (rtcNewDevice's string), e.g. "isa=sse2" to force an
  /// instruction set the CPU has (Embree ignores keys and values it does not know); empty:
  /// Embree's defaults (the best the CPU has).
  std::string embree_config;
};

class MeshScene {
 public:
  MeshScene();
  /// Throws Error if Embree refuses the configuration (e.g. an instruction set the CPU lacks).
  explicit MeshScene(const MeshSceneOptions& options);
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
  /// Rays per packet of castRayPackets().
  static constexpr size_t kPacketSize = 16;
  /// How a packet traverses the scene.
  enum class PacketTraversal {
    /// Embree's hybrid packet traversal (per-ray node tests): each ray's hit is castRay()'s
    /// for the same ray, bit for bit, in every scene and on every instruction set tested.
    kHybrid,
    /// Embree's frustum traversal for coherent packets (RTC_INTERSECT_CONTEXT_FLAG_COHERENT),
    /// ~2× faster on image tiles; it culls by a packet-wide distance and can end a ray a few
    /// float ulps away from castRay() where coplanar triangles overlap, or, grazing an edge,
    /// on another surface.
    kCoherent,
  };
  /// Casts rays from one origin on the calling thread as packets of kPacketSize (Embree's
  /// rtcIntersect16): directions [16k, 16k + 16) form packet k, so a caller that orders its
  /// rays by image tile gets coherent packets. In a scene with spheres the rays are cast one
  /// by one (Embree's packet kernel for spheres differs from its single-ray kernel in the
  /// last bit). hits_out.size() == directions_W.size().
  void castRayPackets(const Vector3f& origin_W, std::span<const Vector3f> directions_W,
                      float max_range_m, std::span<MeshHit> hits_out,
                      PacketTraversal traversal = PacketTraversal::kHybrid) const;

  size_t numGeometries() const;
  const GeometryLabel& label(uint32_t geometry_id) const;
  /// World-frame bounds of everything added.
  AlignedBox3f bounds() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace pose::raycast
