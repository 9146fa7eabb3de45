#include "wire/wire.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <unordered_set>

#include <opencv2/imgcodecs.hpp>

#include "pose/core/error.hpp"

namespace pose::wire {
namespace {

static_assert(std::endian::native == std::endian::little, "the wire format is little-endian");

bool finite(double v) { return std::isfinite(v); }

constexpr uint32_t kMaxImageSide = 16384;

void requireFinite(double v, const std::string& field) {
  if (!finite(v)) throw InvalidArgument(field + " is not finite (" + std::to_string(v) + ")");
}

size_t typeBytes(v1::PointField::Type t) {
  switch (t) {
    case v1::PointField::INT8:
    case v1::PointField::UINT8: return 1;
    case v1::PointField::INT16:
    case v1::PointField::UINT16: return 2;
    case v1::PointField::INT32:
    case v1::PointField::UINT32:
    case v1::PointField::FLOAT32: return 4;
    case v1::PointField::FLOAT64: return 8;
    default: return 0;
  }
}

}  // namespace

v1::Vector3 toWire(const Vector3d& v) {
  v1::Vector3 out;
  out.set_x(v.x());
  out.set_y(v.y());
  out.set_z(v.z());
  return out;
}

Vector3d fromWire(const v1::Vector3& v, const std::string& field) {
  requireFinite(v.x(), field + ".x");
  requireFinite(v.y(), field + ".y");
  requireFinite(v.z(), field + ".z");
  return {v.x(), v.y(), v.z()};
}

v1::Pose toWire(const Isometry3d& T) {
  v1::Pose p;
  *p.mutable_position() = toWire(Vector3d(T.translation()));
  const Eigen::Quaterniond q(T.rotation());
  p.mutable_orientation()->set_w(q.w());
  p.mutable_orientation()->set_x(q.x());
  p.mutable_orientation()->set_y(q.y());
  p.mutable_orientation()->set_z(q.z());
  return p;
}

Isometry3d fromWire(const v1::Pose& p, const std::string& field) {
  Isometry3d T = Isometry3d::Identity();
  T.translation() = fromWire(p.position(), field + ".position");
  if (!p.has_orientation()) return T;
  const v1::Quaternion& q = p.orientation();
  for (double v : {q.w(), q.x(), q.y(), q.z()}) requireFinite(v, field + ".orientation");
  Eigen::Quaterniond e(q.w(), q.x(), q.y(), q.z());
  if (std::abs(e.norm() - 1.0) > 1e-3) {
    throw InvalidArgument(field + ".orientation is not a unit quaternion (norm " + std::to_string(e.norm()) + ")");
  }
  T.linear() = e.normalized().toRotationMatrix();
  return T;
}

AlignedBox3d boxFromWire(const v1::Box& b, const std::string& field) {
  const Vector3d lo = fromWire(b.min(), field + ".min"), hi = fromWire(b.max(), field + ".max");
  if ((lo.array() > hi.array()).any()) throw InvalidArgument(field + ": min exceeds max");
  return AlignedBox3d(lo, hi);
}

v1::Box toWire(const AlignedBox3d& b) {
  v1::Box out;
  *out.mutable_min() = toWire(Vector3d(b.min()));
  *out.mutable_max() = toWire(Vector3d(b.max()));
  return out;
}

v1::BodyState toWire(const robot::BodyState& s) {
  v1::BodyState out;
  out.set_x(s.x_m);
  out.set_y(s.y_m);
  out.set_yaw(s.yaw_rad);
  out.set_pitch(s.pitch_rad);
  out.set_roll(s.roll_rad);
  return out;
}

robot::BodyState fromWire(const v1::BodyState& s, const std::string& field) {
  requireFinite(s.x(), field + ".x");
  requireFinite(s.y(), field + ".y");
  requireFinite(s.yaw(), field + ".yaw");
  requireFinite(s.pitch(), field + ".pitch");
  requireFinite(s.roll(), field + ".roll");
  return {s.x(), s.y(), s.yaw(), s.pitch(), s.roll()};
}

void encodePoints(std::span<const Vector3f> points_W, const Vector3d& origin_W, v1::PointCloud* out) {
  out->Clear();
  const char* names[] = {"x", "y", "z"};
  for (uint32_t k = 0; k < 3; ++k) {
    v1::PointField* f = out->add_fields();
    f->set_name(names[k]);
    f->set_offset(4 * k);
    f->set_type(v1::PointField::FLOAT32);
    f->set_count(1);
  }
  out->set_point_step(12);
  out->set_point_count(points_W.size());
  std::string* data = out->mutable_data();
  data->resize(points_W.size() * 12);
  for (size_t i = 0; i < points_W.size(); ++i) std::memcpy(data->data() + 12 * i, points_W[i].data(), 12);
  Isometry3d sensor = Isometry3d::Identity();
  sensor.translation() = origin_W;
  *out->mutable_sensor_pose() = toWire(sensor);
  out->set_points_in_sensor_frame(false);
}

std::vector<Vector3f> decodePoints(const v1::PointCloud& c, const std::string& field) {
  const v1::PointField* xyz[3] = {nullptr, nullptr, nullptr};
  const char* names[] = {"x", "y", "z"};
  for (int i = 0; i < c.fields_size(); ++i) {
    const v1::PointField& f = c.fields(i);
    const size_t bytes = typeBytes(f.type()) * std::max<uint32_t>(1, f.count());
    const std::string where = field + ".fields[" + std::to_string(i) + "] ('" + f.name() + "')";
    if (bytes == 0) throw InvalidArgument(where + " has no valid type");
    if (f.offset() + bytes > c.point_step()) {
      throw InvalidArgument(where + " ends at byte " + std::to_string(f.offset() + bytes) + ", beyond point_step " +
                            std::to_string(c.point_step()));
    }
    for (int k = 0; k < 3; ++k) {
      if (f.name() != names[k]) continue;
      if (f.type() != v1::PointField::FLOAT32 && f.type() != v1::PointField::FLOAT64) {
        throw InvalidArgument(where + " must be FLOAT32 or FLOAT64");
      }
      if (xyz[k] != nullptr) throw InvalidArgument(field + ".fields: '" + names[k] + "' appears twice");
      xyz[k] = &f;
    }
  }
  for (int k = 0; k < 3; ++k) {
    if (xyz[k] == nullptr) throw InvalidArgument(field + ".fields: no '" + names[k] + "' field");
  }
  const uint64_t n = c.point_count();
  if (c.point_step() == 0 || n > c.data().size() / c.point_step() || n * c.point_step() != c.data().size()) {
    throw InvalidArgument(field + ".data has " + std::to_string(c.data().size()) + " bytes; point_count " +
                          std::to_string(n) + " x point_step " + std::to_string(c.point_step()) + " expected");
  }
  if (c.instance_labels_size() != 0 && static_cast<uint64_t>(c.instance_labels_size()) != n) {
    throw InvalidArgument(field + ".instance_labels has " + std::to_string(c.instance_labels_size()) +
                          " entries for " + std::to_string(n) + " points");
  }
  const Isometry3d T = c.points_in_sensor_frame() ? fromWire(c.sensor_pose(), field + ".sensor_pose")
                                                   : Isometry3d::Identity();
  std::vector<Vector3f> out(n);
  const char* data = c.data().data();
  for (uint64_t i = 0; i < n; ++i) {
    const char* rec = data + i * c.point_step();
    double v[3];
    for (int k = 0; k < 3; ++k) {
      if (xyz[k]->type() == v1::PointField::FLOAT32) {
        float f;
        std::memcpy(&f, rec + xyz[k]->offset(), 4);
        v[k] = f;
      } else {
        std::memcpy(&v[k], rec + xyz[k]->offset(), 8);
      }
      if (!finite(v[k])) {
        throw InvalidArgument(field + ": point " + std::to_string(i) + " has a non-finite " + names[k]);
      }
    }
    if (c.points_in_sensor_frame()) {
      out[i] = (T * Vector3d(v[0], v[1], v[2])).cast<float>();
    } else {
      out[i] = Vector3f(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
    }
  }
  return out;
}

void encodePng(const cv::Mat& image, v1::Image* out) {
  std::vector<uchar> buf;
  if (!cv::imencode(".png", image, buf)) throw InvalidArgument("encodePng: OpenCV cannot encode this image as PNG");
  out->set_encoding(v1::Image::PNG);
  out->set_data(buf.data(), buf.size());
  out->set_width(static_cast<uint32_t>(image.cols));
  out->set_height(static_cast<uint32_t>(image.rows));
}

cv::Mat decodeImage(const v1::Image& image, int cv_type, const std::string& field) {
  if (image.encoding() != v1::Image::PNG && image.encoding() != v1::Image::JPEG) {
    throw InvalidArgument(field + ".encoding must be PNG or JPEG");
  }
  if (image.data().empty()) throw InvalidArgument(field + ".data is empty");
  if (image.width() == 0 || image.height() == 0 || image.width() > kMaxImageSide || image.height() > kMaxImageSide) {
    throw InvalidArgument(field + ": width and height must be in [1, " + std::to_string(kMaxImageSide) + "] (got " +
                          std::to_string(image.width()) + " x " + std::to_string(image.height()) + ")");
  }
  // A PNG states its size in the IHDR chunk: check it before decoding, so that a small
  // message cannot make the server inflate a huge image.
  const std::string& d = image.data();
  if (image.encoding() == v1::Image::PNG && d.size() >= 24 && d.compare(12, 4, "IHDR") == 0) {
    auto be32 = [&](size_t at) {
      return (static_cast<uint32_t>(static_cast<uint8_t>(d[at])) << 24) |
             (static_cast<uint32_t>(static_cast<uint8_t>(d[at + 1])) << 16) |
             (static_cast<uint32_t>(static_cast<uint8_t>(d[at + 2])) << 8) | static_cast<uint32_t>(static_cast<uint8_t>(d[at + 3]));
    };
    if (be32(16) != image.width() || be32(20) != image.height()) {
      throw InvalidArgument(field + ": the PNG is " + std::to_string(be32(16)) + " x " + std::to_string(be32(20)) +
                            ", not the declared " + std::to_string(image.width()) + " x " +
                            std::to_string(image.height()));
    }
  }
  const cv::Mat raw(1, static_cast<int>(image.data().size()), CV_8UC1, const_cast<char*>(image.data().data()));
  const int flags = cv_type == CV_16UC1 ? cv::IMREAD_UNCHANGED : cv::IMREAD_COLOR;
  cv::Mat m;
  try {
    m = cv::imdecode(raw, flags);
  } catch (const cv::Exception&) {
    m.release();
  }
  if (m.empty()) throw InvalidArgument(field + ".data is not a decodable PNG/JPEG image");
  if (m.type() != cv_type) {
    throw InvalidArgument(field + ": decoded image has the wrong pixel type (" +
                          std::string(cv_type == CV_16UC1 ? "16-bit grey ids" : "8-bit colour") + " expected)");
  }
  if (static_cast<uint32_t>(m.cols) != image.width() || static_cast<uint32_t>(m.rows) != image.height()) {
    throw InvalidArgument(field + ": decoded size " + std::to_string(m.cols) + " x " + std::to_string(m.rows) +
                          " differs from the declared " + std::to_string(image.width()) + " x " +
                          std::to_string(image.height()));
  }
  return m;
}

void setCameraPose(const Isometry3d& T_W_C, v1::Image* out) {
  *out->mutable_camera_pose() = toWire(T_W_C);
  out->clear_transform_w_c();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) out->add_transform_w_c(T_W_C.matrix()(r, c));
  }
}

