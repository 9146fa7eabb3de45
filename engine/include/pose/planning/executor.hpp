#pragma once
/// Receding-horizon executor (POSE Sec. IV-E): turns the planner's tours into robot
/// commands, one short leg at a time, re-planning periodically and on events.
///
/// State machine (one transition per next() call):
///
///   kPlan ──tour──▶ kTravel ──at semantic vp──▶ kAlign ──yaw reached──▶ capture ─▶ kPlan
///     │               │  ├─at exploration vp──────────────────────────────────▶ kPlan
///     │               │  ├─period elapsed / new object / leg invalid ─────────▶ kPlan
///     │               │  └─blocked (the last leg was cut short)──▶ kRecover ──▶ kPlan
///     └─empty tour──▶ kDone ("exploration complete")     (repeated blocks ──▶ kDone "stuck")
///
/// kTravel emits Move commands of at most max_leg_m along the simplified path to the first
/// tour viewpoint, each validated against the current grid first (planning through unknown
/// space is allowed; a leg that now crosses a blocked cell triggers a re-plan). kRecover
/// backs up along the travelled path. A viewpoint on whose way the robot was blocked
/// `max_blocks_per_target` times is excluded from later tours. Every decision that changes
/// the plan is logged with the simulated time.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pose/planning/exploration_planner.hpp"
#include "pose/robot/command.hpp"

namespace pose::planning {

/// What an arrival advisor is told at a semantic viewpoint (vlm-at-arrival).
struct ArrivalQuery {
  double t_s = 0.0;
  Vector2d position_W = Vector2d::Zero();
  double yaw_rad = 0.0;
  const map::OccupancyMap* map = nullptr;
  const semantic::ObjectModel* object = nullptr;
  const cv::Mat* panorama = nullptr;  ///< the frame captured on arrival (BGR), may be null
  const PostureGridOptions* grid = nullptr;
  PostureGains gains;                 ///< eq. (4) over the grid at this viewpoint
};

struct ArrivalAdvice {
  bool ok = false;                                       ///< false: the executor uses eq. (4)
  std::vector<std::pair<double, double>> postures_rad;   ///< (pitch, roll) to take, in order
  double wait_s = 0.0;                                   ///< how long the robot waits for it
  std::string note;                                      ///< for the event log
};

/// Chooses the postures at a semantic viewpoint on arrival (the vlm-at-arrival baseline).
class ArrivalAdvisor {
 public:
  virtual ~ArrivalAdvisor() = default;
  virtual ArrivalAdvice advise(const ArrivalQuery& query) = 0;
};

struct ExecutorOptions {
  double replan_period_s = 2.0;
  double max_leg_m = 1.5;
  double arrive_tolerance_m = 0.3;
  double yaw_tolerance_rad = 5.0 * 3.14159265358979323846 / 180.0;
  double backup_m = 1.0;           ///< how far recovery backs up along the travelled path
  int max_blocks_per_target = 2;   ///< then the viewpoint is excluded
  int max_blocked_streak = 8;      ///< consecutive blocked legs without progress: stuck
  int max_calls_without_time = 20; ///< next() calls at one simulated time: stuck (never a hang)
};

/// What the executor sees at each call.
struct ExecutorInput {
  double t_s = 0.0;
  Vector2d position_W = Vector2d::Zero();
  double yaw_rad = 0.0;
  const map::OccupancyMap* map = nullptr;
  const semantic::ObjectMap* objects = nullptr;  ///< may be null
  const cv::Mat* panorama = nullptr;             ///< latest camera frame (BGR), may be null
  std::span<const uint64_t> touched_blocks;      ///< map blocks changed since the last call
  bool blocked = false;                          ///< the last command was cut short by a collision
};

struct ExecutorEvent {
  double t_s;
  std::string text;
};

class Executor {
 public:
  enum class State : uint8_t { kPlan, kTravel, kAlign, kRecover, kDone };

