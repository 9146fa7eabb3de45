#pragma once
/// Scripted tours: a fixed list of robot commands read from a file, replayed as a
/// robot::CommandSource (the planners are the other sources).
///
/// Tour file (YAML):
///   steps:
///     - move: [x, y]                                        # turn to face, then drive
///     - turn_deg: 90                                        # turn in place to this yaw
///     - observe: {pitch_deg: -30, roll_deg: 0, hold_s: 1}   # tilt, hold (default 1 s), return level
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "pose/robot/command_source.hpp"

namespace pose::sim {

/// Replays a fixed list of steps.
class ScriptedTour : public robot::CommandSource {
 public:
  explicit ScriptedTour(std::vector<robot::Command> steps) : steps_(std::move(steps)) {}
  std::optional<robot::Command> next(const robot::MissionView&) override {
    if (index_ >= steps_.size()) return std::nullopt;
    return steps_[index_++];
  }
  std::string method() const override { return "scripted"; }
  const std::vector<robot::Command>& steps() const { return steps_; }

 private:
  std::vector<robot::Command> steps_;
  size_t index_ = 0;
};

/// Parses a tour file; throws FormatError "<source>:<line>: step N: ..." for bad steps.
std::vector<robot::Command> parseTour(const std::string& yaml_text, const std::string& source);
std::vector<robot::Command> loadTourFile(const std::string& path);

}  // namespace pose::sim
