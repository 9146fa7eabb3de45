#include "server/planning_session.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <regex>

#include <nlohmann/json.hpp>

#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"
#include "pose/map/map_export.hpp"
#include "pose/map/map_snapshot.hpp"
#include "pose/planning/posture.hpp"
#include "pose/semantic/object_export.hpp"
#include "pose/semantic/object_snapshot.hpp"
#include "pose/sim/spot.hpp"
#include "wire/wire.hpp"

namespace pose::service {
namespace {

int64_t unixMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

v1::Viewpoint toWire(const planning::Viewpoint& v) {
  v1::Viewpoint out;
  out.set_kind(v.kind == planning::Viewpoint::Kind::kSemantic ? v1::Viewpoint::SEMANTIC : v1::Viewpoint::EXPLORATION);
  out.set_x(v.position_W.x());
  out.set_y(v.position_W.y());
  out.set_yaw(v.yaw_rad);
  out.set_object_id(v.object_id);
  out.set_sector(v.sector);
  out.set_value(v.value);
  return out;
}

}  // namespace

SessionSettings settingsFromRequest(const v1::OpenSessionRequest& r) {
  SessionSettings s;
  static const std::regex kName("[A-Za-z0-9_.-]{1,64}");
  if (!std::regex_match(r.robot_name(), kName)) {
    throw InvalidArgument("robot_name '" + r.robot_name() + "' must be 1-64 characters of A-Z a-z 0-9 _ . -");
  }
  s.robot_name = r.robot_name();
  s.profile = r.profile().empty() ? "sim" : r.profile();
  s.method = r.method().empty() ? "pose" : r.method();
  s.vlm_provider = r.vlm_provider();
  s.seed = r.seed();
  if (!r.has_exploration_bounds()) throw InvalidArgument("exploration_bounds is not set");
  s.brief.bounds_W = wire::boxFromWire(r.exploration_bounds(), "exploration_bounds");
  if ((s.brief.bounds_W.sizes().array() <= 0.0).any()) throw InvalidArgument("exploration_bounds is empty");
  s.brief.profile = s.profile;
  if (r.class_names_size() > 0) {
    s.brief.class_names.assign(r.class_names().begin(), r.class_names().end());
  } else {
    s.brief.class_names = {"background"};
    s.brief.class_names.insert(s.brief.class_names.end(), r.target_classes().begin(), r.target_classes().end());
  }
  if (s.brief.class_names.size() > 65535) throw InvalidArgument("class_names: more than 65535 classes");
  for (const std::string& t : r.target_classes()) {
    const auto it = std::find(s.brief.class_names.begin(), s.brief.class_names.end(), t);
    if (it == s.brief.class_names.end()) throw InvalidArgument("target class '" + t + "' is not in class_names");
    const auto id = static_cast<uint16_t>(it - s.brief.class_names.begin());
    if (std::find(s.brief.target_classes.begin(), s.brief.target_classes.end(), id) == s.brief.target_classes.end()) {
      s.brief.target_classes.push_back(id);
    }
  }
  std::sort(s.brief.target_classes.begin(), s.brief.target_classes.end());
  if ((r.panorama_width() == 0) != (r.panorama_height() == 0)) {
    throw InvalidArgument("panorama_width and panorama_height must both be set or both be 0");
  }
  if (r.panorama_width() > 16384 || r.panorama_height() > 16384) {
    throw InvalidArgument("panorama size " + std::to_string(r.panorama_width()) + " x " +
                          std::to_string(r.panorama_height()) + " exceeds 16384");
  }
  if (r.panorama_width() > 0) {
    s.panorama_width = static_cast<int>(r.panorama_width());
    s.panorama_height = static_cast<int>(r.panorama_height());
  }
  s.occupancy_only = r.occupancy_only();
  return s;
}

PlanningSession::PlanningSession(std::string id, SessionSettings settings)
    : id_(std::move(id)),
      settings_(std::move(settings)),
      opened_unix_ms_(unixMs()),
      mapper_([&] {
        // The mapping parameters of the simulator's missions (pose sim), by profile.
        mapping::FrameMapperOptions o;
        const bool real = settings_.profile == "real";
        o.ray_range_m = real ? 3.5 : 8.0;  // ρ_max (DESIGN.md §4)
        o.panorama_width = settings_.panorama_width;
        o.panorama_height = settings_.panorama_height;
        o.semantic_mapping = !settings_.occupancy_only;
        o.fusion.detection_range_m = real ? 3.5 : 6.0;  // d_max
        o.fusion.num_classes = static_cast<int>(settings_.brief.class_names.size());
        return o;
      }()) {
  const sim::SpotParams spot = sim::SpotParams::forProfile(settings_.profile);
  methods::RunSettings run;
  run.provider = vlm::ProviderConfig::fromEnvironment(vlm::ProviderConfig{});
  if (!settings_.vlm_provider.empty()) run.provider.kind = settings_.vlm_provider;
  run.out_dir = settings_.vlm_log_dir;
  planner_ = methods::makePlannerTour(settings_.method, settings_.brief, spot, settings_.seed, run,
                                      /*use_environment=*/false);
  const planning::PlannerConfig config = methods::plannerConfig(settings_.method, settings_.brief, settings_.seed);
  robot_ = methods::robotModel(spot);
  posture_options_ = config.posture;
  posture_mode_ = config.posture_mode;
  yaw_step_rad_ = config.yaw_step_rad;
  if (!settings_.recording_path.empty()) {
    std::filesystem::create_directories(std::filesystem::path(settings_.recording_path).parent_path());
    recorder_ = std::make_unique<record::MissionRecorder>(settings_.recording_path, spot, settings_.brief.class_names);
  }
}

PlanningSession::~PlanningSession() {
  try {
    finishRecording();
  } catch (const std::exception&) {  // NOTE: a destructor must not throw; CloseSession reports it
  }
}

void PlanningSession::recordFrameLocked(const DecodedFrame& d) {
  if (d.T_W_B) recorder_->addBodyPose(d.t_s, *d.T_W_B);
  if (d.has_cloud) recorder_->addScan(d.t_s, d.T_W_L, d.scan.points_W);
  if (d.has_image) recorder_->addPanorama(d.t_s, d.rgb, d.T_W_C);
  if (d.has_masks && mapper_.objects() != nullptr) recorder_->addObjects(d.t_s, *mapper_.objects());
}

void PlanningSession::finishRecording() {
  std::lock_guard lock(mu_);
  if (!recorder_) return;
  recorder_->addEvents(planner_->events());
  recorder_->close();
  recorder_.reset();
}

v1::Session PlanningSession::describe() const {
  std::lock_guard lock(mu_);
  v1::Session s;
  s.set_session_id(id_);
  s.set_robot_name(settings_.robot_name);
  s.set_profile(settings_.profile);
  s.set_method(settings_.method);
  s.mutable_opened()->set_seconds(opened_unix_ms_ / 1000);
  s.mutable_opened()->set_nanos(static_cast<int32_t>(opened_unix_ms_ % 1000) * 1000000);
  s.set_frames(frames_);
  s.set_resumed(resumed_);
  s.set_recording_path(settings_.recording_path);
  return s;
}

DecodedFrame PlanningSession::decode(const v1::SensorFrame& f) const {
  DecodedFrame d;
  if (!std::isfinite(f.mission_time_s()) || f.mission_time_s() < 0) {
    throw InvalidArgument("mission_time_s must be finite and >= 0");
  }
  d.t_s = f.mission_time_s();
  if (f.has_body_pose()) d.T_W_B = wire::fromWire(f.body_pose(), "body_pose");  // not needed to map; recorded
  if (f.has_cloud()) {
    d.has_cloud = true;
    d.scan.points_W = wire::decodePoints(f.cloud(), "cloud");
    if (!f.cloud().has_sensor_pose()) throw InvalidArgument("cloud.sensor_pose is not set (the rays' origin)");
    d.T_W_L = wire::fromWire(f.cloud().sensor_pose(), "cloud.sensor_pose");
    d.scan.origin_W = d.T_W_L.translation();
  }
  if (f.images_size() > 0) {
    const v1::Image& im = f.images(0);
    if (!im.camera_model().empty() && im.camera_model() != "equirectangular") {
      throw InvalidArgument("images[0].camera_model '" + im.camera_model() +
                            "' is not supported by this server (equirectangular)");
    }
    if (static_cast<int>(im.width()) != settings_.panorama_width ||
        static_cast<int>(im.height()) != settings_.panorama_height) {  // before decoding anything
      throw InvalidArgument("images[0] is declared " + std::to_string(im.width()) + " x " +
                            std::to_string(im.height()) + "; this session's panoramas are " +
                            std::to_string(settings_.panorama_width) + " x " +
                            std::to_string(settings_.panorama_height));
    }
    d.rgb = wire::decodeImage(im, CV_8UC3, "images[0]");
    d.T_W_C = wire::cameraPose(im, "images[0]");
    d.has_image = true;
  }
  for (int i = 0; i < f.masks_size(); ++i) {
    const v1::InstanceMask& m = f.masks(i);
    if (m.image_index() != 0) continue;  // only the first image is mapped
    if (!d.has_image) throw InvalidArgument("masks[" + std::to_string(i) + "] segments an image the frame lacks");
    d.instance = wire::decodeMasks(m, settings_.brief.class_names, &d.masks, "masks[" + std::to_string(i) + "]");
    if (d.instance.cols != d.rgb.cols || d.instance.rows != d.rgb.rows) {
      throw InvalidArgument("masks[" + std::to_string(i) + "].ids is not the size of images[0]");
    }
    d.has_masks = true;
  }
  if (!d.has_cloud && !d.has_image) throw InvalidArgument("the frame has neither a cloud nor an image");
  return d;
}

size_t PlanningSession::mapFrame(const DecodedFrame& d) {
  std::vector<std::function<void(bool)>> ready;
  {
    std::lock_guard lock(mu_);
    // The mission loop's order: insert the scan, then fuse the panorama taken with it.
    if (d.has_cloud) mapper_.insertScan(d.scan.origin_W, d.scan.points_W);
    if (d.has_image) {
      last_frame_.rgb = d.rgb;
      last_frame_.instance = d.instance;
      last_frame_.T_W_C = d.T_W_C;
      have_frame_ = true;
      if (d.has_masks && mapper_.semantic()) mapper_.fuseFrame(d.scan, d.rgb, d.instance, d.T_W_C, d.masks, d.t_s);
    }
    if (recorder_) recordFrameLocked(d);
    ++frames_;
    notifyLocked(&ready);
  }
  for (auto& f : ready) f(true);
  return d.scan.points_W.size();
}

void PlanningSession::notifyLocked(std::vector<std::function<void(bool)>>* ready) {
  for (auto it = waiters_.begin(); it != waiters_.end();) {
    if (it->second.frames <= frames_) {
      ready->push_back(std::move(it->second.ready));
      it = waiters_.erase(it);
    } else {
      ++it;
    }
  }
}

uint64_t PlanningSession::framesMapped() const {
  std::lock_guard lock(mu_);
  return frames_;
}

uint64_t PlanningSession::whenMapped(uint64_t frames, Clock::time_point expires, std::function<void(bool)> ready) {
  uint64_t ticket = 0;
  {
    std::lock_guard lock(mu_);
    ticket = next_ticket_++;
    if (frames_ < frames) {
      waiters_.emplace(ticket, Waiter{frames, expires, std::move(ready)});
      return ticket;
    }
  }
  ready(true);
  return ticket;
}

void PlanningSession::expireWaits(Clock::time_point now) {
  std::vector<std::function<void(bool)>> expired;
  {
    std::lock_guard lock(mu_);
    for (auto it = waiters_.begin(); it != waiters_.end();) {
      if (it->second.expires <= now) {
        expired.push_back(std::move(it->second.ready));
        it = waiters_.erase(it);
      } else {
        ++it;
      }
    }
  }
  for (auto& f : expired) f(false);
}

bool PlanningSession::cancelWait(uint64_t ticket) {
  std::lock_guard lock(mu_);
  return waiters_.erase(ticket) > 0;
}

v1::RobotCommand PlanningSession::nextCommand(const v1::NextCommandRequest& r) {
  if (!std::isfinite(r.mission_time_s()) || r.mission_time_s() < 0) {
    throw InvalidArgument("mission_time_s must be finite and >= 0");
  }
  if (!r.has_state()) throw InvalidArgument("state is not set");
  const sim::SpotState state = wire::fromWire(r.state(), "state");
  std::vector<std::function<void(uint64_t)>> notify;
  v1::RobotCommand out;
  {
    std::lock_guard lock(mu_);
    sim::MissionView view{r.mission_time_s(), state, &mapper_.map(), mapper_.objects(),
                          have_frame_ ? &last_frame_ : nullptr, mapper_.takeTouchedBlocks(), r.blocked(), 0.0, 0.0};
    const std::optional<sim::TourStep> step = planner_->next(view);
    if (step) {
      out = wire::toWire(*step);
    } else {
      out.set_kind(v1::RobotCommand::DONE);
      end_reason_ = planner_->endReason();
      out.set_end_reason(end_reason_);
    }
    const uint64_t version = planner_->cycleTimesMs().size();
    if (version != tour_version_) {
      tour_version_ = version;
      tour_planned_unix_ms_ = unixMs();
      for (const auto& [h, f] : watchers_) notify.push_back(f);
    }
    out.set_tour_version(tour_version_);
  }
  for (auto& f : notify) f(out.tour_version());
  return out;
}

v1::Tour PlanningSession::tour() const {
  std::lock_guard lock(mu_);
  v1::Tour t;
  t.set_session_id(id_);
  t.set_version(tour_version_);
  t.mutable_planned()->set_seconds(tour_planned_unix_ms_ / 1000);
  t.mutable_planned()->set_nanos(static_cast<int32_t>(tour_planned_unix_ms_ % 1000) * 1000000);
  const planning::Plan& plan = planner_->executor().lastPlan();
  for (const planning::Viewpoint& v : plan.tour) *t.add_viewpoints() = toWire(v);
  t.set_cost_s(plan.stats.tour_cost);
  t.set_exploration_complete(!end_reason_.empty());
  return t;
}

v1::PlannerReport PlanningSession::report() const {
  std::lock_guard lock(mu_);
  v1::PlannerReport r;
  r.set_method(settings_.method);
  r.set_end_reason(end_reason_);
  for (const auto& [t, text] : planner_->events()) {
    v1::PlannerEvent* e = r.add_events();
    e->set_t_s(t);
    e->set_text(text);
  }
  for (double ms : planner_->cycleTimesMs()) r.add_cycle_ms(ms);
  if (const std::optional<sim::VlmReport> v = planner_->vlm()) {
    r.set_uses_vlm(true);
    v1::VlmUse* u = r.mutable_vlm();
    u->set_provider(v->provider);
    u->set_provider_is_model(v->provider_is_model);
    u->set_sessions(v->sessions);
    u->set_consults(v->consults);
    u->set_heartbeats(v->heartbeats);
    u->set_arrivals(v->arrivals);
    u->set_failures(v->failures);
    u->set_tokens_estimated(v->tokens_estimated);
    for (const auto& [t, k] : v->tokens_k_at) {
      v1::TokenPoint* p = u->add_tokens();
      p->set_t_s(t);
      p->set_k_tokens(k);
    }
  }
  r.set_frames_mapped(frames_);
  return r;
}

v1::PostureCommand PlanningSession::arrival(const v1::ArrivalReport& a) const {
  if (!a.has_body_pose()) throw InvalidArgument("body_pose is not set");
  const Isometry3d T = wire::fromWire(a.body_pose(), "body_pose");
  std::lock_guard lock(mu_);
  const semantic::ObjectMap* objects = mapper_.objects();
  const semantic::ObjectModel* obj = objects != nullptr ? objects->find(a.object_id()) : nullptr;
  if (obj == nullptr) throw NotFound("object " + std::to_string(a.object_id()) + " is not in this session's object map");
  const Vector3d p = T.translation();
  const Vector3d c = obj->centroid();
  const double yaw_vp = std::atan2(c.y() - p.y(), c.x() - p.x());
  const Vector3d fwd = T.linear().col(0);
  const double yaw_arrival = std::atan2(fwd.y(), fwd.x());
  planning::PostureQuery q;
  q.sensor_W = Vector3d(p.x(), p.y(), robot_.lidar_height_m);
  q.yaw_rad = yaw_vp;
  q.object_box_W = obj->box();
  const std::vector<planning::PostureGains> g =
      planning::evaluatePostureGrid(mapper_.map(), std::span(&q, 1), posture_options_);
  v1::PostureCommand out;
  out.set_hold_s(robot_.posture_hold_s);
  out.set_yaw(yaw_vp);
  char reason[160];
  if (posture_mode_ == planning::PostureMode::kLevel || !g[0].adopt) {
    std::snprintf(reason, sizeof(reason), "%s: G* %zu, G0 %zu, level capture facing the object",
                  posture_mode_ == planning::PostureMode::kLevel ? "level method" : "eq. (4) keeps level",
                  g[0].best >= 0 ? g[0].gains[static_cast<size_t>(g[0].best)] : size_t{0}, g[0].level_gain);
    out.set_reason(reason);
    return out;
  }
  out.set_tilt(true);
  out.set_pitch(g[0].pitch_rad);
  out.set_roll(g[0].roll_rad);
  const size_t best = g[0].gains[static_cast<size_t>(g[0].best)];
  if (posture_mode_ == planning::PostureMode::kAimAligned) {
    const planning::AimAlignedPosture aa = planning::aimAlignedPosture(
        yaw_vp, g[0].pitch_rad, g[0].roll_rad, yaw_arrival, yaw_step_rad_, robot_.pitch_max_rad, robot_.roll_max_rad);
    out.set_yaw(aa.yaw_rad);
    out.set_pitch(aa.pitch_rad);
    out.set_roll(aa.roll_rad);
    std::snprintf(reason, sizeof(reason), "G* %zu > G0 %zu, aim-aligned%s, turn %.0f deg", best, g[0].level_gain,
                  aa.fallback ? " (fallback: face the object)" : "", aa.delta_yaw_rad / kDegToRad);
  } else {
    std::snprintf(reason, sizeof(reason), "G* %zu > G0 %zu, face the object, then tilt", best, g[0].level_gain);
  }
  out.set_reason(reason);
  return out;
}

v1::MapExport PlanningSession::exportMap(const v1::ExportMapRequest& r) const {
  std::lock_guard lock(mu_);
  v1::MapExport out;
  const map::StateCounts counts = mapper_.map().countAll();
  out.set_occupied_voxels(counts.occupied);
  out.set_free_voxels(counts.free);
  if (r.include_snapshot()) out.set_snapshot(map::encodeSnapshot(mapper_.map()));
  if (r.include_ply()) out.set_occupied_ply(map::voxelsPly(mapper_.map(), map::VoxelState::kOccupied));
  if (r.include_objects() && mapper_.objects() != nullptr) {
    out.set_objects_json(semantic::objectsJson(*mapper_.objects(), settings_.brief.class_names));
  }
  return out;
}

void PlanningSession::withMap(const std::function<void(const map::OccupancyMap&)>& f) const {
  std::lock_guard lock(mu_);
  f(mapper_.map());
}

planning::PostureGridOptions PlanningSession::postureOptions() const { return posture_options_; }

uint64_t PlanningSession::watch(std::function<void(uint64_t)> on_new_tour) {
  std::lock_guard lock(mu_);
  const uint64_t h = next_ticket_++;
  watchers_.emplace(h, std::move(on_new_tour));
  return h;
}

void PlanningSession::unwatch(uint64_t handle) {
  std::lock_guard lock(mu_);
  watchers_.erase(handle);
}

void PlanningSession::saveSnapshot(const std::filesystem::path& dir) const {
  std::lock_guard lock(mu_);
  std::filesystem::create_directories(dir);
  map::saveSnapshot(mapper_.map(), dir / "map.posemap");
  if (mapper_.objects() != nullptr) {  // written whole, then renamed, like the map
    const std::filesystem::path tmp = dir / "objects.poseobj.tmp";
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      const std::string bytes = semantic::encodeObjects(*mapper_.objects());
      out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      if (!out) throw IoError("cannot write '" + tmp.string() + "'");
    }
    std::filesystem::rename(tmp, dir / "objects.poseobj");
  }
  nlohmann::json j;
  j["robot_name"] = settings_.robot_name;
  j["profile"] = settings_.profile;
  j["method"] = settings_.method;
  j["seed"] = settings_.seed;
  j["frames"] = frames_;
  j["saved_unix_ms"] = unixMs();
  const std::filesystem::path tmp = dir / "session.json.tmp";
  {
    std::ofstream out(tmp);
    out << j.dump(2) << "\n";
    if (!out) throw IoError("cannot write '" + tmp.string() + "'");
  }
  std::filesystem::rename(tmp, dir / "session.json");
}

