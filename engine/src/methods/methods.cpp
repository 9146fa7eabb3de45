#include "pose/methods/methods.hpp"

#include <algorithm>

#include "pose/core/error.hpp"

namespace pose::methods {

std::vector<std::string> plannerMethods() {
  return {"sedem", "sedem-5dof", "pose-wo-vp", "pose-wo-aa", "pose-wo-ps", "pose"};
}

planning::PlannerConfig plannerConfig(const std::string& method, const sim::SimWorld& world, uint64_t seed) {
  const std::vector<std::string> known = plannerMethods();
  if (std::find(known.begin(), known.end(), method) == known.end()) {
    std::string list;
    for (const std::string& m : known) list += (list.empty() ? "" : ", ") + m;
    throw InvalidArgument("method '" + method + "' is not available (planner methods: " + list + ", or scripted)");
  }
  planning::PlannerConfig c;
  c.method = method;
  c.seed = seed;
  c.bounds_W = world.spec.bounds();
  for (const sim::ObjectSpec& o : world.spec.objects) {
    if (!o.target) continue;
    const uint16_t id = world.classId(o.semantic_class);
    if (std::find(c.target_classes.begin(), c.target_classes.end(), id) == c.target_classes.end()) {
      c.target_classes.push_back(id);
    }
  }
  std::sort(c.target_classes.begin(), c.target_classes.end());
  if (world.spec.profile == "real") {  // DESIGN.md §4, real-robot column
    c.semantic.standoffs_m = {1.2, 1.8, 2.4};
    c.semantic.ray_range_m = 3.5;
    c.gain.range_m = 3.5;
    c.posture.range_m = 3.5;
  }
  // The posture stage (POSE Sec. IV-B (c), IV-D). VLM pruning does not exist yet, so the
  // methods that differ from these only by it run without it (see methodNote()).
  if (method == "sedem-5dof") {
    c.posture_mode = planning::PostureMode::kFacing;  // highest gain, box not inflated, face then tilt
    c.posture.box_inflation_m = 0.0;
  } else if (method == "pose-wo-aa") {
    c.posture_mode = planning::PostureMode::kFacing;
  } else if (method == "pose-wo-vp" || method == "pose") {
    c.posture_mode = planning::PostureMode::kAimAligned;
  }
  return c;
}

std::string methodNote(const std::string& method) {
  if (method == "pose") return "pose runs as pose-wo-vp: VLM pruning is not implemented yet";
  if (method == "pose-wo-ps") return "pose-wo-ps runs as sedem: VLM pruning is not implemented yet";
  if (method == "pose-wo-aa") return "pose-wo-aa runs without VLM pruning (not implemented yet)";
  return "";
}

planning::RobotModel robotModel(const sim::SpotParams& spot) {
  planning::RobotModel r;
  r.speed_mps = spot.speed_mps;
  r.turn_rate_radps = spot.turn_rate_radps;
  r.footprint_length_m = spot.footprint_length_m;
  r.footprint_width_m = spot.footprint_width_m;
  r.lidar_height_m = spot.body_height_m + spot.lidar_offset_B.z();
  r.camera_height_m = spot.body_height_m + spot.camera_offset_B.z();
  r.camera_forward_m = spot.camera_offset_B.x();
  r.pitch_max_rad = spot.pitch_max_rad;
  r.roll_max_rad = spot.roll_max_rad;
  r.posture_hold_s = spot.posture_hold_s;
  return r;
}

PlannerTour::PlannerTour(const planning::PlannerConfig& config, const planning::RobotModel& robot,
                         const planning::ExecutorOptions& options)
    : method_(config.method), executor_(config, robot, options) {}

std::optional<sim::TourStep> PlannerTour::next(const sim::MissionView& view) {
  planning::ExecutorInput in;
  in.t_s = view.t_s;
  in.position_W = planning::Vector2d(view.state.x_m, view.state.y_m);
  in.yaw_rad = view.state.yaw_rad;
  in.map = view.map;
  in.objects = view.objects;
  in.touched_blocks = view.touched_blocks;
  in.blocked = view.blocked;
  const std::optional<planning::RobotCommand> cmd = executor_.next(in);
  if (!cmd) return std::nullopt;
  sim::TourStep step;
  switch (cmd->kind) {
    case planning::RobotCommand::Kind::kMove: step.kind = sim::TourStep::Kind::kMove; break;
    case planning::RobotCommand::Kind::kMoveBack: step.kind = sim::TourStep::Kind::kMoveBack; break;
    case planning::RobotCommand::Kind::kTurn: step.kind = sim::TourStep::Kind::kTurn; break;
    case planning::RobotCommand::Kind::kCapture: step.kind = sim::TourStep::Kind::kCapture; break;
    case planning::RobotCommand::Kind::kObserve:
      step.kind = sim::TourStep::Kind::kObserve;
      step.pitch_rad = cmd->pitch_rad;
      step.roll_rad = cmd->roll_rad;
      step.hold_s = cmd->hold_s;
      break;
  }
  step.x_m = cmd->x_m;
  step.y_m = cmd->y_m;
  step.yaw_rad = cmd->yaw_rad;
  return step;
}

std::string PlannerTour::endReason() const {
  return executor_.endReason().empty() ? "tour_end" : executor_.endReason();
}

std::vector<std::pair<double, std::string>> PlannerTour::events() const {
  std::vector<std::pair<double, std::string>> out;
  if (!methodNote(method_).empty()) out.emplace_back(0.0, methodNote(method_));
  for (const planning::ExecutorEvent& e : executor_.events()) out.emplace_back(e.t_s, e.text);
  return out;
}

std::unique_ptr<PlannerTour> makePlannerTour(const std::string& method, const sim::SimWorld& world,
                                             const sim::SpotParams& spot, uint64_t seed) {
  return std::make_unique<PlannerTour>(plannerConfig(method, world, seed), robotModel(spot));
}

}  // namespace pose::methods
