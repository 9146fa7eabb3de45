#pragma once
/// JSON encodings of the Foxglove message schemas the recordings use (field names and
/// meanings: https://docs.foxglove.dev/docs/visualization/message-schemas), so that
/// Foxglove opens a recording without plugins. Bytes fields are base64 strings, times
/// {sec, nsec}, poses {position {x, y, z}, orientation {x, y, z, w}}. Each builder returns
/// the message as JSON text, every field of the schema present.
///
/// schemaJson(name) is the JSON Schema written into the MCAP Schema record of `name`: ours,
/// listing the top-level fields and their types and marking the base64 fields
/// (contentEncoding), which is what viewers need to decode them. tests/record checks every
/// message against the schemas Foxglove publishes (npm @foxglove/schemas).
#include <cstdint>
#include <string>
#include <vector>

#include "pose/core/types.hpp"

namespace pose::record::foxglove {

struct Color {
  double r = 1, g = 1, b = 1, a = 1;
};

/// foxglove.PointCloud of points (x, y, z float32) in `frame_id`, at the identity pose.
std::string pointCloud(double t_s, const std::string& frame_id, const std::vector<Vector3f>& points);
/// foxglove.CompressedImage; `format` "jpeg" or "png".
std::string compressedImage(double t_s, const std::string& frame_id, const std::vector<uint8_t>& bytes,
                            const std::string& format);
/// foxglove.FrameTransform: the pose of `child` in `parent` (T_parent_child).
std::string frameTransform(double t_s, const std::string& parent, const std::string& child, const Isometry3d& T);
/// foxglove.PoseInFrame.
std::string poseInFrame(double t_s, const std::string& frame_id, const Isometry3d& pose);
/// foxglove.Log; `level` 1 debug, 2 info, 3 warning, 4 error, 5 fatal.
std::string log(double t_s, int level, const std::string& message, const std::string& name);

/// Primitives of one foxglove.SceneEntity (what the recordings draw).
struct SceneCube {
  Isometry3d pose = Isometry3d::Identity();
  Vector3d size = Vector3d::Ones();
  Color color;
};
struct SceneArrow {
  Isometry3d pose = Isometry3d::Identity();  ///< the arrow points along the pose's +x
  double shaft_length = 0.6, shaft_diameter = 0.06, head_length = 0.2, head_diameter = 0.15;
  Color color;
};
struct SceneText {
  Isometry3d pose = Isometry3d::Identity();
  std::string text;
  double font_size = 14;  ///< pixels (scale invariant)
  Color color;
};
struct SceneEntity {
  std::string id, frame_id = "world";
  std::vector<SceneCube> cubes;
  std::vector<SceneArrow> arrows;
  std::vector<SceneText> texts;
};
/// foxglove.SceneUpdate adding or replacing `entities` (lifetime 0: until replaced), after
/// deleting the entities named in `deleted_ids`.
std::string sceneUpdate(double t_s, const std::vector<SceneEntity>& entities,
                        const std::vector<std::string>& deleted_ids = {});

/// Our JSON Schema for `name` (one of the names above, e.g. "foxglove.PointCloud", or
/// "pose.CoverageSample"); throws InvalidArgument for another name.
std::string schemaJson(const std::string& name);

}  // namespace pose::record::foxglove
