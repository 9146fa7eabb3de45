#pragma once
/// The methods of the paper's experiment as named configurations of one planner (DESIGN.md
/// §7), and the adapter that lets the planner's executor drive a simulated mission.
///
/// Available: `sedem` (planar baseline: exploration + best-per-sector semantic viewpoints,
/// level body); `sedem-5dof` (same candidates, the highest-gain posture over the uninflated
/// box, executed facing the object); `vlm-at-arrival` (no pruning; at each semantic
/// viewpoint the consult model picks the postures from the panorama, the robot waits for
/// it); `pose` (postures over the box inflated by δ_b, VLM pruning, aim-aligned execution)
/// and its ablations `pose-wo-vp` (no pruning), `pose-wo-ps` (level body), `pose-wo-aa`
/// (face the object, then tilt).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pose/planning/executor.hpp"
#include "pose/sim/mission.hpp"
#include "pose/vlm/session_manager.hpp"

namespace pose::methods {

/// Method names that runMission can run with a planner (not "scripted").
std::vector<std::string> plannerMethods();

/// What a planner is told about its mission: the volume to explore, the detector's classes
/// and which of them to inspect, and the parameter profile. Nothing of the scene's geometry:
/// a planning server gets exactly this from the robot (OpenSession).
struct MissionBrief {
  AlignedBox3d bounds_W;
  std::vector<std::string> class_names;  ///< the detector's classes, in class-id order
  std::vector<uint16_t> target_classes;  ///< ids into class_names, ascending
  std::string profile = "sim";           ///< "sim" or "real" (DESIGN.md §4)
  /// The brief of a simulated scene: bounds = the scene volume, targets = the classes of
  /// its target objects.
  static MissionBrief fromWorld(const sim::SimWorld& world);
};

/// The planner configuration of `method` for a mission: D / ρ_max / d_max from the brief's
/// parameter profile (DESIGN.md §4). Throws InvalidArgument for an unknown method, naming
/// the available ones, or an unknown profile.
planning::PlannerConfig plannerConfig(const std::string& method, const MissionBrief& brief, uint64_t seed);
planning::PlannerConfig plannerConfig(const std::string& method, const sim::SimWorld& world, uint64_t seed);

/// Whether `method` prunes semantic viewpoints with VLM sessions (pose, pose-wo-ps, pose-wo-aa).
bool usesPruning(const std::string& method);
/// Whether `method` asks the VLM for postures on arrival (vlm-at-arrival).
bool usesArrivalVlm(const std::string& method);

/// Run-level settings of a planner method beyond its configuration.
struct RunSettings {
  /// Which VLM provider answers (default: offline rules, overridden by POSE_VLM_* in the
  /// environment where makePlannerTour reads it).
  vlm::ProviderConfig provider;
  std::string out_dir;  ///< VLM calls are saved under out_dir/vlm ("" = not saved)
  vlm::Clock clock = vlm::Clock::kSimulated;
};

/// The VLM session configuration of a scene (DESIGN.md §4: ≤ 3 kept, 5 in the real profile).
vlm::VlmConfig vlmConfig(const planning::PlannerConfig& config, const MissionBrief& brief,
                         const planning::RobotModel& robot);

/// What the planner needs to know about Spot.
planning::RobotModel robotModel(const sim::SpotParams& spot);

/// Runs the receding-horizon executor as the mission's tour source.
class PlannerTour : public sim::TourSource {
 public:
  PlannerTour(const planning::PlannerConfig& config, const planning::RobotModel& robot,
              const planning::ExecutorOptions& options = {});
  /// With VLM use: `vlm` configures the sessions, `provider` answers them.
  PlannerTour(const planning::PlannerConfig& config, const planning::RobotModel& robot,
              const planning::ExecutorOptions& options, const vlm::VlmConfig& vlm,
              std::unique_ptr<vlm::Provider> provider, bool pruning, bool arrival);
  ~PlannerTour() override;
  std::optional<sim::TourStep> next(const sim::MissionView& view) override;
  std::string method() const override { return method_; }
  bool reportsCollisions() const override { return true; }
  bool settlesAtEnd() const override { return true; }
  std::string endReason() const override;
  std::vector<std::pair<double, std::string>> events() const override;
  std::vector<double> cycleTimesMs() const override { return executor_.cycleTimesMs(); }
  std::optional<sim::VlmReport> vlm() const override;
  const planning::Executor& executor() const { return executor_; }
  const vlm::SessionManager* sessions() const { return sessions_.get(); }

 private:
  std::string method_;
  planning::Executor executor_;
  std::unique_ptr<vlm::Provider> provider_;
  std::unique_ptr<vlm::SessionManager> sessions_;
  std::unique_ptr<vlm::ArrivalConsultant> arrival_;
};

/// A PlannerTour for `method` in `world` (config from plannerConfig, robot from `spot`).
/// Methods with VLM use get the provider of `run` (with POSE_VLM_* from the environment
/// applied on top when `use_environment`).
std::unique_ptr<PlannerTour> makePlannerTour(const std::string& method, const MissionBrief& brief,
                                             const sim::SpotParams& spot, uint64_t seed, const RunSettings& run = {},
                                             bool use_environment = true);
std::unique_ptr<PlannerTour> makePlannerTour(const std::string& method, const sim::SimWorld& world,
                                             const sim::SpotParams& spot, uint64_t seed, const RunSettings& run = {},
                                             bool use_environment = true);

}  // namespace pose::methods
