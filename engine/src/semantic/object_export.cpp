// PCL I/O for the object clouds; nlohmann-json for the summary.
#include "pose/semantic/object_export.hpp"

#include <nlohmann/json.hpp>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include "pose/core/error.hpp"
#include "pose/core/random.hpp"

namespace pose::semantic {

std::vector<OrientedBox> orientedBoxes(const ObjectMap& objects) {
  std::vector<OrientedBox> boxes;
  boxes.reserve(objects.objects().size());
  for (const auto& o : objects.objects()) boxes.push_back(o->orientedBox());
  return boxes;
}

std::string objectsJson(const ObjectMap& objects, const std::vector<std::string>& class_names) {
  return objectsJson(objects, class_names, orientedBoxes(objects));
}

std::string objectsJson(const ObjectMap& objects, const std::vector<std::string>& class_names,
                        const std::vector<OrientedBox>& boxes) {
  if (boxes.size() != objects.objects().size()) {
    throw InvalidArgument("objectsJson: " + std::to_string(boxes.size()) + " oriented boxes for " +
                          std::to_string(objects.objects().size()) + " objects");
  }
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (size_t i = 0; i < objects.objects().size(); ++i) {
    const auto& o = objects.objects()[i];
    const Vector3d c = o->centroid();
    const AlignedBox3d b = o->box();
    const OrientedBox& obb = boxes[i];
    nlohmann::ordered_json sectors = nlohmann::ordered_json::array();
    for (size_t s = 0; s < o->sectors().size(); ++s) {
      const SectorStats& st = o->sectors()[s];
      sectors.push_back({{"sector", s},
                         {"seen", st.seen},
                         {"observations", st.observations},
                         {"points", st.points},
                         {"new_voxels", st.new_voxels},
                         {"key_frame_mask_px", st.key_frame.mask_pixels},
                         {"key_frame_t_s", st.key_frame.t_s}});
    }
    list.push_back({{"id", o->id()},
                    {"class", o->classId() < class_names.size() ? class_names[o->classId()] : std::to_string(o->classId())},
                    {"centroid_m", {c.x(), c.y(), c.z()}},
                    {"box_min_m", {b.min().x(), b.min().y(), b.min().z()}},
                    {"box_size_m", {b.sizes().x(), b.sizes().y(), b.sizes().z()}},
                    {"oriented_box_size_m", {obb.size.x(), obb.size.y(), obb.size.z()}},
                    {"voxels", o->voxelCount()},
                    {"cloud_points", o->cloud().size()},
                    {"observations", o->observations()},
                    {"sectors", sectors}});
  }
  return nlohmann::ordered_json{{"objects", list}}.dump(2) + "\n";
}

void writeObjectClouds(const ObjectMap& objects, const std::filesystem::path& stem) {
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  for (const auto& o : objects.objects()) {
    const uint64_t h = mix64(o->id());
    for (const Vector3f& p : o->cloud()) {
      pcl::PointXYZRGB q(static_cast<uint8_t>(64 + h % 192), static_cast<uint8_t>(64 + (h >> 8) % 192),
                         static_cast<uint8_t>(64 + (h >> 16) % 192));
      q.x = p.x();
      q.y = p.y();
      q.z = p.z();
      cloud.push_back(q);
    }
  }
  if (cloud.empty()) return;  // no object yet: PCL cannot write an empty cloud
  const std::string ply = stem.string() + ".ply", pcd = stem.string() + ".pcd";
  if (pcl::io::savePLYFileBinary(ply, cloud) != 0 || pcl::io::savePCDFileBinary(pcd, cloud) != 0) {
    throw IoError("cannot write '" + ply + "' / '" + pcd + "'");
  }
}

}  // namespace pose::semantic
