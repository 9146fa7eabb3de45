#pragma once
/// Conversions between the engine's types and the pose.v1 wire messages, shared by the
/// server (decoding, with validation) and the clients (encoding). Every decoder throws
/// InvalidArgument naming the message field that is wrong, so the server can answer
/// INVALID_ARGUMENT with a readable reason.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "pose/core/types.hpp"
#include "pose/robot/body_state.hpp"
#include "pose/robot/command.hpp"
#include "pose/robot/detection_mask.hpp"
#include "pose/v1/pose.pb.h"

namespace pose::wire {

// --- geometry ---------------------------------------------------------------------------
v1::Vector3 toWire(const Vector3d& v);
/// Throws for a non-finite component.
Vector3d fromWire(const v1::Vector3& v, const std::string& field);
v1::Pose toWire(const Isometry3d& T);
/// Throws for a non-finite value or a quaternion far from unit length (|‖q‖ − 1| > 1e-3;
/// closer ones are normalised). An unset orientation is the identity.
Isometry3d fromWire(const v1::Pose& p, const std::string& field);
/// An axis-aligned box; throws when min > max anywhere or a value is not finite.
AlignedBox3d boxFromWire(const v1::Box& b, const std::string& field);
v1::Box toWire(const AlignedBox3d& b);

v1::BodyState toWire(const robot::BodyState& s);
/// Throws for a non-finite value, naming `field`.x etc.
robot::BodyState fromWire(const v1::BodyState& s, const std::string& field);

// --- point clouds -----------------------------------------------------------------------
/// Packs points as FLOAT32 x, y, z records (12 bytes each), world frame.
void encodePoints(std::span<const Vector3f> points_W, const Vector3d& origin_W, v1::PointCloud* out);
/// Unpacks x, y, z (FLOAT32 or FLOAT64 fields, any record layout) into the world frame
/// (applying sensor_pose when points_in_sensor_frame). Throws for missing or overlapping
/// fields, a record step too small for them, data whose size is not point_count ×
/// point_step, labels not parallel to the points, or non-finite coordinates.
std::vector<Vector3f> decodePoints(const v1::PointCloud& cloud, const std::string& field);

// --- images -----------------------------------------------------------------------------
/// PNG-encodes `image` (8-bit 1/3 channels or 16-bit 1 channel) into `out`.
void encodePng(const cv::Mat& image, v1::Image* out);
/// Decodes a PNG or JPEG; checks width/height against the declared ones (for a PNG before
/// decoding, from its header; each side at most 16384) and that the result has `cv_type`
/// (CV_8UC3 colour or CV_16UC1 ids). Throws naming `field`.
cv::Mat decodeImage(const v1::Image& image, int cv_type, const std::string& field);
/// Sets both camera_pose and the exact transform_w_c.
void setCameraPose(const Isometry3d& T_W_C, v1::Image* out);
/// transform_w_c when set (12 values, rotation orthonormal to 1e-6), else camera_pose.
Isometry3d cameraPose(const v1::Image& image, const std::string& field);

/// An instance image (CV_32SC1 ids, each <= 65535) and its masks as a 16-bit PNG and labels;
/// class names from `class_names` (an id outside it is sent as "").
void encodeMasks(const cv::Mat& instance, const std::vector<robot::MaskInfo>& masks,
                 const std::vector<std::string>& class_names, v1::InstanceMask* out);
/// The instance image as CV_32SC1 and the masks with class ids looked up in `class_names`
/// (an unknown name gets class id class_names.size(), which fusion counts as unknown).
/// Throws for a bad PNG, a score outside [0, 1], a mask id outside [1, 65535] or repeated.
cv::Mat decodeMasks(const v1::InstanceMask& mask, const std::vector<std::string>& class_names,
                    std::vector<robot::MaskInfo>* masks, const std::string& field);

// --- rays -------------------------------------------------------------------------------
struct Ray {
  Vector3d origin, direction;
};
/// 24-byte little-endian float32 records (ox, oy, oz, dx, dy, dz), straight into origin and
/// direction arrays (the CastRays kernel's input). Throws for a size that is not a multiple
/// of 24, a non-finite value or a zero direction (naming the ray).
void decodeRays(const std::string& bytes, const std::string& field, std::vector<Vector3d>* origins,
                std::vector<Vector3d>* directions);
std::string encodeRays(std::span<const Ray> rays);

// --- sensor frames ----------------------------------------------------------------------
/// What a session expects of the frames it is sent.
struct FrameFormat {
  int panorama_width = 1024, panorama_height = 512;  ///< equirectangular images
  std::vector<std::string> class_names;              ///< the detector's classes (masks name them)
};

/// A sensor frame decoded and validated, ready to map.
struct DecodedFrame {
  double t_s = 0.0;                   ///< the robot's mission clock
  std::optional<Isometry3d> T_W_B;    ///< body pose, when the frame has one (not needed to map)
  bool has_cloud = false;
  Isometry3d T_W_L = Isometry3d::Identity();  ///< the cloud's sensor pose
  Vector3d origin_W = Vector3d::Zero();  ///< the rays' origin (cloud.sensor_pose)
  std::vector<Vector3f> points_W;     ///< returns in the world frame
  bool has_image = false;
  cv::Mat rgb;                        ///< CV_8UC3 (images[0])
  Isometry3d T_W_C = Isometry3d::Identity();
  bool has_masks = false;
  cv::Mat instance;                   ///< CV_32SC1 mask ids over the image
  std::vector<robot::MaskInfo> masks;
};

/// Decodes a frame: mission time, body pose (validated), the cloud and its sensor pose, the
/// first image (its declared size checked against `format` before decoding) and its
/// masks. Throws InvalidArgument naming the field; a frame with neither cloud nor image is
/// refused.
DecodedFrame decodeFrame(const v1::SensorFrame& frame, const FrameFormat& format);

// --- commands ---------------------------------------------------------------------------
v1::RobotCommand toWire(const robot::Command& step);
/// Throws for an unknown kind or non-finite values. DONE is not a step (check kind first).
robot::Command fromWire(const v1::RobotCommand& command);

}  // namespace pose::wire
