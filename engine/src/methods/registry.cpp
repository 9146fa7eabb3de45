#include "pose/methods/registry.hpp"

#include <stdexcept>

#include "pose/core/error.hpp"

namespace pose::methods {

const std::vector<MethodSpec>& allMethods() {
  using planning::PostureMode;
  static const std::vector<MethodSpec> kMethods = {
      {Method::kSedem, "sedem", PostureMode::kLevel, true, false, false,
       "planar baseline: exploration + best-per-sector semantic viewpoints, level body"},
      {Method::kSedem5Dof, "sedem-5dof", PostureMode::kFacing, false, false, false,
       "sedem's candidates with the highest-gain posture over the uninflated box, facing the object"},
      {Method::kVlmAtArrival, "vlm-at-arrival", PostureMode::kFacing, true, false, true,
       "no pruning; on arrival the VLM picks the postures from the panorama, the robot waits"},
      {Method::kPose, "pose", PostureMode::kAimAligned, true, true, false,
       "postures over the inflated box, VLM pruning, aim-aligned execution"},
      {Method::kPoseWoVp, "pose-wo-vp", PostureMode::kAimAligned, true, false, false, "pose without VLM pruning"},
      {Method::kPoseWoPs, "pose-wo-ps", PostureMode::kLevel, true, true, false, "pose with a level body"},
      {Method::kPoseWoAa, "pose-wo-aa", PostureMode::kFacing, true, true, false,
       "pose facing the object, then tilting (no aim-aligned execution)"},
  };
  return kMethods;
}

const MethodSpec& methodSpec(const std::string& name) {
  for (const MethodSpec& m : allMethods()) {
    if (name == m.name) return m;
  }
  throw InvalidArgument("method '" + name + "' is not available (planner methods: " + methodList() + ")");
}

const MethodSpec& methodSpec(Method id) {
  for (const MethodSpec& m : allMethods()) {
    if (m.id == id) return m;
  }
  throw std::logic_error("method id " + std::to_string(static_cast<int>(id)) + " is not registered");
}

std::vector<std::string> methodNames() {
  std::vector<std::string> names;
  for (const MethodSpec& m : allMethods()) names.emplace_back(m.name);
  return names;
}

std::string methodList() {
  std::string list;
  for (const MethodSpec& m : allMethods()) list += (list.empty() ? "" : ", ") + std::string(m.name);
  return list;
}

}  // namespace pose::methods
