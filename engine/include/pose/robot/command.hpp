#pragma once
/// What a planner tells a robot to do next: one primitive command. The planner's executor
/// produces them, the simulator executes them, the planning server sends them over the wire
/// (wire::toWire / fromWire) and a scripted tour file lists them (sim::parseTour).
#include <cstdint>
#include <string>

namespace pose::robot {

struct Command {
  enum class Kind : uint8_t {
    kMove,      ///< turn to face (x, y), then walk there
    kMoveBack,  ///< walk backwards to (x, y), keeping the body facing away from it (recovery)
    kTurn,      ///< turn in place to yaw
    kCapture,   ///< level observation: one scan and one camera frame, no posture (not in N_post)
    kObserve,   ///< tilt to (pitch, roll), hold hold_s, return level: a posture (counts in N_post)
    kWait,      ///< stand still for hold_s, sensors running (waiting on a VLM reply)
  };
  Kind kind = Kind::kMove;
  double x_m = 0.0, y_m = 0.0;  ///< kMove / kMoveBack target (world frame)
  double yaw_rad = 0.0;         ///< kTurn heading
  double pitch_rad = 0.0, roll_rad = 0.0;  ///< kObserve posture
  double hold_s = 0.0;          ///< kObserve dwell, kWait duration
};

/// "move", "move_back", "turn", "capture", "observe", "wait".
const char* toString(Command::Kind kind);

}  // namespace pose::robot