Isometry3d cameraPose(const v1::Image& image, const std::string& field) {
  if (image.transform_w_c_size() == 0) return fromWire(image.camera_pose(), field + ".camera_pose");
  if (image.transform_w_c_size() != 12) {
    throw InvalidArgument(field + ".transform_w_c has " + std::to_string(image.transform_w_c_size()) +
                          " values (12 expected)");
  }
  Isometry3d T = Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      const double v = image.transform_w_c(4 * r + c);
      requireFinite(v, field + ".transform_w_c");
      T.matrix()(r, c) = v;
    }
  }
  const Eigen::Matrix3d R = T.linear();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0) {
    throw InvalidArgument(field + ".transform_w_c: the rotation part is not a rotation");
  }
  return T;
}

void encodeMasks(const cv::Mat& instance, const std::vector<robot::MaskInfo>& masks,
                 const std::vector<std::string>& class_names, v1::InstanceMask* out) {
  double lo = 0, hi = 0;
  cv::minMaxLoc(instance, &lo, &hi);
  if (lo < 0 || hi > 65535) throw InvalidArgument("encodeMasks: instance ids must be in [0, 65535]");
  cv::Mat ids;
  instance.convertTo(ids, CV_16UC1);
  encodePng(ids, out->mutable_ids());
  for (const robot::MaskInfo& m : masks) {
    v1::MaskLabel* l = out->add_labels();
    l->set_mask_id(m.mask_id);
    l->set_class_name(m.class_id < class_names.size() ? class_names[m.class_id] : "");
    l->set_score(m.score);
  }
}