  Executor(const PlannerConfig& config, const RobotModel& robot, const ExecutorOptions& options = {});

  /// The next command, or nothing once the executor is done (see endReason()).
  std::optional<robot::Command> next(const ExecutorInput& in);

  State state() const { return state_; }
  /// "exploration_complete" or "stuck" once done; empty before.
  const std::string& endReason() const { return end_reason_; }
  const std::vector<ExecutorEvent>& events() const { return events_; }
  /// Wall-clock time of every planning cycle (ms).
  const std::vector<double>& cycleTimesMs() const { return cycle_ms_; }
  const Plan& lastPlan() const { return last_plan_; }
  const std::optional<Viewpoint>& target() const { return target_; }
  /// On arrival at a semantic viewpoint: capture, ask `advisor` (waiting for its reply),
  /// then take the postures it names, facing the object (null: eq. (4) per PostureMode).
  /// Not owned.
  void setArrivalAdvisor(ArrivalAdvisor* advisor) { advisor_ = advisor; }
  ExplorationPlanner& planner() { return planner_; }
  const ExplorationPlanner& planner() const { return planner_; }
  size_t visitedSemanticViewpoints() const { return visited_semantic_; }
  size_t postures() const { return postures_; }

 private:
  bool replan(const ExecutorInput& in, const std::string& why);
  std::optional<robot::Command> finish(const ExecutorInput& in, const std::string& reason, const std::string& text);
  void log(double t_s, const std::string& text);
  std::optional<robot::Command> recover(const ExecutorInput& in);
  std::optional<robot::Command> observeSemantic(const ExecutorInput& in);
  /// A Move towards w, at most max_leg_m long.
  robot::Command legTowards(const Vector2d& from, const Vector2d& w) const;

  /// The observation chosen on arrival at a semantic viewpoint: heading, then posture.
  struct PendingObservation {
    double yaw_rad = 0.0, pitch_rad = 0.0, roll_rad = 0.0;
    bool tilted = false;
    // Arrival advisor: capture, ask, then the advised postures one by one.
    bool ask = false, captured = false, asked = false;
    std::vector<std::pair<double, double>> queue;
  };
  std::optional<robot::Command> adviseAndObserve(const ExecutorInput& in);
  void completeObservation(const ExecutorInput& in);
  /// Eq. (4) for the target viewpoint: the grid its candidate carries from sampling while
  /// the map along its rays is unchanged, else evaluated afresh (`fresh` says which).
  PostureGains carriedPosture(const ExecutorInput& in, const semantic::ObjectModel& object, bool* fresh);
  /// A kObserve at (pitch, roll) where the robot stands; counts it in postures().
  robot::Command postureCommand(const ExecutorInput& in, double pitch_rad, double roll_rad);
  ArrivalAdvisor* advisor_ = nullptr;
  std::optional<PendingObservation> pending_;
  ExplorationPlanner planner_;
  ExecutorOptions options_;
  State state_ = State::kPlan;
  std::string end_reason_;
  std::vector<ExecutorEvent> events_;
  std::vector<double> cycle_ms_;
  Plan last_plan_;
  std::optional<Viewpoint> target_;
  std::vector<Vector2d> waypoints_;
  std::vector<Vector2d> history_;  ///< travelled positions, ≥ 0.5 m apart
  std::vector<Viewpoint> excluded_;
  Vector2d last_position_ = Vector2d::Zero();
  bool have_last_position_ = false;
  bool started_ = false;
  double last_call_t_ = -1e9;
  int calls_at_same_time_ = 0;
  double last_plan_t_ = -1e9;
  size_t last_object_count_ = 0;
  int blocks_on_target_ = 0;
  int blocked_streak_ = 0;
  Vector2d streak_start_ = Vector2d::Zero();
  size_t visited_semantic_ = 0;
  size_t postures_ = 0;
};

const char* toString(Executor::State s);

}  // namespace pose::planning
