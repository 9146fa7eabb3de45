#pragma once
/// Export of map voxels for viewers (MeshLab, CloudCompare, Open3D).
#include <filesystem>
#include <string>

#include "pose/map/occupancy_map.hpp"

namespace pose::map {

/// Writes the centres of all voxels in `state` as a binary little-endian PLY point cloud
/// with float x, y, z (metres, world frame) and uchar red, green, blue (coloured by height).
/// Returns the number of points written. Throws IoError.
size_t writeVoxelsPly(const OccupancyMap& map, VoxelState state,
                      const std::filesystem::path& path);

/// The same PLY file's bytes (e.g. for a message); *count = points, when given.
std::string voxelsPly(const OccupancyMap& map, VoxelState state, size_t* count = nullptr);

}  // namespace pose::map