cv::Mat decodeMasks(const v1::InstanceMask& mask, const std::vector<std::string>& class_names,
                    std::vector<robot::MaskInfo>* masks, const std::string& field) {
  const cv::Mat ids = decodeImage(mask.ids(), CV_16UC1, field + ".ids");
  cv::Mat instance;
  ids.convertTo(instance, CV_32SC1);
  masks->clear();
  std::unordered_set<int32_t> seen;
  for (int i = 0; i < mask.labels_size(); ++i) {
    const v1::MaskLabel& l = mask.labels(i);
    const std::string where = field + ".labels[" + std::to_string(i) + "]";
    if (l.mask_id() < 1 || l.mask_id() > 65535) {
      throw InvalidArgument(where + ".mask_id " + std::to_string(l.mask_id()) + " is outside [1, 65535]");
    }
    if (!seen.insert(l.mask_id()).second) throw InvalidArgument(where + ".mask_id " + std::to_string(l.mask_id()) + " repeats");
    if (!(l.score() >= 0.0f && l.score() <= 1.0f)) {
      throw InvalidArgument(where + ".score " + std::to_string(l.score()) + " is outside [0, 1]");
    }
    robot::MaskInfo m;
    m.mask_id = l.mask_id();
    const auto it = std::find(class_names.begin(), class_names.end(), l.class_name());
    m.class_id = static_cast<uint16_t>(it - class_names.begin());
    m.score = l.score();
    masks->push_back(m);
  }
  return instance;
}

