#pragma once
/// The seam between a robot and whatever decides its next command. A robot — the
/// simulator's mission loop (sim::MissionRunner), a real robot behind the planning server —
/// asks a CommandSource for one command at a time, showing it a MissionView; the planner
/// (methods::PlannerTour), a scripted tour (sim::ScriptedTour) and a remote planning server
/// (client::RemoteTour) are command sources. Nothing here knows the simulator.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pose/robot/body_state.hpp"
#include "pose/robot/command.hpp"

namespace pose::map {
class OccupancyMap;
}
namespace pose::semantic {
class ObjectMap;
}
namespace pose::sensors {
struct CameraFrame;
}

namespace pose::robot {

/// What a command source may look at when choosing the next command. Pointers are not
/// owned and valid for the duration of the call.
struct MissionView {
  double t_s = 0.0;  ///< the robot's mission clock
  BodyState state;
  const map::OccupancyMap* map = nullptr;
  const semantic::ObjectMap* objects = nullptr;       ///< null without semantic mapping
  const sensors::CameraFrame* last_frame = nullptr;   ///< the latest camera frame, null before the first
  /// Map blocks (packed indices) that scans changed since the previous next() call.
  std::vector<uint64_t> touched_blocks;
  /// The previous command was cut short because the robot's footprint would have hit
  /// something (only for sources that reportsCollisions()).
  bool blocked = false;
};

/// What a source's VLM use amounts to (metrics.json "vlm").
struct VlmReport {
  std::string provider;
  bool provider_is_model = false;  ///< false: the offline rules decided
  size_t sessions = 0, consults = 0, heartbeats = 0, arrivals = 0, failures = 0;
  size_t skipped_consults = 0;  ///< not sent: their inputs matched the verdict's
  bool tokens_estimated = true;
  /// (time of the reply, cumulative tokens in thousands) after every call.
  std::vector<std::pair<double, double>> tokens_k_at;
};

/// Not thread-safe: one robot asks one source, from one thread.
class CommandSource {
 public:
  virtual ~CommandSource() = default;
  /// The next command, or nothing when the source has no more (the mission then ends).
  virtual std::optional<Command> next(const MissionView& view) = 0;
  /// Method name recorded in metrics.json (DESIGN.md §7 names for planners).
  virtual std::string method() const = 0;
  /// True: a drive into an obstacle stops where the footprint would first touch it and the
  /// next view says blocked. False (scripted tours): such a command is an error.
  virtual bool reportsCollisions() const { return false; }
  /// True: when next() returns nothing past the coverage goal, the robot stands still for
  /// one plateau window so that the termination rule decides (planners: "nothing left" is
  /// the robot stopping, not the end of the experiment). False: the mission ends there.
  virtual bool settlesAtEnd() const { return false; }
  /// Why next() returned nothing (metrics.json end_reason).
  virtual std::string endReason() const { return "tour_end"; }
  /// Time-stamped decisions worth a line in the mission log (events.log).
  virtual std::vector<std::pair<double, std::string>> events() const { return {}; }
  /// Wall-clock time of each planning cycle, ms (metrics.json compute.planner).
  virtual std::vector<double> cycleTimesMs() const { return {}; }
  /// VLM calls made, if the source uses a VLM.
  virtual std::optional<VlmReport> vlm() const { return std::nullopt; }
  /// The robot's mission is over (by the termination rule, the time limit or the source's
  /// own end): called once, before the reports above are read, so that a source that keeps
  /// them elsewhere (a planning server) can fetch them.
  virtual void missionEnded() {}
  /// The robot reads the reports above mid-mission (at the paper's cutoff, when the mission
  /// goes on to the source's own end): a source that keeps them elsewhere fetches them now.
  virtual void refreshReports() {}
};

}  // namespace pose::robot
