#include "pose/vlm/session_manager.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <nlohmann/json.hpp>

#include "pose/core/error.hpp"

namespace pose::vlm {
namespace {

namespace fs = std::filesystem;

std::string className(const VlmConfig& c, uint16_t id) {
  return id < c.class_names.size() ? c.class_names[id] : "class " + std::to_string(id);
}

/// What every call states about the object: identity, class, size and mapped extent, Θ, Φ.
ConsultFacts objectFacts(const VlmConfig& c, const semantic::ObjectModel& object) {
  ConsultFacts f;
  f.object_id = object.id();
  f.class_name = className(c, object.classId());
  f.voxels = object.voxelCount();
  f.mapped_bottom_z = object.box().min().z();
  f.mapped_top_z = object.box().max().z();
  f.pitches_rad = c.posture.pitches_rad;
  f.rolls_rad = c.posture.rolls_rad;
  return f;
}

/// The largest standoff D (the map crop's and the nearby-object test's reach).
double maxStandoff(const VlmConfig& c) {
  return c.view.standoffs_m.empty() ? 5.0 : *std::max_element(c.view.standoffs_m.begin(), c.view.standoffs_m.end());
}

/// "5 (3.2, 4.1), 11 (5.0, 2.0)", or "none".
std::string candidateList(const std::vector<const planning::SemanticCandidate*>& cs) {
  if (cs.empty()) return "none";
  std::string out;
  for (const planning::SemanticCandidate* c : cs) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%d (%.1f, %.1f)", out.empty() ? "" : ", ", c->id, c->position_W.x(),
                  c->position_W.y());
    out += buf;
  }
  return out;
}

}  // namespace

// ---- CallLog ------------------------------------------------------------------------

CallLog::CallLog(std::string log_dir) : dir_(log_dir.empty() ? std::string() : (fs::path(log_dir) / "vlm").string()) {
  if (dir_.empty()) return;
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw IoError("cannot create the VLM log folder '" + dir_ + "': " + ec.message());
  std::ofstream(fs::path(dir_) / "calls.jsonl", std::ios::trunc);
}

void CallLog::write(const CallRecord& r) {
  ++calls_;
  if (dir_.empty()) return;
  char name[96];
  std::snprintf(name, sizeof name, "%04zu_%s_obj%u", calls_, toString(r.kind), r.object_id);
  const fs::path call = fs::path(dir_) / name;
  fs::create_directories(call);
  std::ofstream(call / "prompt.txt") << "[system]\n" << r.request.system << "\n\n[user]\n" << r.request.text;
  nlohmann::json images = nlohmann::json::array();
  for (const Image& im : r.request.images) {
    std::ofstream(call / (im.name + ".png"), std::ios::binary)
        .write(reinterpret_cast<const char*>(im.png.data()), static_cast<std::streamsize>(im.png.size()));
    images.push_back({{"file", im.name + ".png"}, {"width", im.width}, {"height", im.height}});
  }
  nlohmann::json content;
  try {
    content = r.reply.ok ? nlohmann::json::parse(r.reply.content) : nlohmann::json(nullptr);
  } catch (const nlohmann::json::exception&) {
    content = r.reply.content;  // unparseable replies are kept verbatim
  }
  const nlohmann::json j = {{"call", name},
                            {"kind", toString(r.kind)},
                            {"object", r.object_id},
                            {"model", r.request.model},
                            {"provider", r.reply.provider},
                            {"request_hash", r.request.hash()},
                            {"t_submit_s", r.t_submit_s},
                            {"t_ready_s", r.t_ready_s},
                            {"latency_s", r.reply.latency_s},
                            {"prompt_tokens", r.reply.usage.prompt_tokens},
                            {"completion_tokens", r.reply.usage.completion_tokens},
                            {"tokens_estimated", r.reply.usage.estimated},
                            {"ok", r.reply.ok},
                            {"error", r.reply.error},
                            {"outcome", r.outcome},
                            {"reply", content},
                            {"images", images}};
  std::ofstream(call / "reply.json") << j.dump(2) << '\n';
  std::ofstream(fs::path(dir_) / "calls.jsonl", std::ios::app) << j.dump() << '\n';
}

