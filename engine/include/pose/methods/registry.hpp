#pragma once
/// The paper's seven methods (DESIGN.md §7, Tables I–II), listed once: each name maps to
/// one configuration of the one planner. Everything that needs the list — the planner's
/// configuration, the VLM use, `pose bench`'s default suite, the CLI help — reads it here.
#include <cstdint>
#include <string>
#include <vector>

#include "pose/planning/exploration_planner.hpp"

namespace pose::methods {

enum class Method : uint8_t { kSedem, kSedem5Dof, kVlmAtArrival, kPose, kPoseWoVp, kPoseWoPs, kPoseWoAa };

struct MethodSpec {
  Method id;
  const char* name;                  ///< the contract name ("pose-wo-aa")
  planning::PostureMode posture_mode;
  bool inflate_box;                  ///< eq. (4) over the box inflated by δ_b (false: sedem-5dof)
  bool pruning;                      ///< VLM sessions choose each object's semantic viewpoints
  bool arrival_vlm;                  ///< the VLM picks the postures on arrival (vlm-at-arrival)
  const char* summary;               ///< one line for help texts
};

/// The seven, in the order of the paper's tables.
const std::vector<MethodSpec>& allMethods();
/// The spec of `name`; throws InvalidArgument naming the available methods.
const MethodSpec& methodSpec(const std::string& name);
const MethodSpec& methodSpec(Method id);
/// The names, in table order.
std::vector<std::string> methodNames();
/// "sedem, sedem-5dof, ..." for messages and help.
std::string methodList();

}  // namespace pose::methods
