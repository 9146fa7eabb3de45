#include "pose/sim/view3d_data.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <set>
#include <tuple>
#include <unordered_map>
#include <unordered_set>

#include <nlohmann/json.hpp>

#include "pose/core/base64.hpp"
#include "pose/core/error.hpp"
#include "pose/sim/viewpoint_marks.hpp"

namespace pose::sim {
namespace {

/// A binary buffer entry: values little-endian, zlib-compressed, base64.
template <typename T>
nlohmann::ordered_json buffer(const std::vector<T>& values, const char* type, int components) {
  const auto* bytes = reinterpret_cast<const Bytef*>(values.data());
  const uLong n = static_cast<uLong>(values.size() * sizeof(T));
  uLongf packed_n = compressBound(n);
  std::vector<uint8_t> packed(packed_n);
  if (compress2(packed.data(), &packed_n, bytes, n, 6) != Z_OK) throw IoError("view3d data: zlib compress2 failed");
  return {{"type", type},
          {"components", components},
          {"count", values.size() / static_cast<size_t>(components)},
          {"encoding", "deflate-base64"},
          {"data", base64Encode(packed.data(), packed_n)}};
}


nlohmann::ordered_json objectsJson(const MissionResult& r, const SimWorld& world,
                                   const std::vector<semantic::OrientedBox>& boxes,
                                   std::unordered_map<uint64_t, uint16_t>* object_of) {
  std::set<std::string> target_classes;
  for (const ObjectSpec& o : world.spec.objects) {
    if (o.target) target_classes.insert(o.semantic_class);
  }
  nlohmann::ordered_json objects = nlohmann::ordered_json::array();
  if (!r.outputs.objects) return objects;
  for (size_t i = 0; i < r.outputs.objects->objects().size(); ++i) {
    const auto& o = r.outputs.objects->objects()[i];
    const std::string cls =
        o->classId() < world.class_names.size() ? world.class_names[o->classId()] : std::to_string(o->classId());
    const semantic::OrientedBox& b = boxes[i];
    nlohmann::ordered_json axes = nlohmann::ordered_json::array();
    for (int c = 0; c < 3; ++c) axes.push_back({b.axes(0, c), b.axes(1, c), b.axes(2, c)});
    objects.push_back({{"id", o->id()},
                       {"class", cls},
                       {"target", target_classes.count(cls) > 0},
                       {"voxels", o->voxelCount()},
                       {"center", {b.center.x(), b.center.y(), b.center.z()}},
                       {"axes", axes},
                       {"size", {b.size.x(), b.size.y(), b.size.z()}}});
    const auto index = static_cast<uint16_t>(std::min<size_t>(objects.size(), UINT16_MAX));
    for (const map::VoxelKey& k : o->voxels()) (*object_of)[map::packVoxelKey(k)] = index;
  }
  return objects;
}

/// Occupied voxels of the map, plus object voxels the map does not hold occupied (a model
/// keeps what fusion saw even where later scans cleared the cell), sorted by (z, y, x); and
/// parallel to them the object each belongs to.
void voxelBuffers(const map::OccupancyMap& occupancy, const std::unordered_map<uint64_t, uint16_t>& object_of,
                  std::vector<int32_t>* voxel_keys, std::vector<uint16_t>* voxel_object) {
  std::vector<std::array<int32_t, 3>> keys;
  occupancy.forEachKnownVoxel([&](const map::VoxelKey& key, int16_t raw) {
    if (occupancy.stateOf(raw) == map::VoxelState::kOccupied) keys.push_back({key.x(), key.y(), key.z()});
  });
  {
    std::unordered_set<uint64_t> in_map;
    for (const auto& k : keys) in_map.insert(map::packVoxelKey(map::VoxelKey(k[0], k[1], k[2])));
    for (const auto& [packed, index] : object_of) {
      if (in_map.count(packed) > 0) continue;
      const map::VoxelKey k = map::unpackVoxelKey(packed);
      keys.push_back({k.x(), k.y(), k.z()});
    }
  }
  std::sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) {
    return std::tie(a[2], a[1], a[0]) < std::tie(b[2], b[1], b[0]);
  });
  voxel_keys->reserve(keys.size() * 3);
  voxel_object->reserve(keys.size());
  for (const auto& k : keys) {
    voxel_keys->insert(voxel_keys->end(), k.begin(), k.end());
    const auto it = object_of.find(map::packVoxelKey(map::VoxelKey(k[0], k[1], k[2])));
    voxel_object->push_back(it == object_of.end() ? 0 : it->second);
  }
}

}  // namespace

