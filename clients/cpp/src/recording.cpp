#include "pose/client/recording.hpp"

#include <google/protobuf/io/zero_copy_stream_impl.h>
#include <google/protobuf/util/delimited_message_util.h>
#include <google/protobuf/util/json_util.h>

#include "pose/core/error.hpp"
#include "pose/core/file_io.hpp"

namespace pose::client {

FrameRecorder::FrameRecorder(const std::filesystem::path& dir, const v1::OpenSessionRequest& open) {
  std::filesystem::create_directories(dir);
  std::string json;
  google::protobuf::util::JsonPrintOptions jo;
  jo.add_whitespace = true;
  if (!google::protobuf::util::MessageToJsonString(open, &json, jo).ok()) {
    throw IoError("cannot write the recording's session.json");
  }
  std::ofstream(dir / "session.json") << json;
  out_.open(dir / "frames.pb", std::ios::binary | std::ios::trunc);
  if (!out_) throw IoError("cannot open '" + (dir / "frames.pb").string() + "' for writing");
}

void FrameRecorder::write(const v1::SensorFrame& frame) {
  if (!google::protobuf::util::SerializeDelimitedToOstream(frame, &out_)) throw IoError("recording: write failed");
  ++frames_;
}

ReplayResult replayRecording(RobotClient& client, const std::filesystem::path& dir, const std::string& robot_name) {
  const std::filesystem::path session_json = dir / "session.json", frames_pb = dir / "frames.pb";
  const std::string text = readWholeFile(session_json, "the recording's session.json", kMaxTextFileBytes);
  v1::OpenSessionRequest open;
  if (const auto st = google::protobuf::util::JsonStringToMessage(text, &open); !st.ok()) {
    throw FormatError("'" + session_json.string() + "' is not an OpenSessionRequest: " + std::string(st.message()));
  }
  if (!robot_name.empty()) open.set_robot_name(robot_name);
  ReplayResult result;
  result.session = client.open(open);
  std::ifstream in(frames_pb, std::ios::binary);
  if (!in) throw IoError("cannot read '" + frames_pb.string() + "'");
  google::protobuf::io::IstreamInputStream zin(&in);
  while (true) {
    v1::SensorFrame frame;
    bool clean_eof = false;
    if (!google::protobuf::util::ParseDelimitedFromZeroCopyStream(&frame, &zin, &clean_eof)) {
      if (clean_eof) break;
      throw FormatError("'" + frames_pb.string() + "': frame " + std::to_string(result.frames_read) +
                        " is truncated or not a SensorFrame");
    }
    frame.clear_session_id();
    client.send(std::move(frame));
    ++result.frames_read;
  }
  result.summary = client.finishStream();
  return result;
}

}  // namespace pose::client
