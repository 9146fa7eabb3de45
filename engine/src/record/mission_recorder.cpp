#include "pose/record/mission_recorder.hpp"

#include <chrono>
#include <cmath>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pose/record/foxglove.hpp"
#include "pose/sim/viewpoint_marks.hpp"

namespace pose::record {
namespace {

/// Adds the wall-clock time of its scope to *total.
class ScopedTimer {
 public:
  explicit ScopedTimer(double* total) : total_(total), t0_(std::chrono::steady_clock::now()) {}
  ~ScopedTimer() { *total_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }
  ScopedTimer(const ScopedTimer&) = delete;
  ScopedTimer& operator=(const ScopedTimer&) = delete;

 private:
  double* total_;
  std::chrono::steady_clock::time_point t0_;
};

constexpr const char* kWorld = "world";
constexpr const char* kBody = "base_link";

/// (topic, schema) of every channel, in channel-id order.
const std::vector<std::pair<std::string, std::string>>& topics() {
  static const std::vector<std::pair<std::string, std::string>> kTopics = {
      {"/lidar/points", "foxglove.PointCloud"},       {"/camera/panorama", "foxglove.CompressedImage"},
      {"/tf", "foxglove.FrameTransform"},             {"/robot/posture", "foxglove.PoseInFrame"},
      {"/objects", "foxglove.SceneUpdate"},           {"/planner/viewpoints", "foxglove.SceneUpdate"},
      {"/planner/events", "foxglove.Log"},            {"/coverage", "pose.CoverageSample"},
  };
  return kTopics;
}

/// A distinct colour per object id (golden-angle hues).
foxglove::Color objectColor(uint32_t id) {
  const double h = std::fmod(static_cast<double>(id) * 137.508, 360.0) / 60.0;
  const double x = 1.0 - std::abs(std::fmod(h, 2.0) - 1.0);
  const double c = 0.85, m = 0.1;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0: r = c, g = c * x; break;
    case 1: r = c * x, g = c; break;
    case 2: g = c, b = c * x; break;
    case 3: g = c * x, b = c; break;
    case 4: r = c * x, b = c; break;
    default: r = c, b = c * x; break;
  }
  return {r + m, g + m, b + m, 0.35};
}

Isometry3d translation(const Vector3d& p) {
  Isometry3d T = Isometry3d::Identity();
  T.translation() = p;
  return T;
}

}  // namespace

MissionRecorder::MissionRecorder(const std::filesystem::path& path, const sim::SpotParams& spot,
                                 std::vector<std::string> class_names, MissionRecorderOptions options)
    : writer_(path, options.mcap), spot_(spot), class_names_(std::move(class_names)), options_(std::move(options)) {
  std::map<std::string, uint16_t> schema;
  for (const auto& [topic, name] : topics()) {
    if (schema.count(name) == 0) schema[name] = writer_.addSchema(name, "jsonschema", foxglove::schemaJson(name));
    channel_[topic] = writer_.addChannel(schema[name], topic, "json");
  }
}

MissionRecorder::~MissionRecorder() = default;

void MissionRecorder::write(const std::string& topic, double t_s, const std::string& json) {
  const double t = std::max(0.0, t_s);
  writer_.write(channel_.at(topic), static_cast<uint64_t>(std::llround(t * 1e9)), json);
  ++stats_.messages[topic];
}

sim::MissionHooks MissionRecorder::hooks(sim::MissionHooks inner) {
  sim::MissionHooks h = inner;
  h.progress = [this, f = inner.progress](const sim::TimeSample& s, double wall_s) {
    if (f) f(s, wall_s);
    addCoverage(s);
  };
  h.on_observation = [this, f = inner.on_observation](const sensors::CameraFrame& frame, int k) {
    if (f) f(frame, k);
    posture_pending_ = true;
  };
  h.on_objects = [this, f = inner.on_objects](const semantic::ObjectMap& objects, const sensors::CameraFrame& frame) {
    if (f) f(objects, frame);
    objects_pending_ = &objects;
  };
  // The frame comes last for each scan and carries its time: everything is written here.
  h.on_frame = [this, f = inner.on_frame](const sim::SensorFrameView& v) {
    if (f) f(v);
    const Isometry3d T_W_B = sim::bodyPose(v.state, spot_);
    addBodyPose(v.t_s, T_W_B);
    addScan(v.t_s, sim::lidarPose(v.state, spot_), v.scan.points_W);
    if (v.camera != nullptr) addPanorama(v.t_s, v.camera->rgb, v.camera->T_W_C);
    if (posture_pending_) addPosture(v.t_s, T_W_B);
    if (objects_pending_ != nullptr) addObjects(v.t_s, *objects_pending_);
    posture_pending_ = false;
    objects_pending_ = nullptr;
  };
  return h;
}

void MissionRecorder::addBodyPose(double t_s, const Isometry3d& T_W_B) {
  ScopedTimer timer(&stats_.wall_s);
  have_body_ = true;
  T_W_B_ = T_W_B;
  write("/tf", t_s, foxglove::frameTransform(t_s, kWorld, kBody, T_W_B));
}

void MissionRecorder::addSensorFrame(double t_s, const std::string& child, const Isometry3d& T_W_X) {
  if (have_body_) {
    write("/tf", t_s, foxglove::frameTransform(t_s, kBody, child, T_W_B_.inverse() * T_W_X));
  } else {
    write("/tf", t_s, foxglove::frameTransform(t_s, kWorld, child, T_W_X));
  }
}

