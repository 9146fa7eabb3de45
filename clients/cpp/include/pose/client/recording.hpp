#pragma once
/// Recorded frames: a folder of the frames a robot sent (scans, poses, images, masks),
/// written while a mission runs and streamed to a server later (`pose robot --replay`).
/// Part of the robot-side library (pose::robot_client): wire messages only.
#include <filesystem>
#include <fstream>
#include <string>

#include "pose/client/robot_client.hpp"
#include "pose/v1/pose.pb.h"

namespace pose::client {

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