void decodeRays(const std::string& bytes, const std::string& field, std::vector<Vector3d>* origins,
                std::vector<Vector3d>* directions) {
  if (bytes.size() % 24 != 0) {
    throw InvalidArgument(field + " has " + std::to_string(bytes.size()) + " bytes, not a multiple of 24");
  }
  const size_t n = bytes.size() / 24;
  origins->resize(n);
  directions->resize(n);
  for (size_t i = 0; i < n; ++i) {
    float v[6];
    std::memcpy(v, bytes.data() + 24 * i, 24);
    for (float x : v) {
      if (!std::isfinite(x)) throw InvalidArgument(field + ": ray " + std::to_string(i) + " has a non-finite value");
    }
    (*origins)[i] = Vector3d(v[0], v[1], v[2]);
    (*directions)[i] = Vector3d(v[3], v[4], v[5]);
    if (v[3] == 0.0f && v[4] == 0.0f && v[5] == 0.0f) {
      throw InvalidArgument(field + ": ray " + std::to_string(i) + " has a zero direction");
    }
  }
}

std::string encodeRays(std::span<const Ray> rays) {
  std::string out(rays.size() * 24, '\0');
  for (size_t i = 0; i < rays.size(); ++i) {
    const float v[6] = {static_cast<float>(rays[i].origin.x()),    static_cast<float>(rays[i].origin.y()),
                        static_cast<float>(rays[i].origin.z()),    static_cast<float>(rays[i].direction.x()),
                        static_cast<float>(rays[i].direction.y()), static_cast<float>(rays[i].direction.z())};
    std::memcpy(out.data() + 24 * i, v, 24);
  }
  return out;
}

