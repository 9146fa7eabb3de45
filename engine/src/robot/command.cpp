#include "pose/robot/command.hpp"

namespace pose::robot {

const char* toString(Command::Kind kind) {
  switch (kind) {
    case Command::Kind::kMove: return "move";
    case Command::Kind::kMoveBack: return "move_back";
    case Command::Kind::kTurn: return "turn";
    case Command::Kind::kCapture: return "capture";
    case Command::Kind::kObserve: return "observe";
    case Command::Kind::kWait: return "wait";
  }
  return "?";
}

}  // namespace pose::robot