// ---- SessionManager -----------------------------------------------------------------

SessionManager::SessionManager(const VlmConfig& config, Provider& provider)
    : config_(config),
      provider_(provider),
      runner_(provider, config.session.clock),
      log_(config.log_dir),
      panorama_(config.geometry.panorama_width, config.geometry.panorama_height) {}

void SessionManager::beginCycle(const planning::PruningContext&) {
  // Sessions opened in the last cycle are the new objects of this one (target objects big
  // enough to have candidates; fragments and other classes are not news).
  new_objects_.swap(opened_last_cycle_);
  opened_last_cycle_.clear();
}

ConsultFacts SessionManager::facts(const planning::PruningContext& ctx, const semantic::ObjectModel& object,
                                   const std::vector<planning::SemanticCandidate>& candidates,
                                   std::vector<SectorImage>* images) const {
  ConsultFacts f = objectFacts(config_, object);
  f.visible_top_z = visibleTopZ(object, panorama_);
  f.sensor_height_m = config_.geometry.lidar_height_m;
  f.half_fov_rad = config_.posture.half_fov_rad;
  f.max_keep = config_.session.max_keep;
  // The table: S(v), the band reach per pitch, and each candidate's posture from sampling
  // (eq. 4, set by the planning cycle for the pose-aware methods; level otherwise).
  f.table = planning::candidateTable(ctx.map, object, candidates, ctx.sectors, config_.posture, config_.view,
                                     config_.geometry.lidar_height_m, ctx.robot_field);
  f.speed_mps = ctx.robot.speed_mps;
  f.pitch_rate_radps = ctx.robot.pitch_rate_radps;
  f.roll_rate_radps = ctx.robot.roll_rate_radps;
  f.posture_hold_s = ctx.robot.posture_hold_s;
  const std::vector<SectorImage> tinted = tintedSectorImages(ctx.map, object, panorama_, config_.inputs);
  int mask = 0, tint = 0;
  for (size_t s = 0; s < object.sectors().size(); ++s) {
    const semantic::SectorStats& st = object.sectors()[s];
    SectorFacts sf;
    sf.sector = static_cast<int>(s);
    sf.seen = st.seen;
    sf.observations = st.observations;
    sf.retired = ctx.sectors.retired(object.id(), sf.sector);
    for (const SectorImage& im : tinted) {
      if (im.sector == sf.sector) sf.tint_fraction = im.tintFraction();
    }
    f.sectors.push_back(sf);
  }
  for (const SectorImage& im : tinted) {
    mask += im.mask_pixels;
    tint += im.tinted_pixels;
  }
  f.tint_fraction = mask > 0 ? static_cast<double>(tint) / mask : -1.0;
  if (images != nullptr) *images = chooseSectorImages(tinted, config_.inputs.max_sector_images);
  return f;
}

Request SessionManager::buildRequest(CallKind kind, const planning::PruningContext& ctx,
                                     const semantic::ObjectModel& object,
                                     const std::vector<planning::SemanticCandidate>& candidates) const {
  // The table shows each candidate's posture: evaluated now, through the planner's cache.
  std::vector<planning::SemanticCandidate> cands = candidates;
  if (ctx.attach_postures) ctx.attach_postures(&cands);
  Request req;
  req.kind = kind;
  req.system = systemPrompt(kind);
  req.max_completion_tokens = config_.max_completion_tokens;
  std::vector<SectorImage> sector_images;
  req.facts = facts(ctx, object, cands, kind == CallKind::kConsult ? &sector_images : nullptr);
  const ObjectSession* s = session(object.id());
  static const ObjectHistory kNoHistory;
  const ObjectHistory& history = s ? s->history() : kNoHistory;
  std::vector<int> kept;
  if (s != nullptr && s->verdict()) {
    kept = s->verdict()->keep;
    req.facts.kept_ids = kept;
    req.facts.verdict_done = s->verdict()->done;
  }
  const double max_standoff = maxStandoff(config_);
  req.images.push_back(encodeImage(
      "map_crop", mapCrop(ctx.grid, object, cands, ctx.sectors, kept, ctx.robot_W, max_standoff, config_.inputs)));
  if (kind == CallKind::kConsult) {
    req.model = config_.consult_model;
    req.schema_name = "verdict";
    req.json_schema = verdictSchema(config_.session.max_keep);
    req.text = consultPrompt(req.facts, config_.geometry, history);
    for (const SectorImage& im : sector_images) req.images.push_back(encodeImage("sector_" + std::to_string(im.sector), im.image));
  } else {
    req.model = config_.heartbeat_model;
    req.schema_name = "heartbeat";
    req.json_schema = heartbeatSchema();
    if (s != nullptr && s->verdict() && history.voxels_at_last_consult > 0) {
      req.facts.growth_since_verdict =
          static_cast<double>(object.voxelCount()) / static_cast<double>(history.voxels_at_last_consult) - 1.0;
    }
    req.text = heartbeatPrompt(req.facts, history);
  }
  return req;
}

