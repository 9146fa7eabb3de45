#include "pose/map/map_export.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "pose/core/error.hpp"

namespace pose::map {
namespace {

#pragma pack(push, 1)
struct PlyVertex {
  float x, y, z;
  uint8_t r, g, b;
};
#pragma pack(pop)

/// Blue→red ramp over t in [0, 1] (a "turbo"-like height colouring).
void heightColor(double t, uint8_t* r, uint8_t* g, uint8_t* b) {
  t = std::clamp(t, 0.0, 1.0);
  *r = static_cast<uint8_t>(255.0 * std::clamp(1.5 - std::abs(4.0 * t - 3.0), 0.0, 1.0));
  *g = static_cast<uint8_t>(255.0 * std::clamp(1.5 - std::abs(4.0 * t - 2.0), 0.0, 1.0));
  *b = static_cast<uint8_t>(255.0 * std::clamp(1.5 - std::abs(4.0 * t - 1.0), 0.0, 1.0));
}

}  // namespace

std::string voxelsPly(const OccupancyMap& map, VoxelState state, size_t* count) {
  std::vector<PlyVertex> vertices;
  double z_min = INFINITY, z_max = -INFINITY;
  map.forEachKnownVoxel([&](const VoxelKey& key, int16_t raw) {
    if (map.stateOf(raw) != state) return;
    const Vector3d c = map.centerOf(key);
    vertices.push_back({static_cast<float>(c.x()), static_cast<float>(c.y()),
                        static_cast<float>(c.z()), 0, 0, 0});
    z_min = std::min(z_min, c.z());
    z_max = std::max(z_max, c.z());
  });
  const double span = std::max(z_max - z_min, 1e-9);
  for (PlyVertex& v : vertices) heightColor((v.z - z_min) / span, &v.r, &v.g, &v.b);

  std::ostringstream out;
  out << "ply\nformat binary_little_endian 1.0\n"
      << "comment POSE occupancy map voxel centres, resolution " << map.resolution() << " m\n"
      << "element vertex " << vertices.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  out.write(reinterpret_cast<const char*>(vertices.data()),
            static_cast<std::streamsize>(vertices.size() * sizeof(PlyVertex)));
  if (count != nullptr) *count = vertices.size();
  return out.str();
}

size_t writeVoxelsPly(const OccupancyMap& map, VoxelState state, const std::filesystem::path& path) {
  size_t n = 0;
  const std::string bytes = voxelsPly(map, state, &n);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError("cannot open '" + path.string() + "' for writing");
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw IoError("write failed for '" + path.string() + "'");
  return n;
}

}  // namespace pose::map
