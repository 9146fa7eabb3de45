#include "server/planning_session.hpp"

#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>

#include <nlohmann/json.hpp>

#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"
#include "pose/map/map_export.hpp"
#include "pose/map/map_snapshot.hpp"
#include "pose/planning/arrival_posture.hpp"
#include "pose/semantic/object_export.hpp"
#include "pose/semantic/object_snapshot.hpp"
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

PlanningSession::PlanningSession(std::string id, SessionSettings settings)
    : id_(std::move(id)),
      settings_(std::move(settings)),
      frame_format_{settings_.panorama_width,          settings_.panorama_height,
                    settings_.brief.class_names,       settings_.limits.max_frame_points,
                    settings_.limits.max_image_pixels, settings_.limits.max_coordinate_m},
      opened_unix_ms_(unixMs()),
      mapper_(settings_.mapperOptions()) {
  methods::RunSettings run;
  run.provider = vlm::ProviderConfig::fromEnvironment(vlm::ProviderConfig{});
  if (!settings_.vlm_provider.empty()) run.provider.kind = settings_.vlm_provider;
  run.out_dir = settings_.vlm_log_dir;
  planner_ = methods::makePlannerTour(settings_.method, settings_.brief, settings_.brief.profile.spot, settings_.seed,
                                      run, /*use_environment=*/false);
  if (!settings_.recording_path.empty()) {
    std::filesystem::create_directories(std::filesystem::path(settings_.recording_path).parent_path());
    recorder_ = std::make_unique<record::MissionRecorder>(settings_.recording_path, settings_.brief.profile.spot,
                                                          settings_.brief.class_names);
  }
}

PlanningSession::~PlanningSession() {
  try {
    finishRecording();
  } catch (const std::exception&) {  // NOTE: a destructor must not throw; CloseSession reports it
  }
}

void PlanningSession::recordFrameLocked(const wire::DecodedFrame& d) {
  if (d.T_W_B) recorder_->addBodyPose(d.t_s, *d.T_W_B);
  if (d.has_cloud) recorder_->addScan(d.t_s, d.T_W_L, d.points_W);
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
  s.set_profile(settings_.profile());
  s.set_method(settings_.method);
  s.mutable_opened()->set_seconds(opened_unix_ms_ / 1000);
  s.mutable_opened()->set_nanos(static_cast<int32_t>(opened_unix_ms_ % 1000) * 1000000);
  s.set_frames(frames_);
  s.set_resumed(resumed_);
  s.set_recording_path(settings_.recording_path);
  return s;
}

std::vector<FrameWaiters::Ready> PlanningSession::mapFrameLocked(const wire::DecodedFrame& d) {
  // The mission loop's order: insert the scan, then fuse the panorama taken with it.
  if (d.has_cloud) mapper_.insertScan(d.origin_W, d.points_W);
  if (d.has_image) {
    last_frame_.rgb = d.rgb;
    last_frame_.instance = d.instance;
    last_frame_.T_W_C = d.T_W_C;
    have_frame_ = true;
    if (d.has_masks && mapper_.semantic()) mapper_.fuseFrame(d.points_W, d.rgb, d.instance, d.T_W_C, d.masks, d.t_s);
  }
  ++frames_;
  return waiters_.reached(frames_);
}

size_t PlanningSession::mapFrame(const wire::DecodedFrame& d, std::string_view frame_bytes) {
  std::vector<FrameWaiters::Ready> ready;
  {
    std::lock_guard lock(mu_);
    ready = mapFrameLocked(d);
    if (recorder_) recordFrameLocked(d);  // live frames only: a resume's replay is not recorded again
    if (log_) {
      // Logged once mapped: the log holds exactly the frames the map has taken in. A log
      // that cannot be written is dropped (the session goes on; the periodic snapshots
      // still save it) rather than refusing frames the map already has.
      try {
        log_->append(frames_, frame_bytes);
        if (log_sync_ == WalSync::kAlways) log_->sync();
      } catch (const std::exception&) {
        log_.reset();
        throw;
      }
    }
  }
  for (auto& f : ready) f(true);
  return d.points_W.size();
}

void PlanningSession::attachLog(std::unique_ptr<FrameLogWriter> log, WalSync sync) {
  std::lock_guard lock(mu_);
  log_ = std::move(log);
  log_sync_ = sync;
}

