#include "pose/record/foxglove.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <nlohmann/json.hpp>

#include "pose/core/base64.hpp"
#include "pose/core/error.hpp"

namespace pose::record::foxglove {
namespace {

using Json = nlohmann::ordered_json;

Json time(double t_s) {
  const double s = std::max(0.0, t_s);
  auto sec = static_cast<int64_t>(std::floor(s));
  auto nsec = static_cast<int64_t>(std::llround((s - static_cast<double>(sec)) * 1e9));
  if (nsec >= 1000000000) {
    ++sec;
    nsec -= 1000000000;
  }
  return {{"sec", sec}, {"nsec", nsec}};
}

Json vector3(const Vector3d& v) { return {{"x", v.x()}, {"y", v.y()}, {"z", v.z()}}; }

Json quaternion(const Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}};
}

Json pose(const Isometry3d& T) { return {{"position", vector3(T.translation())}, {"orientation", quaternion(T.linear())}}; }

Json color(const Color& c) { return {{"r", c.r}, {"g", c.g}, {"b", c.b}, {"a", c.a}}; }

/// `j` with a last field "data": base64 of `bytes` (spliced in: no copy through the JSON
/// library's string escaping, which a 200 kB point cloud would pay per character).
std::string withData(const Json& j, const void* bytes, size_t n) {
  std::string s = j.dump();
  s.pop_back();  // the closing brace
  s += ",\"data\":\"";
  s += base64Encode(bytes, n);
  s += "\"}";
  return s;
}

}  // namespace

std::string pointCloud(double t_s, const std::string& frame_id, const std::vector<Vector3f>& points) {
  static_assert(sizeof(Vector3f) == 12, "points are packed x, y, z float32");
  Json fields = Json::array();
  for (int k = 0; k < 3; ++k) {
    fields.push_back({{"name", std::string(1, "xyz"[k])}, {"offset", 4 * k}, {"type", 7}});  // 7: FLOAT32
  }
  const Json j = {{"timestamp", time(t_s)},
                  {"frame_id", frame_id},
                  {"pose", pose(Isometry3d::Identity())},
                  {"point_stride", 12},
                  {"fields", fields}};
  return withData(j, points.data(), points.size() * sizeof(Vector3f));
}

std::string compressedImage(double t_s, const std::string& frame_id, const std::vector<uint8_t>& bytes,
                            const std::string& format) {
  const Json j = {{"timestamp", time(t_s)}, {"frame_id", frame_id}, {"format", format}};
  return withData(j, bytes.data(), bytes.size());
}

std::string frameTransform(double t_s, const std::string& parent, const std::string& child, const Isometry3d& T) {
  return Json{{"timestamp", time(t_s)},
              {"parent_frame_id", parent},
              {"child_frame_id", child},
              {"translation", vector3(T.translation())},
              {"rotation", quaternion(T.linear())}}
      .dump();
}

std::string poseInFrame(double t_s, const std::string& frame_id, const Isometry3d& p) {
  return Json{{"timestamp", time(t_s)}, {"frame_id", frame_id}, {"pose", pose(p)}}.dump();
}

std::string log(double t_s, int level, const std::string& message, const std::string& name) {
  return Json{{"timestamp", time(t_s)}, {"level", level}, {"message", message}, {"name", name}, {"file", ""},
              {"line", 0}}
      .dump();
}

std::string sceneUpdate(double t_s, const std::vector<SceneEntity>& entities, const std::vector<std::string>& deleted_ids) {
  Json deletions = Json::array();
  for (const std::string& id : deleted_ids) {
    deletions.push_back({{"timestamp", time(t_s)}, {"type", 0}, {"id", id}});  // 0: MATCHING_ID
  }
  Json out = Json::array();
  for (const SceneEntity& e : entities) {
    Json cubes = Json::array(), arrows = Json::array(), texts = Json::array();
    for (const SceneCube& c : e.cubes) cubes.push_back({{"pose", pose(c.pose)}, {"size", vector3(c.size)}, {"color", color(c.color)}});
    for (const SceneArrow& a : e.arrows) {
      arrows.push_back({{"pose", pose(a.pose)},
                        {"shaft_length", a.shaft_length},
                        {"shaft_diameter", a.shaft_diameter},
                        {"head_length", a.head_length},
                        {"head_diameter", a.head_diameter},
                        {"color", color(a.color)}});
    }
    for (const SceneText& t : e.texts) {
      texts.push_back({{"pose", pose(t.pose)},
                       {"billboard", true},
                       {"font_size", t.font_size},
                       {"scale_invariant", true},
                       {"color", color(t.color)},
                       {"text", t.text}});
    }
    out.push_back({{"timestamp", time(t_s)},
                   {"frame_id", e.frame_id},
                   {"id", e.id},
                   {"lifetime", {{"sec", 0}, {"nsec", 0}}},
                   {"frame_locked", false},
                   {"metadata", Json::array()},
                   {"arrows", arrows},
                   {"cubes", cubes},
                   {"spheres", Json::array()},
                   {"cylinders", Json::array()},
                   {"lines", Json::array()},
                   {"triangles", Json::array()},
                   {"texts", texts},
                   {"models", Json::array()}});
  }
  return Json{{"deletions", deletions}, {"entities", out}}.dump();
}

std::string schemaJson(const std::string& name) {
  // Top-level fields and their JSON types; "bytes" = base64 string.
  static const std::map<std::string, std::vector<std::pair<std::string, std::string>>> kFields = {
      {"foxglove.PointCloud",
       {{"timestamp", "time"}, {"frame_id", "string"}, {"pose", "object"}, {"point_stride", "integer"},
        {"fields", "array"}, {"data", "bytes"}}},
      {"foxglove.CompressedImage", {{"timestamp", "time"}, {"frame_id", "string"}, {"data", "bytes"}, {"format", "string"}}},
      {"foxglove.FrameTransform",
       {{"timestamp", "time"}, {"parent_frame_id", "string"}, {"child_frame_id", "string"}, {"translation", "object"},
        {"rotation", "object"}}},
      {"foxglove.PoseInFrame", {{"timestamp", "time"}, {"frame_id", "string"}, {"pose", "object"}}},
      {"foxglove.Log",
       {{"timestamp", "time"}, {"level", "integer"}, {"message", "string"}, {"name", "string"}, {"file", "string"},
        {"line", "integer"}}},
      {"foxglove.SceneUpdate", {{"deletions", "array"}, {"entities", "array"}}},
      {"pose.CoverageSample",
       {{"t_s", "number"}, {"c_o", "number"}, {"c_s", "number"}, {"dist_m", "number"}, {"n_post", "integer"}}},
  };
  const auto it = kFields.find(name);
  if (it == kFields.end()) throw InvalidArgument("foxglove::schemaJson: no schema named '" + name + "'");
  Json props = Json::object();
  Json required = Json::array();
  for (const auto& [field, type] : it->second) {
    if (type == "time") {
      props[field] = {{"type", "object"},
                      {"properties", {{"sec", {{"type", "integer"}}}, {"nsec", {{"type", "integer"}}}}}};
    } else if (type == "bytes") {
      props[field] = {{"type", "string"}, {"contentEncoding", "base64"}};
    } else {
      props[field] = {{"type", type}};
    }
    required.push_back(field);
  }
  return Json{{"title", name}, {"type", "object"}, {"properties", props}, {"required", required}}.dump();
}

}  // namespace pose::record::foxglove
