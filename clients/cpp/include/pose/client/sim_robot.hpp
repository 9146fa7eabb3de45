#pragma once
/// Adapters that put a robot behind the RobotClient:
///  - RemoteTour: the simulator's robot drives its mission through the server. It streams
///    every frame the mission takes (scan, panorama, detector masks) and asks the server
///    for each next step, so runMission with a RemoteTour gives the same metrics.json as
///    runMission with the in-process planner for the same seed (tests/service).
///  - FrameRecorder / replayRecording: a recorded folder of frames (scans, poses, images,
///    masks), written while a mission runs and streamed to a server later.
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pose/client/robot_client.hpp"
#include "pose/methods/methods.hpp"
#include "pose/sim/mission.hpp"
#include "pose/sim/sim_world.hpp"

namespace pose::client {

/// The OpenSession request for a simulated mission: the brief of the scene, the method,
/// the seed, the profile and the panorama size of the mission options.
v1::OpenSessionRequest openRequestFor(const sim::SimWorld& world, const std::string& robot_name,
                                      const std::string& method, uint64_t seed, const sim::MissionOptions& options,
                                      const std::string& vlm_provider = "");

/// A mission frame as the wire message a robot sends (body pose from `spot`; the panorama
/// as PNG with its exact pose; masks as a 16-bit PNG with class names).
v1::SensorFrame encodeFrame(const sim::SensorFrameView& frame, const sim::SpotParams& spot,
                            const std::vector<std::string>& class_names);

class RemoteTour : public sim::TourSource {
 public:
  /// `client` has an open session for `method`; not owned.
  RemoteTour(RobotClient& client, std::string method, sim::SpotParams spot, std::vector<std::string> class_names);

  /// The hook that streams frames (MissionHooks::on_frame). Frames are optionally also
  /// written to `recorder`.
  sim::FrameFn frameHook(class FrameRecorder* recorder = nullptr);

  std::optional<sim::TourStep> next(const sim::MissionView& view) override;
  std::string method() const override { return method_; }
  bool reportsCollisions() const override { return true; }
  bool settlesAtEnd() const override { return true; }
  std::string endReason() const override { return end_reason_.empty() ? "tour_end" : end_reason_; }
  std::vector<std::pair<double, std::string>> events() const override;
  std::vector<double> cycleTimesMs() const override;
  std::optional<sim::VlmReport> vlm() const override;

  /// Wall-clock seconds spent in NextCommand calls and in encoding + sending frames.
  double commandWallS() const { return command_wall_s_; }
  double streamWallS() const { return stream_wall_s_; }

 private:
  const v1::PlannerReport& report() const;

  RobotClient& client_;
  std::string method_;
  sim::SpotParams spot_;
  std::vector<std::string> class_names_;
  std::string end_reason_;
  mutable std::optional<v1::PlannerReport> report_;  // fetched once, after the mission
  double command_wall_s_ = 0.0, stream_wall_s_ = 0.0;
};

/// A recording: <dir>/session.json (the OpenSession request, protobuf JSON) and
/// <dir>/frames.pb (SensorFrame messages, each prefixed by its varint length).
class FrameRecorder {
 public:
  /// Creates the folder; throws IoError.
  FrameRecorder(const std::filesystem::path& dir, const v1::OpenSessionRequest& open);
  void write(const v1::SensorFrame& frame);
  size_t frames() const { return frames_; }

 private:
  std::ofstream out_;
  size_t frames_ = 0;
};

struct ReplayResult {
  v1::Session session;
  v1::StreamSummary summary;
  size_t frames_read = 0;
};

/// Opens a session from <dir>/session.json (robot name replaced when non-empty) and streams
/// every frame of <dir>/frames.pb. Throws FormatError naming the file for a bad recording.
ReplayResult replayRecording(RobotClient& client, const std::filesystem::path& dir, const std::string& robot_name);

}  // namespace pose::client