void PlanningSession::syncLog() {
  std::lock_guard lock(mu_);
  if (log_) log_->sync();
}

uint64_t PlanningSession::logBytes() const {
  std::lock_guard lock(mu_);
  return log_ ? log_->bytes() : 0;
}

uint64_t PlanningSession::framesMapped() const {
  std::lock_guard lock(mu_);
  return frames_;
}

bool PlanningSession::resumed() const {
  std::lock_guard lock(mu_);
  return resumed_;
}

uint64_t PlanningSession::whenMapped(uint64_t frames, Clock::time_point expires, FrameWaiters::Ready ready) {
  uint64_t ticket = 0;
  {
    std::lock_guard lock(mu_);
    if (frames_ < frames) return waiters_.add(frames, expires, std::move(ready));
    ticket = waiters_.nextTicket();
  }
  ready(true);
  return ticket;
}

void PlanningSession::expireWaits(Clock::time_point now) {
  std::vector<FrameWaiters::Ready> expired;
  {
    std::lock_guard lock(mu_);
    expired = waiters_.expired(now);
  }
  for (auto& f : expired) f(false);
}

bool PlanningSession::cancelWait(uint64_t ticket) {
  std::lock_guard lock(mu_);
  return waiters_.cancel(ticket);
}

v1::RobotCommand PlanningSession::nextCommand(const NextCommandQuery& r) {
  std::vector<std::function<void(uint64_t)>> notify;
  v1::RobotCommand out;
  {
    std::lock_guard lock(mu_);
    const robot::MissionView view{r.mission_time_s,
                                  r.state,
                                  &mapper_.map(),
                                  mapper_.objects(),
                                  have_frame_ ? &last_frame_ : nullptr,
                                  mapper_.takeTouchedBlocks(),
                                  r.blocked};
    const std::optional<robot::Command> step = planner_->next(view);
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
  if (const std::optional<robot::VlmReport> v = planner_->vlm()) {
    r.set_uses_vlm(true);
    v1::VlmUse* u = r.mutable_vlm();
    u->set_provider(v->provider);
    u->set_provider_is_model(v->provider_is_model);
    u->set_sessions(v->sessions);
    u->set_consults(v->consults);
    u->set_heartbeats(v->heartbeats);
    u->set_skipped_consults(v->skipped_consults);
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

v1::PostureCommand PlanningSession::arrival(const ArrivalQuery& a) const {
  const Isometry3d& T = a.T_W_B;
  std::lock_guard lock(mu_);
  const semantic::ObjectMap* objects = mapper_.objects();
  const semantic::ObjectModel* obj = objects != nullptr ? objects->find(a.object_id) : nullptr;
  if (obj == nullptr) throw NotFound("object " + std::to_string(a.object_id) + " is not in this session's object map");
  const planning::Vector2d position_W = T.translation().head<2>();
  const Vector3d forward_W = T.linear().col(0);
  const double arrival_yaw = std::atan2(forward_W.y(), forward_W.x());
  // The viewpoint's base yaw from the current tour; a robot on an older tour gets the yaw a
  // viewpoint at its position would have (facing the object's centroid).
  std::optional<double> viewpoint_yaw;
  for (const planning::Viewpoint& v : planner_->executor().lastPlan().tour) {
    if (v.kind == planning::Viewpoint::Kind::kSemantic && v.object_id == a.object_id && v.sector == a.sector) {
      viewpoint_yaw = v.yaw_rad;
    }
  }
  const Vector3d c = obj->centroid();
  const double yaw_vp = viewpoint_yaw ? *viewpoint_yaw : std::atan2(c.y() - position_W.y(), c.x() - position_W.x());
  const planning::ExplorationPlanner& planner = planner_->executor().planner();
  const planning::ArrivalPosture p =
      planning::chooseArrivalPosture(mapper_.map(), obj, position_W, arrival_yaw, yaw_vp, planner.config(), planner.robot());
  v1::PostureCommand out;
  out.set_hold_s(planner.robot().posture_hold_s);
  out.set_yaw(p.yaw_rad);
  out.set_tilt(p.tilted);
  out.set_pitch(p.pitch_rad);
  out.set_roll(p.roll_rad);
  const std::string source = viewpoint_yaw ? "" : " (viewpoint not in the current tour: yaw towards the centroid)";
  char reason[200];
  if (!p.evaluated) {
    std::snprintf(reason, sizeof(reason), "level method: level capture%s", source.c_str());
  } else {
    const size_t best = p.gains.best >= 0 ? p.gains.gains[static_cast<size_t>(p.gains.best)] : size_t{0};
    std::snprintf(reason, sizeof(reason), "G* %zu %s G0 %zu, %s%s", best, p.tilted ? ">" : "<=", p.gains.level_gain,
                  p.tilted ? p.how.c_str() : "eq. (4) keeps level", source.c_str());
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

planning::PostureGridOptions PlanningSession::postureOptions() const {
  std::lock_guard lock(mu_);
  return planner_->executor().planner().config().posture;
}

uint64_t PlanningSession::watch(std::function<void(uint64_t)> on_new_tour) {
  std::lock_guard lock(mu_);
  const uint64_t h = waiters_.nextTicket();
  watchers_.emplace(h, std::move(on_new_tour));
  return h;
}

void PlanningSession::unwatch(uint64_t handle) {
  std::lock_guard lock(mu_);
  watchers_.erase(handle);
}

SnapshotBytes PlanningSession::takeSnapshot() {
  std::lock_guard lock(mu_);
  SnapshotBytes out;
  out.frames = frames_;
  out.map = map::encodeSnapshot(mapper_.map());
  if (mapper_.objects() != nullptr) out.objects = semantic::encodeObjects(*mapper_.objects());
  out.info = {{"robot_name", settings_.robot_name}, {"profile", settings_.profile()}, {"method", settings_.method},
              {"seed", settings_.seed}};
  if (log_) {  // the next segment starts after the snapshot's frames
    log_->sync();
    const std::filesystem::path dir = log_->path().parent_path();
    log_.reset();
    log_ = std::make_unique<FrameLogWriter>(dir, frames_ + 1);
  }
  return out;
}

void PlanningSession::saveSnapshot(const std::filesystem::path& dir) { RobotStore(dir).commit(takeSnapshot()); }

bool PlanningSession::loadSnapshot(const std::filesystem::path& dir) { return restore(RobotStore(dir)).found; }

PlanningSession::Restored PlanningSession::restore(const RobotStore& store) {
  Restored out;
  std::optional<RobotStore::Saved> saved = store.load(mapper_.semantic());
  std::lock_guard lock(mu_);
  if (saved) {
    if (std::abs(saved->map.resolution() - mapper_.map().resolution()) > 1e-12) {
      throw FormatError("snapshot in '" + store.dir().string() + "' has resolution " +
                        std::to_string(saved->map.resolution()) + "; this session's is " +
                        std::to_string(mapper_.map().resolution()));
    }
    mapper_.replaceMap(std::move(saved->map));
    if (saved->objects) mapper_.replaceObjects(std::move(*saved->objects));
    frames_ = saved->frames;
    out.found = true;
    out.snapshot_frames = frames_;
  }
  // The logged frames after the snapshot, decoded and mapped as when they arrived. They
  // passed this server's limits then, so the limits of today do not refuse them.
  wire::FrameFormat format = frame_format_;
  format.max_points = UINT64_MAX;
  format.max_image_pixels = UINT64_MAX;
  format.max_coordinate_m = std::numeric_limits<double>::infinity();
  const RobotStore::Replay r = store.replay(frames_, [&](const FrameLogRecord& record) {
    v1::SensorFrame frame;
    if (!frame.ParseFromString(record.payload)) {
      throw FormatError("frame log in '" + store.dir().string() + "': record " + std::to_string(record.seq) +
                        " is not a SensorFrame");
    }
    try {
      (void)mapFrameLocked(wire::decodeFrame(frame, format));
    } catch (const InvalidArgument& e) {
      throw FormatError("frame log in '" + store.dir().string() + "': record " + std::to_string(record.seq) +
                        " cannot be decoded: " + e.what());
    }
  });
  out.replayed = r.applied;
  out.dropped = r.dropped;
  if (out.replayed > 0) out.found = true;
  resumed_ = out.found;
  return out;
}

}  // namespace pose::service
