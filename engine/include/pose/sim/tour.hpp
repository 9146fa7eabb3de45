#pragma once
/// What the robot is told to do next, and where it comes from. A scripted tour file is one
/// source; the planners of later issues are others, behind the same TourSource interface.
///
/// Tour file (YAML):
///   steps:
///     - move: [x, y]                                        # turn to face, then drive
///     - turn_deg: 90                                        # turn in place to this yaw
///     - observe: {pitch_deg: -30, roll_deg: 0, hold_s: 1}   # tilt, hold, return level
#include <memory>
#include <optional>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "pose/sim/spot.hpp"

namespace pose::map {
class OccupancyMap;
}
namespace pose::semantic {
class ObjectMap;
}
namespace pose::sensors {
struct CameraFrame;
}

namespace pose::sim {

struct TourStep {
  /// kMoveBack walks backwards to (x, y) (recovery); kCapture takes a level observation —
  /// one scan and one camera frame where the robot stands, no posture (not in N_post);
  /// kWait stands still for hold_s, sensors running (waiting on a VLM reply).
  enum class Kind { kMove, kTurn, kObserve, kMoveBack, kCapture, kWait };
  Kind kind = Kind::kMove;
  double x_m = 0.0, y_m = 0.0;  ///< kMove / kMoveBack target
  double yaw_rad = 0.0;         ///< kTurn heading
  double pitch_rad = 0.0, roll_rad = 0.0, hold_s = 1.0;  ///< kObserve posture
};

/// What a tour source may look at when choosing the next step.
struct MissionView {
  double t_s = 0.0;
  SpotState state;
  const map::OccupancyMap* map = nullptr;
  const semantic::ObjectMap* objects = nullptr;  ///< null without semantic mapping
  const sensors::CameraFrame* last_frame = nullptr;  ///< the latest camera frame, null before the first
  /// Map blocks (packed indices) that scans changed since the previous next() call.
  std::vector<uint64_t> touched_blocks;
  /// The previous step was cut short because Spot's footprint would have hit the scene
  /// (only for sources that reportsCollisions()).
  bool blocked = false;
  double object_coverage = 0.0, scene_coverage = 0.0;
};

/// What a source's VLM use amounts to (metrics.json "vlm").
struct VlmReport {
  std::string provider;
  bool provider_is_model = false;  ///< false: the offline rules decided
  size_t sessions = 0, consults = 0, heartbeats = 0, arrivals = 0, failures = 0;
  bool tokens_estimated = true;
  /// (time of the reply, cumulative tokens in thousands) after every call.
  std::vector<std::pair<double, double>> tokens_k_at;
};

class TourSource {
 public:
  virtual ~TourSource() = default;
  /// The next step, or nothing when the source has no more (the mission then ends).
  virtual std::optional<TourStep> next(const MissionView& view) = 0;
  /// Method name recorded in metrics.json (DESIGN.md §7 names for planners).
  virtual std::string method() const = 0;
  /// True: a drive into the scene stops where the footprint would first touch it and the
  /// next view says blocked. False (scripted tours): such a step is an error.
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
};

/// Replays a fixed list of steps.
class ScriptedTour : public TourSource {
 public:
  explicit ScriptedTour(std::vector<TourStep> steps) : steps_(std::move(steps)) {}
  std::optional<TourStep> next(const MissionView&) override {
    if (index_ >= steps_.size()) return std::nullopt;
    return steps_[index_++];
  }
  std::string method() const override { return "scripted"; }
  const std::vector<TourStep>& steps() const { return steps_; }

 private:
  std::vector<TourStep> steps_;
  size_t index_ = 0;
};

/// Parses a tour file; throws FormatError "<source>:<line>: step N: ..." for bad steps.
std::vector<TourStep> parseTour(const std::string& yaml_text, const std::string& source);
std::vector<TourStep> loadTourFile(const std::string& path);

}  // namespace pose::sim
