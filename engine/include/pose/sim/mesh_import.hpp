#pragma once
/// Triangle meshes from files (OBJ, PLY, STL, DAE, glTF, ... through Assimp).
#include <string>

#include "pose/raycast/triangle_mesh.hpp"

namespace pose::sim {

/// All meshes of the file merged into one, in the file's frame and units (metres assumed).
/// Throws IoError if the file is missing, FormatError if Assimp cannot read it or it holds
/// no triangles; the message names the file.
raycast::TriangleMesh importMesh(const std::string& path);

}  // namespace pose::sim
