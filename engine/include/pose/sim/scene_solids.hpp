#pragma once
/// The solid geometry of a scene and its exterior free space, for ground truth (POSE Sec. III,
/// DESIGN.md §6). Ground truth must come from the geometry, not from how a scene was authored:
/// a face of a target counts only where it borders free space that is connected to where the
/// robot can stand, whether the target is made of primitives or of imported meshes.
///
/// Solids: the inside of every primitive (box, cylinder: analytic), the inside of every closed
/// mesh component (a set of triangles connected through shared vertices in which every edge
/// belongs to exactly two triangles; oriented outward here whatever the file's winding), the
/// floor (z < 0) and the perimeter walls (outside the floor in x or y). Open mesh components
/// (any edge with one triangle, or more than two) have no inside: they are surfaces only.
///
/// Exterior free space: a 6-connected flood fill on a grid of `cell_m` cells over the scene
/// volume, from the cells holding the given seeds (the LiDAR above every reachable base
/// position). A cell is blocked when its centre lies inside a solid or an open surface passes
/// through it. Free space the fill does not reach is enclosed (inside an open box, a sealed
/// room).
#include <cstdint>
#include <memory>
#include <vector>

#include "pose/core/types.hpp"
#include "pose/raycast/triangle_mesh.hpp"
#include "pose/sim/sim_world.hpp"

namespace pose::sim {

/// A closed triangle surface with a strict point-inside test (points on the surface are
/// outside, as for the primitives).
class ClosedSurface {
 public:
  /// `triangles` index `vertices_W`; they must form a closed component (see scene_solids.hpp).
  /// The winding is made consistent and outward here.
  ClosedSurface(const std::vector<Vector3f>& vertices_W, std::vector<raycast::Triangle> triangles);
  ~ClosedSurface();
  ClosedSurface(ClosedSurface&&) noexcept;
  ClosedSurface& operator=(ClosedSurface&&) noexcept;

  /// Strictly inside: not within 1e-7 m of a triangle, and an odd number of crossings of the
  /// upward vertical ray (each point of the plane owned by exactly one projected triangle).
  bool contains(const Vector3d& p_W) const;
  /// z of every crossing of the vertical line through (x, y), ascending (same ownership rule).
  std::vector<double> crossings(double x_m, double y_m) const;
  const AlignedBox3d& box() const { return box_; }
  /// The triangles, outward counter-clockwise.
  const std::vector<raycast::Triangle>& triangles() const;

 private:
  struct Index;
  std::unique_ptr<Index> index_;
  AlignedBox3d box_;
};

/// One triangle of an object's surface as ground truth samples it.
struct SurfaceTriangle {
  Vector3d a_W, b_W, c_W;  ///< counter-clockwise seen from outside (where known)
  bool two_sided = false;  ///< an open component: either side may face free space
};

/// Splits a mesh into components connected through shared vertex indices and sorts them into
/// closed (outward-oriented) and open ones.
struct MeshComponents {
  std::vector<std::vector<raycast::Triangle>> closed, open;
};
MeshComponents splitComponents(const raycast::TriangleMesh& mesh);

struct SceneSolidsOptions {
  double cell_m = 0.05;  ///< flood-fill cell (half the map resolution by default)
};

/// Most cells the flood fill's grid may have (two bit grids: 2 GiB); a larger scene or a
/// finer cell is refused with InvalidArgument before anything is allocated.
inline constexpr uint64_t kMaxFloodCells = uint64_t{1} << 33;

/// Where a point lies with respect to the exterior free space.
enum class Exterior : uint8_t {
  kExterior,    ///< a grid cell next to it, reached without crossing geometry, is exterior
  kEnclosed,    ///< the free cells next to it are not connected to the robot's space
  kUnresolved,  ///< no free cell centre next to it is in sight (a gap narrower than a cell)
};

class SceneSolids {
 public:
  /// `seeds_W`: points in the robot's free space (LiDAR positions above reachable cells).
  SceneSolids(const SimWorld& world, const std::vector<Vector3d>& seeds_W, const SceneSolidsOptions& options = {});
  ~SceneSolids();
  SceneSolids(const SceneSolids&) = delete;
  SceneSolids& operator=(const SceneSolids&) = delete;

  /// Strictly inside a solid (primitive, closed mesh component, floor, perimeter wall).
  bool insideSolid(const Vector3d& p_W) const;
  /// Whether free point q belongs to the exterior free space (see Exterior).
  Exterior exterior(const Vector3d& q_W) const;
  /// The surface of object `i` (world.spec.objects order) as ground truth samples it:
  /// primitives and closed components one-sided, open components two-sided.
  const std::vector<SurfaceTriangle>& surface(size_t object_index) const;

  size_t closedComponents() const { return closed_count_; }
  size_t openComponents() const { return open_count_; }
  size_t exteriorCells() const { return exterior_cells_; }
  size_t blockedCells() const { return blocked_cells_; }

 private:
  struct Grid;
  struct Solids;
  bool blocked(const Eigen::Vector3i& c) const;
  bool isExterior(const Eigen::Vector3i& c) const;

  const SimWorld* world_;
  std::unique_ptr<Solids> solids_;
  std::unique_ptr<Grid> grid_;
  std::vector<std::vector<SurfaceTriangle>> surfaces_;
  size_t closed_count_ = 0, open_count_ = 0, exterior_cells_ = 0, blocked_cells_ = 0;
};

}  // namespace pose::sim
