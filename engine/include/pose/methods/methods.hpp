#pragma once
/// The methods of the paper's experiment as named configurations of one planner (DESIGN.md
/// §7), and the adapter that lets the planner's executor drive a simulated mission.
///
/// Available now: `sedem` (the planar baseline: exploration + best-per-sector semantic
/// viewpoints, level body). The posture-aware and VLM methods plug into the same planner
/// in later work; asking for one of them is an error that says so.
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
