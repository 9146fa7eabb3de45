#pragma once
/// One robot's engine session on the planning server: its maps (fed by the sensor stream
/// through the same FrameMapper as the simulator's mission loop), its planner (a
/// methods::PlannerTour, VLM sessions included), the robot's frame count, the NextCommand
/// calls waiting for frames and the tour watchers. Thread-safe: every public member locks
/// the session (gRPC threads call it concurrently); callbacks run after the lock is released.
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "pose/mapping/frame_mapper.hpp"
#include "pose/methods/methods.hpp"
#include "pose/record/mission_recorder.hpp"
#include "pose/sensors/omni_camera.hpp"
#include "pose/v1/pose.pb.h"
#include "server/frame_waiters.hpp"
#include "server/session_settings.hpp"
#include "wire/wire.hpp"

namespace pose::service {

class PlanningSession {
 public:
  /// Throws InvalidArgument for settings the planner refuses (unknown method, ...).
  PlanningSession(std::string id, SessionSettings settings);
  /// Finishes the recording, if any (finishRecording; errors are swallowed here).
  ~PlanningSession();

  const std::string& id() const { return id_; }
  const SessionSettings& settings() const { return settings_; }
  v1::Session describe() const;

  // --- the sensor stream -------------------------------------------------------------------
  /// What frames sent to this session must look like (wire::decodeFrame).
  const wire::FrameFormat& frameFormat() const { return frame_format_; }
  /// Maps a decoded frame (insert the scan, fuse the panorama) and wakes waiters whose
  /// frame count is reached. Returns the points inserted.
  size_t mapFrame(const wire::DecodedFrame& frame);
  uint64_t framesMapped() const;

  using Clock = FrameWaiters::Clock;
  /// Runs ready(true) once framesMapped() >= frames (now, or from the mapFrame that gets
  /// there), or ready(false) from expireWaits after `expires`. Returns a ticket for cancelWait.
  uint64_t whenMapped(uint64_t frames, Clock::time_point expires, FrameWaiters::Ready ready);
  /// Drops a waiter that has not run yet; false if it already ran (or never existed).
  bool cancelWait(uint64_t ticket);
  /// Runs ready(false) for every waiter past its expiry.
  void expireWaits(Clock::time_point now);

  // --- planning ----------------------------------------------------------------------------
  /// The planner's next command for the robot in `request` (frames must be mapped already).
  v1::RobotCommand nextCommand(const v1::NextCommandRequest& request);
  v1::Tour tour() const;
  v1::PlannerReport report() const;
  /// The observation for a robot standing at a semantic viewpoint of object `object_id`:
  /// the executor's own arrival choice (planning::chooseArrivalPosture) on the session's map.
  v1::PostureCommand arrival(const v1::ArrivalReport& report) const;
  /// Calls f(version) with each new tour version; returns a handle for unwatch.
  uint64_t watch(std::function<void(uint64_t)> on_new_tour);
  void unwatch(uint64_t handle);

  // --- queries and export ------------------------------------------------------------------
  v1::MapExport exportMap(const v1::ExportMapRequest& request) const;
  /// Runs f with the occupancy map under the session's lock (queries naming a session).
  void withMap(const std::function<void(const map::OccupancyMap&)>& f) const;
  /// The posture-grid options the session's planner uses.
  planning::PostureGridOptions postureOptions() const;

  // --- snapshots ---------------------------------------------------------------------------
  /// Snapshot: <dir>/map.posemap, <dir>/objects.poseobj (object models, with semantic
  /// mapping) and <dir>/session.json (robot, method, frames, ...).
  void saveSnapshot(const std::filesystem::path& dir) const;
  /// Reads a snapshot saved by saveSnapshot into this session; true if there was one.
  /// Throws FormatError for a corrupt one.
  bool loadSnapshot(const std::filesystem::path& dir);
  bool resumed() const;
  /// With a recording: writes the planner's events and viewpoints and closes the file.
  /// Idempotent. Throws IoError.
  void finishRecording();

 private:
  void recordFrameLocked(const wire::DecodedFrame& d);

  const std::string id_;
  const SessionSettings settings_;
  const wire::FrameFormat frame_format_;
  const int64_t opened_unix_ms_;
  mutable std::mutex mu_;
  mapping::FrameMapper mapper_;
  std::unique_ptr<methods::PlannerTour> planner_;
  std::unique_ptr<record::MissionRecorder> recorder_;  ///< null unless recording_path is set
  sensors::CameraFrame last_frame_;
  bool have_frame_ = false;
  uint64_t frames_ = 0;
  bool resumed_ = false;
  std::string end_reason_;
  uint64_t tour_version_ = 0;
  int64_t tour_planned_unix_ms_ = 0;
  FrameWaiters waiters_;
  std::map<uint64_t, std::function<void(uint64_t)>> watchers_;
};

}  // namespace pose::service