DecodedFrame decodeFrame(const v1::SensorFrame& f, const FrameFormat& format) {
  DecodedFrame d;
  if (!std::isfinite(f.mission_time_s()) || f.mission_time_s() < 0) {
    throw InvalidArgument("mission_time_s must be finite and >= 0");
  }
  d.t_s = f.mission_time_s();
  if (f.has_body_pose()) d.T_W_B = fromWire(f.body_pose(), "body_pose");
  if (f.has_cloud()) {
    d.has_cloud = true;
    d.points_W = decodePoints(f.cloud(), "cloud");
    if (!f.cloud().has_sensor_pose()) throw InvalidArgument("cloud.sensor_pose is not set (the rays' origin)");
    d.T_W_L = fromWire(f.cloud().sensor_pose(), "cloud.sensor_pose");
    d.origin_W = d.T_W_L.translation();
  }
  if (f.images_size() > 0) {
    const v1::Image& im = f.images(0);
    if (!im.camera_model().empty() && im.camera_model() != "equirectangular") {
      throw InvalidArgument("images[0].camera_model '" + im.camera_model() +
                            "' is not supported by this server (equirectangular)");
    }
    if (static_cast<int>(im.width()) != format.panorama_width ||
        static_cast<int>(im.height()) != format.panorama_height) {  // before decoding anything
      throw InvalidArgument("images[0] is declared " + std::to_string(im.width()) + " x " +
                            std::to_string(im.height()) + "; this session's panoramas are " +
                            std::to_string(format.panorama_width) + " x " + std::to_string(format.panorama_height));
    }
    d.rgb = decodeImage(im, CV_8UC3, "images[0]");
    d.T_W_C = cameraPose(im, "images[0]");
    d.has_image = true;
  }
  for (int i = 0; i < f.masks_size(); ++i) {
    const v1::InstanceMask& m = f.masks(i);
    if (m.image_index() != 0) continue;  // only the first image is mapped
    if (!d.has_image) throw InvalidArgument("masks[" + std::to_string(i) + "] segments an image the frame lacks");
    d.instance = decodeMasks(m, format.class_names, &d.masks, "masks[" + std::to_string(i) + "]");
    if (d.instance.cols != d.rgb.cols || d.instance.rows != d.rgb.rows) {
      throw InvalidArgument("masks[" + std::to_string(i) + "].ids is not the size of images[0]");
    }
    d.has_masks = true;
  }
  if (!d.has_cloud && !d.has_image) throw InvalidArgument("the frame has neither a cloud nor an image");
  return d;
}

v1::RobotCommand toWire(const robot::Command& s) {
  v1::RobotCommand c;
  switch (s.kind) {
    case robot::Command::Kind::kMove: c.set_kind(v1::RobotCommand::MOVE); break;
    case robot::Command::Kind::kMoveBack: c.set_kind(v1::RobotCommand::MOVE_BACK); break;
    case robot::Command::Kind::kTurn: c.set_kind(v1::RobotCommand::TURN); break;
    case robot::Command::Kind::kObserve: c.set_kind(v1::RobotCommand::OBSERVE); break;
    case robot::Command::Kind::kCapture: c.set_kind(v1::RobotCommand::CAPTURE); break;
    case robot::Command::Kind::kWait: c.set_kind(v1::RobotCommand::WAIT); break;
  }
  c.set_x(s.x_m);
  c.set_y(s.y_m);
  c.set_yaw(s.yaw_rad);
  c.set_pitch(s.pitch_rad);
  c.set_roll(s.roll_rad);
  c.set_hold_s(s.hold_s);
  return c;
}

robot::Command fromWire(const v1::RobotCommand& c) {
  robot::Command s;
  switch (c.kind()) {
    case v1::RobotCommand::MOVE: s.kind = robot::Command::Kind::kMove; break;
    case v1::RobotCommand::MOVE_BACK: s.kind = robot::Command::Kind::kMoveBack; break;
    case v1::RobotCommand::TURN: s.kind = robot::Command::Kind::kTurn; break;
    case v1::RobotCommand::OBSERVE: s.kind = robot::Command::Kind::kObserve; break;
    case v1::RobotCommand::CAPTURE: s.kind = robot::Command::Kind::kCapture; break;
    case v1::RobotCommand::WAIT: s.kind = robot::Command::Kind::kWait; break;
    default: throw InvalidArgument("RobotCommand.kind " + std::to_string(c.kind()) + " is not a step");
  }
  for (double v : {c.x(), c.y(), c.yaw(), c.pitch(), c.roll(), c.hold_s()}) requireFinite(v, "RobotCommand");
  s.x_m = c.x();
  s.y_m = c.y();
  s.yaw_rad = c.yaw();
  s.pitch_rad = c.pitch();
  s.roll_rad = c.roll();
  s.hold_s = c.hold_s();
  return s;
}

}  // namespace pose::wire