bool PlanningSession::loadSnapshot(const std::filesystem::path& dir) {
  if (!std::filesystem::exists(dir / "map.posemap")) return false;
  map::OccupancyMap m = map::loadSnapshot(dir / "map.posemap");
  std::optional<semantic::ObjectMap> objects;
  if (std::ifstream in(dir / "objects.poseobj", std::ios::binary); in && mapper_.semantic()) {
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    objects.emplace(semantic::decodeObjects(bytes, (dir / "objects.poseobj").string()));
  }
  uint64_t frames = 0;
  if (std::ifstream in(dir / "session.json"); in) {
    try {
      frames = nlohmann::json::parse(in).value("frames", uint64_t{0});
    } catch (const nlohmann::json::exception& e) {
      throw FormatError("'" + (dir / "session.json").string() + "' is not valid JSON: " + e.what());
    }
  }
  std::lock_guard lock(mu_);
  if (std::abs(m.resolution() - mapper_.map().resolution()) > 1e-12) {
    throw FormatError("snapshot in '" + dir.string() + "' has resolution " + std::to_string(m.resolution()));
  }
  mapper_.replaceMap(std::move(m));
  if (objects) mapper_.replaceObjects(std::move(*objects));
  frames_ = frames;
  resumed_ = true;
  return true;
}

}  // namespace pose::service
