#pragma once
/// The simulator as one robot behind the RobotClient (library pose::sim_client):
/// RemoteTour drives the simulator's mission through the server. It streams every frame the
/// mission takes (scan, panorama, detector masks) and asks the server for each next
/// command, so runMission with a RemoteTour gives the same metrics.json as runMission with
/// the in-process planner for the same seed (tests/service).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pose/client/recording.hpp"
#include "pose/client/robot_client.hpp"
#include "pose/methods/methods.hpp"
#include "pose/sim/mission.hpp"
#include "pose/sim/sim_world.hpp"

namespace pose::client {

/// The OpenSession request for a simulated mission: the brief of the scene, the method,
/// the seed, the profile's name and the panorama size of the mission options.
v1::OpenSessionRequest openRequestFor(const sim::SimWorld& world, const methods::Profile& profile,
                                      const std::string& robot_name, const std::string& method, uint64_t seed,
                                      const sim::MissionOptions& options, const std::string& vlm_provider = "");
/// With the scene's built-in profile.
v1::OpenSessionRequest openRequestFor(const sim::SimWorld& world, const std::string& robot_name,
                                      const std::string& method, uint64_t seed, const sim::MissionOptions& options,
                                      const std::string& vlm_provider = "");

/// A mission frame as the wire message a robot sends (body pose from `spot`; the panorama
/// as PNG with its exact pose; masks as a 16-bit PNG with class names).
v1::SensorFrame encodeFrame(const sim::SensorFrameView& frame, const sim::SpotParams& spot,
                            const std::vector<std::string>& class_names);

/// Not thread-safe (one mission loop drives it, like every command source).
class RemoteTour : public robot::CommandSource {
 public:
  /// `client` has an open session for `method`; not owned.
  RemoteTour(RobotClient& client, std::string method, sim::SpotParams spot, std::vector<std::string> class_names);

  /// The hook that streams frames (MissionHooks::on_frame). Frames are optionally also
  /// written to `recorder`.
  sim::FrameFn frameHook(class FrameRecorder* recorder = nullptr);

  std::optional<robot::Command> next(const robot::MissionView& view) override;
  std::string method() const override { return method_; }
  bool reportsCollisions() const override { return true; }
  bool settlesAtEnd() const override { return true; }
  std::string endReason() const override { return end_reason_.empty() ? "tour_end" : end_reason_; }
  std::vector<std::pair<double, std::string>> events() const override;
  std::vector<double> cycleTimesMs() const override;
  std::optional<robot::VlmReport> vlm() const override;
  /// Fetches the planner's report (events, cycle times, VLM use) from the server.
  void missionEnded() override;
  void refreshReports() override { missionEnded(); }

  /// Wall-clock seconds spent in NextCommand calls and in encoding + sending frames.
  double commandWallS() const { return command_wall_s_; }
  double streamWallS() const { return stream_wall_s_; }

 private:
  RobotClient& client_;
  std::string method_;
  sim::SpotParams spot_;
  std::vector<std::string> class_names_;
  std::string end_reason_;
  v1::PlannerReport report_;  // fetched by missionEnded() / refreshReports(); empty before
  double command_wall_s_ = 0.0, stream_wall_s_ = 0.0;
};

}  // namespace pose::client
