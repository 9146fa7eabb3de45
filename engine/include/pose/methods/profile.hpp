#pragma once
/// Every module's Options of one parameter profile, built in one place from a
/// params::ParameterSet (engine/profiles/*.yaml). A value that several modules share — ρ_max,
/// d_max, δ_b, the LiDAR's field of view, the panorama size — is read once here and set in
/// every Options struct that needs it, so no module's own default can silently win.
#include <string>

#include "pose/mapping/frame_mapper.hpp"
#include "pose/params/parameter_set.hpp"
#include "pose/planning/exploration_planner.hpp"
#include "pose/sim/ground_truth.hpp"
#include "pose/sim/mission.hpp"
#include "pose/sim/spot.hpp"
#include "pose/vlm/session.hpp"

namespace pose::methods {

struct Profile {
  std::string name = "sim";
  sim::SpotParams spot;
  /// The mission loop's options (seed 1; `pose sim` sets the run's seed and flags).
  sim::MissionOptions mission;
  sim::GroundTruthOptions ground_truth;
  /// The mapping step of a planning server's session (same values as `mission`'s).
  mapping::FrameMapperOptions mapping;
  /// The method-independent part of the planner's configuration (methods::plannerConfig
  /// adds the method, the mission's bounds and targets).
  planning::PlannerConfig planner;
  vlm::SessionOptions vlm_session;
  double detection_range_m = 6.0;  ///< d_max (also in mission.fusion and mapping.fusion)
};

/// Builds every Options struct from `parameters`; throws InvalidArgument naming the key for
/// a bad value, and for a key of the set that the builder does not use.
Profile buildProfile(const params::ParameterSet& parameters);
/// buildProfile(ParameterSet::builtin(name)).
Profile builtinProfile(const std::string& name);

}  // namespace pose::methods
