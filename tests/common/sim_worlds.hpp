#pragma once
// Simulator scenes shared by the mission tests.
#include <string>

#include "pose/sim/sim_world.hpp"

namespace pose::test {

/// A 12 × 12 m hall with one tall target machine in the middle: a 2 × 1 × 1 m base with a
/// 3.5 m column whose top the level LiDAR cannot see from 3 m. `start` is the YAML start.
inline sim::SimWorld oneTargetWorld(const std::string& start = "{x: 2, y: 6}") {
  return sim::buildWorld(sim::parseScene(
      "name: one_target\nsize: [12, 12]\nheight: 5\nstarts: [" + start + "]\n"
      "objects:\n"
      "  - name: tower\n    id: 1\n    class: machine\n    target: true\n    pose: {x: 6, y: 6}\n"
      "    parts:\n      - {name: base, box: [2, 1, 1], at: [0, 0, 0.5]}\n"
      "      - {name: column, box: [0.5, 0.5, 3.5], at: [0.5, 0, 1.75]}\n",
      "one_target.yaml", "."));
}

}  // namespace pose::test