void SessionManager::onCall(const CallRecord& r) {
  log_.write(r);
  tokens_ += r.reply.usage.total();
  tokens_at_.emplace_back(r.t_ready_s, static_cast<double>(tokens_) / 1000.0);
  char buf[64];
  std::snprintf(buf, sizeof buf, " (%.1f s, %lld tokens)", r.reply.latency_s, static_cast<long long>(r.reply.usage.total()));
  events_.emplace_back(r.t_ready_s, std::string("vlm ") + toString(r.kind) + " object " + std::to_string(r.object_id) +
                                        ": " + r.outcome + buf);
}

std::optional<std::vector<int>> SessionManager::keep(const planning::PruningContext& ctx,
                                                     const semantic::ObjectModel& object,
                                                     const std::vector<planning::SemanticCandidate>& candidates) {
  if (object.voxelCount() < config_.view.min_object_voxels) return std::nullopt;  // no candidates yet
  auto it = sessions_.find(object.id());
  if (it == sessions_.end()) {  // a session opens when the object is first met
    opened_last_cycle_.push_back(object.id());
    it = sessions_
             .emplace(object.id(), std::make_unique<ObjectSession>(object.id(), config_.session, runner_,
                                                                  [this](const CallRecord& r) { onCall(r); }))
             .first;
    events_.emplace_back(ctx.t_s, "vlm session opened for object " + std::to_string(object.id()) + " (" +
                                      className(config_, object.classId()) + ")");
  }
  ObjectSession& s = *it->second;
  SessionObservation obs;
  obs.t_s = ctx.t_s;
  obs.centroid_W = object.centroid();
  obs.voxels = object.voxelCount();
  for (size_t k = 0; k < object.sectors().size(); ++k) obs.retired_sectors += ctx.sectors.retired(object.id(), static_cast<int>(k));
  const double max_standoff = maxStandoff(config_);
  const AlignedBox3d box = object.box();
  for (uint32_t id : new_objects_) {
    if (id == object.id()) continue;
    const semantic::ObjectModel* o = ctx.objects.find(id);
    if (o == nullptr) continue;
    const Vector2d c = o->centroid().head<2>();
    if ((c.array() >= box.min().head<2>().array() - max_standoff).all() &&
        (c.array() <= box.max().head<2>().array() + max_standoff).all()) {
      obs.new_object_nearby = true;  // it shows in this object's map crop
    }
  }
  const size_t before = s.transitions().size();
  s.tick(obs, [&](CallKind kind) { return buildRequest(kind, ctx, object, candidates); });
  for (size_t k = before; k < s.transitions().size(); ++k) {
    events_.emplace_back(ctx.t_s, "vlm object " + std::to_string(object.id()) + " " + s.transitions()[k]);
  }
  std::optional<std::vector<int>> kept = s.keep(ctx.t_s, object.centroid());
  if (kept) logVerdict(ctx.t_s, object.id(), *kept, candidates);
  return kept;
}

