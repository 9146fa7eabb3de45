#include "pose/sim/tour.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "pose/core/error.hpp"
#include "pose/core/file_io.hpp"
#include "pose/core/types.hpp"

namespace pose::sim {

std::vector<robot::Command> parseTour(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw FormatError(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root.IsMap() || !root["steps"] || !root["steps"].IsSequence()) {
    throw FormatError(source + ": a tour file needs a 'steps' list");
  }
  std::vector<robot::Command> steps;
  const YAML::Node list = root["steps"];
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    auto fail = [&](const std::string& what) -> void {
      throw FormatError(source + ":" + std::to_string(n.Mark().line + 1) + ": step " + std::to_string(i + 1) +
                        ": " + what);
    };
    auto num = [&](const YAML::Node& v, const std::string& field) {
      double d = NAN;
      try {
        d = v.as<double>();
      } catch (const YAML::Exception&) {
      }
      if (!std::isfinite(d)) fail("'" + field + "' must be a finite number");
      return d;
    };
    if (!n.IsMap() || n.size() != 1) fail("must be exactly one of move, turn_deg, observe");
    robot::Command s;
    if (n["move"]) {
      if (!n["move"].IsSequence() || n["move"].size() != 2) fail("'move' must be [x, y]");
      s.kind = robot::Command::Kind::kMove;
      s.x_m = num(n["move"][0], "move");
      s.y_m = num(n["move"][1], "move");
    } else if (n["turn_deg"]) {
      s.kind = robot::Command::Kind::kTurn;
      s.yaw_rad = num(n["turn_deg"], "turn_deg") * kDegToRad;
    } else if (n["observe"]) {
      const YAML::Node o = n["observe"];
      if (!o.IsMap()) fail("'observe' must be a mapping");
      for (const auto& kv : o) {
        if (!kv.first.IsScalar()) fail("observe: a key is not a plain name");
        const std::string k = kv.first.Scalar();
        if (k != "pitch_deg" && k != "roll_deg" && k != "hold_s") fail("observe: unknown key '" + k + "'");
      }
      s.kind = robot::Command::Kind::kObserve;
      s.hold_s = 1.0;  // the tour format's default dwell
      if (o["pitch_deg"]) s.pitch_rad = num(o["pitch_deg"], "pitch_deg") * kDegToRad;
      if (o["roll_deg"]) s.roll_rad = num(o["roll_deg"], "roll_deg") * kDegToRad;
      if (o["hold_s"]) s.hold_s = num(o["hold_s"], "hold_s");
      if (s.hold_s < 0) fail("'hold_s' must be >= 0");
    } else if (!n.begin()->first.IsScalar()) {  // "{a: 1}: ..." (fuzz finding: as<string> threw untyped)
      fail("a step's name is not a plain word");
    } else {
      fail("unknown step '" + n.begin()->first.Scalar() + "'");
    }
    steps.push_back(s);
  }
  return steps;
}

std::vector<robot::Command> loadTourFile(const std::string& path) {
  return parseTour(readWholeFile(path, "tour file", kMaxTextFileBytes), path);
}

}  // namespace pose::sim
