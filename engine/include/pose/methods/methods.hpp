#pragma once
/// The methods of the paper's experiment as named configurations of one planner (DESIGN.md
/// §7), and the adapter that lets the planner's executor drive a simulated mission.
///
/// Available: `sedem` (planar baseline: exploration + best-per-sector semantic viewpoints,
/// level body); `sedem-5dof` (same candidates, the highest-gain posture over the uninflated
/// box, executed facing the object); `pose-wo-vp` (postures over the box inflated by δ_b,
/// aim-aligned execution); `pose-wo-aa` (the same postures, executed facing the object).
/// VLM pruning does not exist yet: `pose` runs as `pose-wo-vp` and `pose-wo-ps` as `sedem`,
/// and their events.log says so (methodNote).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "pose/planning/executor.hpp"
#include "pose/sim/mission.hpp"

namespace pose::methods {

/// Method names that runMission can run with a planner (not "scripted").
std::vector<std::string> plannerMethods();

/// The planner configuration of `method` in a scene: exploration bounds = the scene volume,
/// target classes = the classes of the scene's target objects, D / ρ_max / d_max from the
/// scene's parameter profile (DESIGN.md §4). Throws InvalidArgument for an unknown method,
/// naming the available ones.
planning::PlannerConfig plannerConfig(const std::string& method, const sim::SimWorld& world, uint64_t seed);

/// How `method` deviates from the paper's definition for now ("" when it does not).
std::string methodNote(const std::string& method);

/// What the planner needs to know about Spot.
planning::RobotModel robotModel(const sim::SpotParams& spot);

/// Runs the receding-horizon executor as the mission's tour source.
class PlannerTour : public sim::TourSource {
 public:
  PlannerTour(const planning::PlannerConfig& config, const planning::RobotModel& robot,
              const planning::ExecutorOptions& options = {});
  std::optional<sim::TourStep> next(const sim::MissionView& view) override;
  std::string method() const override { return method_; }
  bool reportsCollisions() const override { return true; }
  bool settlesAtEnd() const override { return true; }
  std::string endReason() const override;
  std::vector<std::pair<double, std::string>> events() const override;
  std::vector<double> cycleTimesMs() const override { return executor_.cycleTimesMs(); }
  const planning::Executor& executor() const { return executor_; }

 private:
  std::string method_;
  planning::Executor executor_;
};

/// A PlannerTour for `method` in `world` (config from plannerConfig, robot from `spot`).
std::unique_ptr<PlannerTour> makePlannerTour(const std::string& method, const sim::SimWorld& world,
                                             const sim::SpotParams& spot, uint64_t seed);

}  // namespace pose::methods
