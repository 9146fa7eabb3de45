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
#include <string>
#include <vector>

#include "pose/sim/spot.hpp"

namespace pose::map {
class OccupancyMap;
}

namespace pose::sim {

struct TourStep {
  enum class Kind { kMove, kTurn, kObserve };
  Kind kind = Kind::kMove;
  double x_m = 0.0, y_m = 0.0;  ///< kMove target
  double yaw_rad = 0.0;         ///< kTurn heading
  double pitch_rad = 0.0, roll_rad = 0.0, hold_s = 1.0;  ///< kObserve posture
};

/// What a tour source may look at when choosing the next step.
struct MissionView {
  double t_s = 0.0;
  SpotState state;
  const map::OccupancyMap* map = nullptr;
  double object_coverage = 0.0, scene_coverage = 0.0;
};

class TourSource {
 public:
  virtual ~TourSource() = default;
  /// The next step, or nothing when the source has no more (the mission then ends).
  virtual std::optional<TourStep> next(const MissionView& view) = 0;
  /// Method name recorded in metrics.json (DESIGN.md §7 names for planners).
  virtual std::string method() const = 0;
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