std::string view3dDataJs(const MissionResult& r, const SimWorld& world, const std::vector<semantic::OrientedBox>& boxes) {
  if (!r.outputs.map) throw InvalidArgument("view3dDataJs: the mission result has no map");
  const size_t n_objects = r.outputs.objects ? r.outputs.objects->objects().size() : 0;
  if (boxes.size() != n_objects) {
    throw InvalidArgument("view3dDataJs: " + std::to_string(boxes.size()) + " oriented boxes for " +
                          std::to_string(n_objects) + " objects");
  }
  nlohmann::ordered_json j;
  j["format"] = "pose-view3d";
  j["version"] = 1;
  j["scene"] = r.metrics.scene;
  j["method"] = r.metrics.method;
  j["seed"] = r.metrics.seed;
  j["size_m"] = {world.spec.size_m.x(), world.spec.size_m.y(), world.spec.height_m};
  j["resolution_m"] = r.outputs.map->resolution();
  j["t_end_s"] = r.metrics.t_end_s;
  j["t_eff_s"] = r.metrics.t_eff_s;
  j["l_eff_m"] = r.metrics.l_eff_m;
  j["n_post"] = r.metrics.n_post;
  j["c_o"] = r.metrics.c_o;
  j["c_s"] = r.metrics.c_s;

  // Objects, and which object (1-based index into "objects"; 0: none) each voxel key belongs to.
  std::unordered_map<uint64_t, uint16_t> object_of;
  j["objects"] = objectsJson(r, world, boxes, &object_of);
  std::vector<int32_t> voxel_keys;
  std::vector<uint16_t> voxel_object;
  voxelBuffers(*r.outputs.map, object_of, &voxel_keys, &voxel_object);

  std::vector<double> track;
  for (const TrackPoint& p : r.outputs.track) {
    const robot::BodyState& s = p.state;
    track.insert(track.end(), {p.t_s, s.x_m, s.y_m, s.yaw_rad, s.pitch_rad, s.roll_rad});
  }
  std::vector<double> series;
  for (const TimeSample& s : r.metrics.timeseries) {
    series.insert(series.end(), {s.t_s, s.c_o, s.c_s, s.dist_m, static_cast<double>(s.n_post)});
  }
  nlohmann::ordered_json postures = nlohmann::ordered_json::array();
  for (const ExecutedPosture& p : r.outputs.postures) {
    postures.push_back({{"t", p.t_s}, {"x", p.state.x_m}, {"y", p.state.y_m}, {"yaw", p.state.yaw_rad},
                        {"pitch", p.state.pitch_rad}, {"roll", p.state.roll_rad}});
  }
  j["postures"] = postures;
  nlohmann::ordered_json viewpoints = nlohmann::ordered_json::array();
  for (const ViewpointMark& m : viewpointMarks(r.outputs.events)) {
    viewpoints.push_back({{"t", m.t_s}, {"object", m.object_id}, {"candidate", m.candidate}, {"sector", m.sector},
                          {"x", m.x_m}, {"y", m.y_m}, {"status", toString(m.status)}});
  }
  j["viewpoints"] = viewpoints;
  j["buffers"] = {{"voxels", buffer(voxel_keys, "int32", 3)},
                  {"voxel_object", buffer(voxel_object, "uint16", 1)},
                  {"track", buffer(track, "float64", 6)},
                  {"timeseries", buffer(series, "float64", 5)}};
  return "// POSE mission data for the 3D view of report.html (format: pose/sim/view3d_data.hpp)\n"
         "window.POSE_VIEW3D = " + j.dump() + ";\n";
}

}  // namespace pose::sim
