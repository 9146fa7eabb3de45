#pragma once
/// One robot's engine session on the planning server: its maps (fed by the sensor stream
/// through the same FrameMapper as the simulator's mission loop), its planner (a
/// methods::PlannerTour, VLM sessions included) and the robot's frame count. Thread-safe:
/// every public member locks the session.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "pose/mapping/frame_mapper.hpp"
#include "pose/methods/methods.hpp"
#include "pose/record/mission_recorder.hpp"
#include "pose/v1/pose.pb.h"

namespace pose::service {

struct SessionSettings {
  std::string robot_name, profile = "sim", method = "pose", vlm_provider;
  uint64_t seed = 1;
  methods::MissionBrief brief;
  int panorama_width = 1024, panorama_height = 512;
  bool occupancy_only = false;
  /// VLM calls are saved under this folder ("" = not saved).
  std::string vlm_log_dir;
  /// The session is recorded to this MCAP file (OpenSession.record_mcap; "" = not recorded).
  std::string recording_path;
};

/// The settings an OpenSession request asks for; throws InvalidArgument naming the field.
SessionSettings settingsFromRequest(const v1::OpenSessionRequest& request);

/// A frame decoded and validated, ready to map.
struct DecodedFrame {
  double t_s = 0.0;
  std::optional<Isometry3d> T_W_B;  ///< body pose, when the frame has one
  bool has_cloud = false;
  sensors::LidarScan scan;      ///< origin_W and points_W (what the mapper takes)
  Isometry3d T_W_L = Isometry3d::Identity();  ///< the cloud's sensor pose
  bool has_image = false;
  cv::Mat rgb;                  ///< CV_8UC3
  Isometry3d T_W_C = Isometry3d::Identity();
  bool has_masks = false;
  cv::Mat instance;             ///< CV_32SC1
  std::vector<sensors::MaskInfo> masks;
};

class PlanningSession {
 public:
  /// Throws InvalidArgument for settings the planner refuses (unknown method, ...).
  PlanningSession(std::string id, SessionSettings settings);
  /// Finishes the recording, if any (finishRecording; errors are swallowed here).
  ~PlanningSession();

  const std::string& id() const { return id_; }
  const SessionSettings& settings() const { return settings_; }
  v1::Session describe() const;

  /// Decodes a frame against this session (panorama size, class names); throws
  /// InvalidArgument naming the field. Does not lock: call before mapFrame.
  DecodedFrame decode(const v1::SensorFrame& frame) const;
  /// Maps a decoded frame (insert the scan, fuse the panorama) and wakes waiters whose
  /// frame count is reached. Returns the points inserted.
  size_t mapFrame(const DecodedFrame& frame);
  uint64_t framesMapped() const;

  using Clock = std::chrono::steady_clock;
  /// Runs ready(true) once framesMapped() >= frames (now, or from the mapFrame that gets
  /// there), or ready(false) from expireWaits after `expires`. Returns a ticket for cancelWait.
  uint64_t whenMapped(uint64_t frames, Clock::time_point expires, std::function<void(bool)> ready);
  /// Drops a waiter that has not run yet; false if it already ran (or never existed).
  bool cancelWait(uint64_t ticket);
  /// Runs ready(false) for every waiter past its expiry.
  void expireWaits(Clock::time_point now);

  /// The planner's next command for the robot in `request` (frames must be mapped already).
  v1::RobotCommand nextCommand(const v1::NextCommandRequest& request);
  v1::Tour tour() const;
  v1::PlannerReport report() const;
  /// The posture for a robot standing at a semantic viewpoint of object `object_id`
  /// (eq. (4) over the session's map; aim-aligned per eqs. (5)-(8) for the pose methods).
  v1::PostureCommand arrival(const v1::ArrivalReport& report) const;
  v1::MapExport exportMap(const v1::ExportMapRequest& request) const;

  /// Runs f with the occupancy map under the session's lock (queries naming a session).
  void withMap(const std::function<void(const map::OccupancyMap&)>& f) const;
  /// The posture-grid options the session's planner uses.
  planning::PostureGridOptions postureOptions() const;
  /// Calls f(version) with each new tour version; returns a handle for unwatch.
  uint64_t watch(std::function<void(uint64_t)> on_new_tour);
  void unwatch(uint64_t handle);

  /// Snapshot: <dir>/map.posemap, <dir>/objects.poseobj (object models, with semantic
  /// mapping) and <dir>/session.json (robot, method, frames, ...).
  void saveSnapshot(const std::filesystem::path& dir) const;
  /// Reads a snapshot saved by saveSnapshot into this session; true if there was one.
  /// Throws FormatError for a corrupt one.
  bool loadSnapshot(const std::filesystem::path& dir);
  bool resumed() const { return resumed_; }
  /// With a recording: writes the planner's events and viewpoints and closes the file.
  /// Idempotent. Throws IoError.
  void finishRecording();

 private:
  struct Waiter {
    uint64_t frames;
    Clock::time_point expires;
    std::function<void(bool)> ready;
  };
  void notifyLocked(std::vector<std::function<void(bool)>>* ready);
  void recordFrameLocked(const DecodedFrame& d);

  const std::string id_;
  const SessionSettings settings_;
  const int64_t opened_unix_ms_;
  mutable std::mutex mu_;
  mapping::FrameMapper mapper_;
  std::unique_ptr<methods::PlannerTour> planner_;
  std::unique_ptr<record::MissionRecorder> recorder_;  ///< null unless recording_path is set
  planning::PostureGridOptions posture_options_;
  planning::PostureMode posture_mode_ = planning::PostureMode::kLevel;
  double yaw_step_rad_ = 0.0;
  planning::RobotModel robot_;
  sensors::CameraFrame last_frame_;
  bool have_frame_ = false;
  uint64_t frames_ = 0;
  bool resumed_ = false;
  std::string end_reason_;
  uint64_t tour_version_ = 0;
  int64_t tour_planned_unix_ms_ = 0;
  std::map<uint64_t, Waiter> waiters_;  // by ticket
  std::map<uint64_t, std::function<void(uint64_t)>> watchers_;
  uint64_t next_ticket_ = 1;
};

}  // namespace pose::service
