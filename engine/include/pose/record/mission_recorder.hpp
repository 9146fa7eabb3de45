#pragma once
/// Records a mission into an MCAP file that Foxglove opens as it is (JSON messages with
/// Foxglove's schema names, simulated time as log time: t = 0 s is the mission's start).
///
///   topic               schema                    one message per
///   /lidar/points       foxglove.PointCloud       scan (x, y, z float32, world frame)
///   /camera/panorama    foxglove.CompressedImage  camera frame (equirectangular JPEG)
///   /tf                 foxglove.FrameTransform   scan: world→base_link (the body, pitch and
///                                                 roll included), base_link→lidar, base_link→camera
///   /robot/posture      foxglove.PoseInFrame      executed posture (body pose at the hold)
///   /objects            foxglove.SceneUpdate      fused camera frame that changed an object model:
///                                                 an axis-aligned box and label per changed model,
///                                                 deletions for models merged away
///   /planner/viewpoints foxglove.SceneUpdate      VLM verdict or visit (sim::viewpointMarks):
///                                                 visited green, kept amber, pruned red
///   /planner/events     foxglove.Log              planner event (events.log)
///   /coverage           pose.CoverageSample       metrics sample {t_s, c_o, c_s, dist_m, n_post}
///
/// The planner's events and viewpoints are written by finish(), after the mission (a
/// planning server reports them then), each at its own simulated time; readers that read
/// by log time (Foxglove, @mcap/core's indexed reader) interleave them with the rest.
///
/// Not thread-safe: feed it from the mission's thread (or under the caller's lock).
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "pose/record/mcap_writer.hpp"
#include "pose/semantic/object_map.hpp"
#include "pose/sim/mission.hpp"

namespace pose::record {

struct MissionRecorderOptions {
  int jpeg_quality = 85;         ///< panoramas (OpenCV's JPEG quality, 0–100)
  McapWriterOptions mcap;
};

/// Messages written per topic, and the writer's totals.
struct MissionRecordingStats {
  std::map<std::string, uint64_t> messages;
  McapWriterStats file;
  double wall_s = 0.0;  ///< time spent encoding and writing (wall clock)
  uint64_t count(const std::string& topic) const {
    const auto it = messages.find(topic);
    return it == messages.end() ? 0 : it->second;
  }
};

class MissionRecorder {
 public:
  /// Creates the file (IoError). `spot` turns the mission's states into body poses (the
  /// hooks); `class_names[k]` names class k in object labels.
  MissionRecorder(const std::filesystem::path& path, const sim::SpotParams& spot, std::vector<std::string> class_names,
                  MissionRecorderOptions options = {});
  ~MissionRecorder();

  /// Observers for runMission that record the mission; `inner`'s observers (progress
  /// display, frame streaming, ...) are called first. The recorder must outlive the run.
  sim::MissionHooks hooks(sim::MissionHooks inner = {});

  // What the hooks feed, also for recorders without a mission loop (the planning server).
  // Sensor frames hang below base_link when a body pose was given, else below world.
  /// The body pose (pitch and roll included) on /tf: world→base_link.
  void addBodyPose(double t_s, const Isometry3d& T_W_B);
  /// A scan taken from sensor pose T_W_L: /tf base_link→lidar, the points (world frame) on
  /// /lidar/points.
  void addScan(double t_s, const Isometry3d& T_W_L, const std::vector<Vector3f>& points_W);
  /// A panorama (BGR) taken from T_W_C: /tf base_link→camera, the JPEG on /camera/panorama.
  void addPanorama(double t_s, const cv::Mat& bgr, const Isometry3d& T_W_C);
  void addPosture(double t_s, const Isometry3d& T_W_B);
  /// A box + label per object model that changed since the last call (grew, or is new),
  /// and a deletion per model that is gone (merged); nothing when none changed. Boxes are
  /// axis-aligned: the minimal oriented ones (CGAL) cost ~10 ms a model, too much per frame.
  void addObjects(double t_s, const semantic::ObjectMap& objects);
  void addCoverage(const sim::TimeSample& s);
  /// Planner events: a Log message each, and the viewpoint marks they name.
  void addEvents(const std::vector<std::pair<double, std::string>>& events);

  /// After runMission: the planner's events and viewpoints, then closes the file.
  void finish(const sim::MissionResult& r);
  /// Closes the file (idempotent).
  void close();
  const MissionRecordingStats& stats() const { return stats_; }
  const std::filesystem::path& path() const { return writer_.path(); }

 private:
  void write(const std::string& topic, double t_s, const std::string& json);
  /// /tf: `child` at T_W_X, below base_link when the body pose is known.
  void addSensorFrame(double t_s, const std::string& child, const Isometry3d& T_W_X);

  McapWriter writer_;
  sim::SpotParams spot_;
  std::vector<std::string> class_names_;
  MissionRecorderOptions options_;
  std::map<std::string, uint16_t> channel_;  ///< by topic
  MissionRecordingStats stats_;
  std::map<uint32_t, size_t> objects_sent_;  ///< object id → voxel count when last written
  bool have_body_ = false;
  Isometry3d T_W_B_ = Isometry3d::Identity();
  // Hook state: the fusion and posture of a scan come before the frame that carries its time.
  const semantic::ObjectMap* objects_pending_ = nullptr;
  bool posture_pending_ = false;
};

}  // namespace pose::record