void MissionRecorder::addScan(double t_s, const Isometry3d& T_W_L, const std::vector<Vector3f>& points_W) {
  ScopedTimer timer(&stats_.wall_s);
  addSensorFrame(t_s, "lidar", T_W_L);
  write("/lidar/points", t_s, foxglove::pointCloud(t_s, kWorld, points_W));
}

void MissionRecorder::addPanorama(double t_s, const cv::Mat& bgr, const Isometry3d& T_W_C) {
  ScopedTimer timer(&stats_.wall_s);
  addSensorFrame(t_s, "camera", T_W_C);
  std::vector<uint8_t> jpeg;
  if (!bgr.empty()) cv::imencode(".jpg", bgr, jpeg, {cv::IMWRITE_JPEG_QUALITY, options_.jpeg_quality});
  write("/camera/panorama", t_s, foxglove::compressedImage(t_s, "camera", jpeg, "jpeg"));
}

void MissionRecorder::addPosture(double t_s, const Isometry3d& T_W_B) {
  ScopedTimer timer(&stats_.wall_s);
  write("/robot/posture", t_s, foxglove::poseInFrame(t_s, kWorld, T_W_B));
}

void MissionRecorder::addObjects(double t_s, const semantic::ObjectMap& objects) {
  ScopedTimer timer(&stats_.wall_s);
  std::vector<foxglove::SceneEntity> entities;
  std::map<uint32_t, size_t> now;
  for (const auto& o : objects.objects()) {
    now[o->id()] = o->voxelCount();
    const auto sent = objects_sent_.find(o->id());
    if (sent != objects_sent_.end() && sent->second == o->voxelCount()) continue;  // unchanged
    foxglove::SceneEntity e;
    e.id = "object/" + std::to_string(o->id());
    foxglove::SceneCube cube;
    cube.color = objectColor(o->id());
    const AlignedBox3d b = o->box();
    cube.pose = translation(b.center());
    cube.size = b.sizes();
    const double top = cube.pose.translation().z() + 0.5 * cube.size.z();
    e.cubes.push_back(cube);
    foxglove::SceneText label;
    label.pose = translation(Vector3d(cube.pose.translation().x(), cube.pose.translation().y(), top + 0.3));
    const std::string cls = o->classId() < class_names_.size() ? class_names_[o->classId()] : std::to_string(o->classId());
    label.text = cls + " #" + std::to_string(o->id()) + " (" + std::to_string(o->voxelCount()) + " voxels)";
    e.texts.push_back(label);
    entities.push_back(std::move(e));
  }
  std::vector<std::string> deleted;
  for (const auto& [id, voxels] : objects_sent_) {
    if (now.count(id) == 0) deleted.push_back("object/" + std::to_string(id));
  }
  objects_sent_ = std::move(now);
  if (entities.empty() && deleted.empty()) return;
  write("/objects", t_s, foxglove::sceneUpdate(t_s, entities, deleted));
}

void MissionRecorder::addCoverage(const sim::TimeSample& s) {
  ScopedTimer timer(&stats_.wall_s);
  const nlohmann::ordered_json j = {
      {"t_s", s.t_s}, {"c_o", s.c_o}, {"c_s", s.c_s}, {"dist_m", s.dist_m}, {"n_post", s.n_post}};
  write("/coverage", s.t_s, j.dump());
}

void MissionRecorder::addEvents(const std::vector<std::pair<double, std::string>>& events) {
  ScopedTimer timer(&stats_.wall_s);
  for (const auto& [t_s, text] : events) {
    const bool warn = text.find("blocked") != std::string::npos || text.find("stuck") != std::string::npos ||
                      text.find("fail") != std::string::npos;
    write("/planner/events", t_s, foxglove::log(t_s, warn ? 3 : 2, text, "planner"));
  }
  // One SceneUpdate per event that marks viewpoints (a verdict marks several at once).
  const std::vector<sim::ViewpointMark> marks = sim::viewpointMarks(events);
  for (size_t k = 0; k < marks.size();) {
    std::vector<foxglove::SceneEntity> entities;
    const double t = marks[k].t_s;
    for (; k < marks.size() && marks[k].t_s == t; ++k) {
      const sim::ViewpointMark& m = marks[k];
      foxglove::SceneEntity e;
      const bool visit = m.status == sim::ViewpointMark::Status::kVisited;
      e.id = "object/" + std::to_string(m.object_id) +
             (visit ? "/visit/sector/" + std::to_string(m.sector) : "/candidate/" + std::to_string(m.candidate));
      foxglove::SceneCube cube;
      cube.pose = translation(Vector3d(m.x_m, m.y_m, visit ? 0.25 : 0.1));
      cube.size = visit ? Vector3d(0.4, 0.4, 0.5) : Vector3d(0.3, 0.3, 0.2);
      cube.color = visit ? foxglove::Color{0.1, 0.75, 0.2, 0.9}
                         : (m.status == sim::ViewpointMark::Status::kPruned ? foxglove::Color{0.85, 0.15, 0.1, 0.8}
                                                                            : foxglove::Color{0.95, 0.65, 0.1, 0.8});
      e.cubes.push_back(cube);
      entities.push_back(std::move(e));
    }
    write("/planner/viewpoints", t, foxglove::sceneUpdate(t, entities));
  }
}

void MissionRecorder::finish(const sim::MissionResult& r) {
  if (writer_.closed()) return;
  addEvents(r.outputs.events);
  close();
}

void MissionRecorder::close() {
  ScopedTimer timer(&stats_.wall_s);
  writer_.close();
  stats_.file = writer_.stats();
}

}  // namespace pose::record
