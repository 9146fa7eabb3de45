#pragma once
/// The planner as a robot's command source: a method's configuration (registry.hpp) over a
/// parameter profile (profile.hpp), for a mission described by a MissionBrief, with the
/// executor, its VLM sessions or arrival consultant, behind robot::CommandSource.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pose/methods/profile.hpp"
#include "pose/methods/registry.hpp"
#include "pose/planning/executor.hpp"
#include "pose/robot/command_source.hpp"
#include "pose/sim/sim_world.hpp"
#include "pose/vlm/session_manager.hpp"

namespace pose::methods {

/// What a planner is told about its mission: the volume to explore, the detector's classes
/// and which of them to inspect, and the parameter profile. Nothing of the scene's geometry:
/// a planning server gets exactly this from the robot (OpenSession).
struct MissionBrief {
  AlignedBox3d bounds_W;
  std::vector<std::string> class_names;  ///< the detector's classes, in class-id order
  std::vector<uint16_t> target_classes;  ///< ids into class_names, ascending
  Profile profile;                       ///< every module's options (name: "sim", "real", ...)
  /// The brief of a simulated scene: bounds = the scene volume, targets = the classes of
  /// its target objects.
  static MissionBrief fromWorld(const sim::SimWorld& world, const Profile& profile);
  /// With the scene's own built-in profile (world.spec.profile).
  static MissionBrief fromWorld(const sim::SimWorld& world);
};

/// The planner configuration of `method` for a mission: the brief's profile plus the
/// method's posture stage. Throws InvalidArgument for an unknown method, naming the
/// available ones, or a target class outside the class names.
planning::PlannerConfig plannerConfig(const std::string& method, const MissionBrief& brief, uint64_t seed);
planning::PlannerConfig plannerConfig(const std::string& method, const sim::SimWorld& world, uint64_t seed);

/// Run-level settings of a planner method beyond its configuration.
struct RunSettings {
  /// Which VLM provider answers (default: offline rules, overridden by POSE_VLM_* in the
  /// environment where makePlannerTour reads it).
  vlm::ProviderConfig provider;
  std::string out_dir;  ///< VLM calls are saved under out_dir/vlm ("" = not saved)
  vlm::Clock clock = vlm::Clock::kSimulated;
};

/// The VLM session configuration of a mission (≤ 3 kept, 5 in the real profile: the profile's).
vlm::VlmConfig vlmConfig(const planning::PlannerConfig& config, const MissionBrief& brief,
                         const planning::RobotModel& robot);

/// What the planner needs to know about Spot.
planning::RobotModel robotModel(const sim::SpotParams& spot);

/// Runs the receding-horizon executor as the mission's command source. Not thread-safe:
/// one robot asks it from one thread (the planning server locks the session around it).
class PlannerTour : public robot::CommandSource {
 public:
  PlannerTour(const planning::PlannerConfig& config, const planning::RobotModel& robot,
              const planning::ExecutorOptions& options = {});
  /// With VLM use: `vlm` configures the sessions, `provider` answers them.
  PlannerTour(const planning::PlannerConfig& config, const planning::RobotModel& robot,
              const planning::ExecutorOptions& options, const vlm::VlmConfig& vlm,
              std::unique_ptr<vlm::Provider> provider, bool pruning, bool arrival);
  ~PlannerTour() override;
  std::optional<robot::Command> next(const robot::MissionView& view) override;
  std::string method() const override { return method_; }
  bool reportsCollisions() const override { return true; }
  bool settlesAtEnd() const override { return true; }
  std::string endReason() const override;
  std::vector<std::pair<double, std::string>> events() const override;
  std::vector<double> cycleTimesMs() const override { return executor_.cycleTimesMs(); }
  std::optional<robot::VlmReport> vlm() const override;
  const planning::Executor& executor() const { return executor_; }
  const vlm::SessionManager* sessions() const { return sessions_.get(); }

 private:
  std::string method_;
  planning::Executor executor_;
  std::unique_ptr<vlm::Provider> provider_;
  std::unique_ptr<vlm::SessionManager> sessions_;
  std::unique_ptr<vlm::ArrivalConsultant> arrival_;
};

/// A PlannerTour for `method` (config from plannerConfig, robot from `spot`). Methods with
/// VLM use get the provider of `run` (with POSE_VLM_* from the environment applied on top
/// when `use_environment`).
std::unique_ptr<PlannerTour> makePlannerTour(const std::string& method, const MissionBrief& brief,
                                             const sim::SpotParams& spot, uint64_t seed, const RunSettings& run = {},
                                             bool use_environment = true);
std::unique_ptr<PlannerTour> makePlannerTour(const std::string& method, const sim::SimWorld& world,
                                             const sim::SpotParams& spot, uint64_t seed, const RunSettings& run = {},
                                             bool use_environment = true);

}  // namespace pose::methods
