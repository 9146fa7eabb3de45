#pragma once
/// A simulated environment as loaded from a scene file (`scenes/*.yaml`, see
/// docs/scenes.md): floor bounds, perimeter walls, start poses and objects built from
/// primitives (box, cylinder), composites of them, or imported meshes. Plain data; the
/// loader validates it, buildScene() turns it into a ray-castable world.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pose/core/types.hpp"
#include "pose/raycast/triangle_mesh.hpp"

namespace pose::sim {

/// One primitive of an object, in the object frame (x forward, z up, base at z = 0).
struct PartSpec {
  enum class Shape : uint8_t { kBox, kCylinder };
  std::string name;
  Shape shape = Shape::kBox;
  Vector3d size_m = Vector3d::Ones();  ///< box: full extents; cylinder: (2r, 2r, height)
  Vector3d center_O = Vector3d::Zero();
  double yaw_rad = 0.0;                ///< about the part's z axis
};

/// Planar pose of an object or robot: position (z = base height) and heading.
struct PlanarPose {
  double x_m = 0.0, y_m = 0.0, z_m = 0.0, yaw_rad = 0.0;
  Isometry3d isometry() const;
};

struct ObjectSpec {
  std::string name;
  uint32_t instance_id = 0;      ///< unique per scene, > 0 (0 is the background)
  std::string semantic_class;    ///< e.g. "forklift", "rack", "wall"
  bool target = false;           ///< an inspection target (counts for C_o)
  PlanarPose pose;
  Vector3d scale = Vector3d::Ones();
  std::vector<PartSpec> parts;   ///< composite (or a single primitive)
  std::string mesh_path;         ///< imported mesh file (absolute); empty if none
  std::shared_ptr<const raycast::TriangleMesh> mesh_O;  ///< imported mesh, object frame (z up, m)
  /// How the mesh file's axes and unit were applied, e.g. "Y_UP (the glTF convention), 1 m
  /// per unit (the glTF convention)"; empty without a mesh.
  std::string mesh_frame;

  /// The object's surface in the world frame (parts, or the scaled and posed mesh).
  raycast::TriangleMesh worldMesh() const;
  /// Highest point of the object (m).
  double topHeight() const;
};

/// Largest scene a file may describe (the paper's largest building is 39 x 57 x 8 m; the
/// planning server's default session bounds are 500 x 500 x 100 m).
inline constexpr double kMaxSceneSideM = 1000.0;
inline constexpr double kMaxSceneHeightM = 100.0;

struct SceneSpec {
  std::string name;
  std::string source;        ///< file it was loaded from (for messages)
  std::string profile = "sim";  ///< parameter profile: "sim" or "real" (DESIGN.md §4)
  Eigen::Vector2d size_m = Eigen::Vector2d(10, 10);  ///< floor spans [0, sx] × [0, sy]
  double height_m = 6.0;     ///< wall height (and the top of the scene volume)
  double wall_thickness_m = 0.2;
  std::vector<PlanarPose> starts;
  std::vector<ObjectSpec> objects;

  /// Inner volume: [0, sx] × [0, sy] × [0, height].
  AlignedBox3d bounds() const {
    return AlignedBox3d(Vector3d::Zero(), Vector3d(size_m.x(), size_m.y(), height_m));
  }
  const ObjectSpec* find(uint32_t instance_id) const;
};

/// Parses scene YAML; `source` names the text in errors, `base_dir` resolves relative mesh
/// paths. Throws FormatError naming the file and the object for: unknown or missing keys,
/// bad values, unknown templates, duplicated instance ids, objects outside the bounds (for a
/// mesh: with the up axis and unit applied and the `up_axis:` / `unit:` overrides that would
/// make it fit), and mesh files that do not exist or cannot be read.
SceneSpec parseScene(const std::string& yaml_text, const std::string& source,
                     const std::string& base_dir);
/// Reads and parses a scene file (IoError if unreadable).
SceneSpec loadSceneFile(const std::string& path);

/// Folder of the built-in scenes: $POSE_SCENES_DIR if set, else the source tree's scenes/.
std::string builtinScenesDir();
/// Loads built-in scene `name` ("warehouse", "factory_a", "factory_b", "machine_shop", "depot").
SceneSpec loadBuiltinScene(const std::string& name);
/// Names of the built-in scenes.
std::vector<std::string> builtinSceneNames();

}  // namespace pose::sim
