#include "pose/methods/planner_tour.hpp"

#include <algorithm>

#include "pose/sensors/omni_camera.hpp"

#include "pose/core/error.hpp"

namespace pose::methods {

MissionBrief MissionBrief::fromWorld(const sim::SimWorld& world) {
  return fromWorld(world, builtinProfile(world.spec.profile));
}

MissionBrief MissionBrief::fromWorld(const sim::SimWorld& world, const Profile& profile) {
  MissionBrief b;
  b.bounds_W = world.spec.bounds();
  b.class_names = world.class_names;
  b.profile = profile;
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
  const MethodSpec& spec = methodSpec(method);  // throws for an unknown name
  for (const uint16_t id : brief.target_classes) {
    if (id >= brief.class_names.size()) {
      throw InvalidArgument("target class id " + std::to_string(id) + " is not among the " +
                            std::to_string(brief.class_names.size()) + " class names");
    }
  }
  planning::PlannerConfig c = brief.profile.planner;
  c.method = spec.name;
  c.seed = seed;
  c.bounds_W = brief.bounds_W;
  c.target_classes = brief.target_classes;
  std::sort(c.target_classes.begin(), c.target_classes.end());
  // The posture stage (POSE Sec. IV-B (c), IV-D); pruning is added by makePlannerTour.
  c.posture_mode = spec.posture_mode;
  if (!spec.inflate_box) c.posture.box_inflation_m = 0.0;
  return c;
}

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
  v.geometry.detection_range_m = brief.profile.detection_range_m;  // d_max
  v.geometry.pitches_rad = c.posture.pitches_rad;
  v.geometry.rolls_rad = c.posture.rolls_rad;
  v.geometry.standoffs_m = c.semantic.standoffs_m;
  v.geometry.panorama_width = c.semantic.panorama_width_px;
  v.geometry.panorama_height = brief.profile.mapping.panorama_height;
  v.session = brief.profile.vlm_session;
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
  r.pitch_rate_radps = spot.pitch_rate_radps;
  r.roll_rate_radps = spot.roll_rate_radps;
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

std::optional<robot::VlmReport> PlannerTour::vlm() const {
  if (!sessions_ && !arrival_) return std::nullopt;
  robot::VlmReport r;
  r.provider = provider_->name();
  r.provider_is_model = provider_->isModel();
  const vlm::VlmSummary s = sessions_ ? sessions_->summary() : arrival_->summary();
  r.sessions = s.sessions;
  r.consults = s.consults;
  r.heartbeats = s.heartbeats;
  r.skipped_consults = s.skipped_consults;
  r.arrivals = s.arrivals;
  r.failures = s.failures;
  r.tokens_estimated = s.usage.estimated;
  r.tokens_k_at = sessions_ ? sessions_->tokenTimeline() : arrival_->tokenTimeline();
  return r;
}

std::optional<robot::Command> PlannerTour::next(const robot::MissionView& view) {
  planning::ExecutorInput in;
  in.t_s = view.t_s;
  in.position_W = planning::Vector2d(view.state.x_m, view.state.y_m);
  in.yaw_rad = view.state.yaw_rad;
  in.map = view.map;
  in.objects = view.objects;
  in.panorama = view.last_frame != nullptr ? &view.last_frame->rgb : nullptr;
  in.touched_blocks = view.touched_blocks;
  in.blocked = view.blocked;
  return executor_.next(in);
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
  const MethodSpec& spec = methodSpec(method);
  if (!spec.pruning && !spec.arrival_vlm) return std::make_unique<PlannerTour>(config, robot);
  const vlm::ProviderConfig pc = use_environment ? vlm::ProviderConfig::fromEnvironment(run.provider) : run.provider;
  vlm::VlmConfig v = vlmConfig(config, brief, robot);
  v.log_dir = run.out_dir;
  v.session.clock = run.clock;
  v.consult_model = pc.consult_model;
  v.heartbeat_model = pc.heartbeat_model;
  v.max_completion_tokens = pc.max_completion_tokens;
  return std::make_unique<PlannerTour>(config, robot, planning::ExecutorOptions{}, v, vlm::makeProvider(pc),
                                       spec.pruning, spec.arrival_vlm);
}

}  // namespace pose::methods
