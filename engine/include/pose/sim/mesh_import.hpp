#pragma once
/// Triangle meshes from files (OBJ, PLY, STL, DAE, glTF, FBX, ... through Assimp), turned into
/// the scene's frame: z up, metres.
///
/// The up axis and unit come from what the file declares: Collada's <up_axis> and
/// <unit meter=...> (Y_UP when absent, as the Collada spec says), glTF's convention (y up,
/// metres), FBX's GlobalSettings (UpAxis, FrontAxis, CoordAxis with their signs and
/// UnitScaleFactor in centimetres). Formats that declare nothing (OBJ, PLY, STL, ...) are
/// taken as z up in metres. MeshImportOptions overrides either (the scene file's per-object
/// `up_axis:` and `unit:`). A y-up file is turned by (x, y, z) → (x, −z, y), an x-up one by
/// (x, y, z) → (−y, −z, x): rotations, so the model is never mirrored.
#include <optional>
#include <string>

#include "pose/core/types.hpp"
#include "pose/raycast/triangle_mesh.hpp"

namespace pose::sim {

enum class UpAxis { kX, kY, kZ };
/// "X_UP", "Y_UP", "Z_UP".
std::string upAxisName(UpAxis axis);
/// Parses "X_UP" / "Y_UP" / "Z_UP" (also "x", "y", "z", any case); nothing for anything else.
std::optional<UpAxis> parseUpAxis(const std::string& text);
/// The rotation taking a file whose up axis is `axis` into the z-up frame.
Matrix3d upAxisToZ(UpAxis axis);

struct MeshImportOptions {
  std::optional<UpAxis> up_axis;  ///< replaces the file's up axis
  std::optional<double> unit_m;   ///< metres per file unit, replaces the file's unit (> 0)
};

/// How a file was turned into the scene frame.
struct MeshFrame {
  std::string format;        ///< "Collada", "glTF", "FBX", or the file's extension
  std::string up_axis;       ///< e.g. "Y_UP" (for FBX with its sign, e.g. "-Z_UP")
  std::string up_source;     ///< "declared by the file", "the glTF convention", "assumed", "override"
  double unit_m = 1.0;       ///< metres per file unit applied
  std::string unit_source;
  Matrix3d R_S_F = Matrix3d::Identity();  ///< file axes → scene axes (before the unit)
  /// "Y_UP (the glTF convention), 1 m per unit (the glTF convention)".
  std::string describe() const;
};

struct ImportedMesh {
  raycast::TriangleMesh mesh;    ///< in the scene frame: z up, metres
  raycast::TriangleMesh raw;     ///< as Assimp read it (file axes and units)
  double raw_unit_m = 1.0;       ///< the unit Assimp already applied to `raw` (Collada's)
  MeshFrame frame;
};

/// All meshes of the file merged into one (each of the file's meshes keeps its own vertices),
/// turned into the scene frame. Throws IoError if the file is missing, FormatError if Assimp
/// cannot read it or it holds no triangles, InvalidArgument for a non-positive unit override;
/// the message names the file.
ImportedMesh importMeshFile(const std::string& path, const MeshImportOptions& options = {});
/// importMeshFile(path).mesh.
raycast::TriangleMesh importMesh(const std::string& path);

/// `raw` of an import as it would be with another up axis and unit (for suggestions).
raycast::TriangleMesh reframe(const ImportedMesh& imported, UpAxis up_axis, double unit_m);

}  // namespace pose::sim