void SessionManager::logVerdict(double t_s, uint32_t object_id, const std::vector<int>& kept,
                                const std::vector<planning::SemanticCandidate>& candidates) {
  std::vector<const planning::SemanticCandidate*> keeps, prunes;
  for (const planning::SemanticCandidate& c : candidates) {
    (std::find(kept.begin(), kept.end(), c.id) != kept.end() ? keeps : prunes).push_back(&c);
  }
  std::string text = "vlm object " + std::to_string(object_id) + " verdict: keeps " + candidateList(keeps) +
                     "; prunes " + candidateList(prunes);
  std::string& last = last_verdict_[object_id];
  if (text == last) return;
  last = text;
  events_.emplace_back(t_s, std::move(text));
}

const ObjectSession* SessionManager::session(uint32_t object_id) const {
  const auto it = sessions_.find(object_id);
  return it == sessions_.end() ? nullptr : it->second.get();
}

VlmSummary SessionManager::summary() const {
  VlmSummary v;
  v.provider = provider_.name();
  v.provider_is_model = provider_.isModel();
  v.sessions = sessions_.size();
  for (const auto& [id, s] : sessions_) {
    v.consults += static_cast<size_t>(s->consults());
    v.heartbeats += static_cast<size_t>(s->heartbeats());
    v.failures += static_cast<size_t>(s->failures());
    v.skipped_consults += static_cast<size_t>(s->skippedConsults());
    v.usage.add(s->usage());
  }
  return v;
}

// ---- ArrivalConsultant --------------------------------------------------------------

ArrivalConsultant::ArrivalConsultant(const VlmConfig& config, Provider& provider)
    : config_(config), provider_(provider), log_(config.log_dir) {}

planning::ArrivalAdvice ArrivalConsultant::advise(const planning::ArrivalQuery& q) {
  planning::ArrivalAdvice advice;
  if (q.object == nullptr || q.grid == nullptr) {
    advice.note = "no object model: eq. (4)";
    return advice;
  }
  Request req;
  req.kind = CallKind::kArrival;
  req.model = config_.consult_model;
  req.system = systemPrompt(CallKind::kArrival);
  req.schema_name = "postures";
  req.json_schema = arrivalSchema(config_.session.max_keep);
  req.max_completion_tokens = config_.max_completion_tokens;
  req.facts = objectFacts(config_, *q.object);
  ConsultFacts& f = req.facts;
  f.pitches_rad = q.grid->pitches_rad;  // the grid the gains were evaluated on
  f.rolls_rad = q.grid->rolls_rad;
  f.posture_gains = q.gains.gains;
  f.level_gain = q.gains.level_gain;
  req.text = arrivalPrompt(f, config_.geometry);
  if (q.panorama != nullptr && !q.panorama->empty()) req.images.push_back(encodeImage("panorama", *q.panorama));
  ++arrivals_;
  const Reply reply = provider_.complete(req);  // the robot waits for it
  usage_.add(reply.usage);
  CallRecord rec{f.object_id, CallKind::kArrival, q.t_s, q.t_s + reply.latency_s, req, reply, ""};
  std::string error;
  const std::optional<ArrivalChoice> c =
      reply.ok ? parseArrival(reply.content, f.pitches_rad, f.rolls_rad, config_.session.max_keep, &error) : std::nullopt;
  if (c) {
    advice.ok = true;
    advice.postures_rad = c->postures_rad;
    rec.outcome = "accepted";
  } else {
    ++failures_;
    rec.outcome = "failed: " + (reply.ok ? error : reply.error);
    advice.note = rec.outcome + "; eq. (4) instead";
  }
  advice.wait_s = reply.latency_s;
  log_.write(rec);
  tokens_at_.emplace_back(rec.t_ready_s, static_cast<double>(usage_.total()) / 1000.0);
  events_.emplace_back(rec.t_ready_s, "vlm arrival object " + std::to_string(f.object_id) + ": " + rec.outcome);
  return advice;
}

VlmSummary ArrivalConsultant::summary() const {
  VlmSummary v;
  v.provider = provider_.name();
  v.provider_is_model = provider_.isModel();
  v.arrivals = arrivals_;
  v.failures = failures_;
  v.usage = usage_;
  return v;
}

}  // namespace pose::vlm
