#include "pose/methods/methods.hpp"

#include <algorithm>

#include "pose/core/error.hpp"

namespace pose::methods {

std::vector<std::string> plannerMethods() {
  return {"sedem", "sedem-5dof", "vlm-at-arrival", "pose", "pose-wo-vp", "pose-wo-ps", "pose-wo-aa"};
}

MissionBrief MissionBrief::fromWorld(const sim::SimWorld& world) {
  MissionBrief b;
  b.bounds_W = world.spec.bounds();
  b.class_names = world.class_names;
  b.profile = world.spec.profile;
  for (const sim::ObjectSpec& o : world.spec.objects) {
    if (!o.target) continue;
    const uint16_t id = world.classId(o.semantic_class);
    if (std::find(b.target_classes.begin(), b.target_classes.end(), id) == b.target_classes.end()) {
      b.target_classes.push_back(id);
    }
  }
  std::sort(b.target_classes.begin(), b.target_classes.end());
  return b;
}

planning::PlannerConfig plannerConfig(const std::string& method, const sim::SimWorld& world, uint64_t seed) {
  return plannerConfig(method, MissionBrief::fromWorld(world), seed);
}

planning::PlannerConfig plannerConfig(const std::string& method, const MissionBrief& brief, uint64_t seed) {
  const std::vector<std::string> known = plannerMethods();
  if (std::find(known.begin(), known.end(), method) == known.end()) {
    std::string list;
    for (const std::string& m : known) list += (list.empty() ? "" : ", ") + m;
    throw InvalidArgument("method '" + method + "' is not available (planner methods: " + list + ", or scripted)");
  }
  planning::PlannerConfig c;
  c.method = method;
  c.seed = seed;
  if (brief.profile != "sim" && brief.profile != "real") {
    throw InvalidArgument("profile '" + brief.profile + "' is not known (sim or real)");
  }
  for (const uint16_t id : brief.target_classes) {
    if (id >= brief.class_names.size()) {
      throw InvalidArgument("target class id " + std::to_string(id) + " is not among the " +
                            std::to_string(brief.class_names.size()) + " class names");
    }
  }
  c.bounds_W = brief.bounds_W;
  c.target_classes = brief.target_classes;
  std::sort(c.target_classes.begin(), c.target_classes.end());
  if (brief.profile == "real") {  // DESIGN.md §4, real-robot column
    c.semantic.standoffs_m = {1.2, 1.8, 2.4};
    c.semantic.ray_range_m = 3.5;
    c.gain.range_m = 3.5;
    c.posture.range_m = 3.5;
  }
  // The posture stage (POSE Sec. IV-B (c), IV-D); pruning is added by makePlannerTour.
  if (method == "sedem-5dof") {
    c.posture_mode = planning::PostureMode::kFacing;  // highest gain, box not inflated, face then tilt
    c.posture.box_inflation_m = 0.0;
  } else if (method == "pose-wo-aa" || method == "vlm-at-arrival") {
    c.posture_mode = planning::PostureMode::kFacing;
  } else if (method == "pose-wo-vp" || method == "pose") {
    c.posture_mode = planning::PostureMode::kAimAligned;
  }
  return c;
}

bool usesPruning(const std::string& m) { return m == "pose" || m == "pose-wo-ps" || m == "pose-wo-aa"; }
bool usesArrivalVlm(const std::string& m) { return m == "vlm-at-arrival"; }

vlm::VlmConfig vlmConfig(const planning::PlannerConfig& c, const MissionBrief& brief, const planning::RobotModel& robot) {
  vlm::VlmConfig v;
  v.class_names = brief.class_names;
  v.posture = c.posture;
  v.view = c.semantic;
  v.view.camera_height_m = robot.camera_height_m;
  v.view.camera_forward_m = robot.camera_forward_m;
  v.geometry.lidar_height_m = robot.lidar_height_m;
  v.geometry.camera_height_m = robot.camera_height_m;
  v.geometry.half_fov_rad = c.posture.half_fov_rad;
  v.geometry.ray_range_m = c.posture.range_m;
  v.geometry.detection_range_m = brief.profile == "real" ? 3.5 : 6.0;  // d_max (DESIGN.md §4)
  v.geometry.pitches_rad = c.posture.pitches_rad;
  v.geometry.rolls_rad = c.posture.rolls_rad;
  v.geometry.standoffs_m = c.semantic.standoffs_m;
  v.geometry.panorama_width = c.semantic.panorama_width_px;
  v.geometry.panorama_height = c.semantic.panorama_width_px / 2;
  v.session.max_keep = brief.profile == "real" ? 5 : 3;
  return v;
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

PlannerTour::PlannerTour(const planning::PlannerConfig& config, const planning::RobotModel& robot,
                         const planning::ExecutorOptions& options, const vlm::VlmConfig& vlm,
                         std::unique_ptr<vlm::Provider> provider, bool pruning, bool arrival)
    : method_(config.method), executor_(config, robot, options), provider_(std::move(provider)) {
  if (pruning) {
    sessions_ = std::make_unique<vlm::SessionManager>(vlm, *provider_);
    executor_.planner().setPruner(sessions_.get());
  }
  if (arrival) {
    arrival_ = std::make_unique<vlm::ArrivalConsultant>(vlm, *provider_);
    executor_.setArrivalAdvisor(arrival_.get());
  }
}

PlannerTour::~PlannerTour() = default;

std::optional<sim::VlmReport> PlannerTour::vlm() const {
  if (!sessions_ && !arrival_) return std::nullopt;
  sim::VlmReport r;
  r.provider = provider_->name();
  r.provider_is_model = provider_->isModel();
  const vlm::VlmSummary s = sessions_ ? sessions_->summary() : arrival_->summary();
  r.sessions = s.sessions;
  r.consults = s.consults;
  r.heartbeats = s.heartbeats;
  r.arrivals = s.arrivals;
  r.failures = s.failures;
  r.tokens_estimated = s.usage.estimated;
  r.tokens_k_at = sessions_ ? sessions_->tokenTimeline() : arrival_->tokenTimeline();
  return r;
}

std::optional<sim::TourStep> PlannerTour::next(const sim::MissionView& view) {
  planning::ExecutorInput in;
  in.t_s = view.t_s;
  in.position_W = planning::Vector2d(view.state.x_m, view.state.y_m);
  in.yaw_rad = view.state.yaw_rad;
  in.map = view.map;
  in.objects = view.objects;
  in.panorama = view.last_frame != nullptr ? &view.last_frame->rgb : nullptr;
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
    case planning::RobotCommand::Kind::kWait:
      step.kind = sim::TourStep::Kind::kWait;
      step.hold_s = cmd->hold_s;
      break;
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
  for (const planning::ExecutorEvent& e : executor_.events()) out.emplace_back(e.t_s, e.text);
  if (sessions_) out.insert(out.end(), sessions_->events().begin(), sessions_->events().end());
  if (arrival_) out.insert(out.end(), arrival_->events().begin(), arrival_->events().end());
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return out;
}

std::unique_ptr<PlannerTour> makePlannerTour(const std::string& method, const sim::SimWorld& world,
                                             const sim::SpotParams& spot, uint64_t seed, const RunSettings& run,
                                             bool use_environment) {
  return makePlannerTour(method, MissionBrief::fromWorld(world), spot, seed, run, use_environment);
}

std::unique_ptr<PlannerTour> makePlannerTour(const std::string& method, const MissionBrief& brief,
                                             const sim::SpotParams& spot, uint64_t seed, const RunSettings& run,
                                             bool use_environment) {
  const planning::PlannerConfig config = plannerConfig(method, brief, seed);
  const planning::RobotModel robot = robotModel(spot);
  if (!usesPruning(method) && !usesArrivalVlm(method)) return std::make_unique<PlannerTour>(config, robot);
  const vlm::ProviderConfig pc = use_environment ? vlm::ProviderConfig::fromEnvironment(run.provider) : run.provider;
  vlm::VlmConfig v = vlmConfig(config, brief, robot);
  v.log_dir = run.out_dir;
  v.session.clock = run.clock;
  v.consult_model = pc.consult_model;
  v.heartbeat_model = pc.heartbeat_model;
  v.max_completion_tokens = pc.max_completion_tokens;
  return std::make_unique<PlannerTour>(config, robot, planning::ExecutorOptions{}, v, vlm::makeProvider(pc),
                                       usesPruning(method), usesArrivalVlm(method));
}

}  // namespace pose::methods
