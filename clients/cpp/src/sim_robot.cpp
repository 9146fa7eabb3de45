#include "pose/client/sim_robot.hpp"

#include <chrono>

#include "wire/wire.hpp"

namespace pose::client {
namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

v1::OpenSessionRequest openRequestFor(const sim::SimWorld& world, const std::string& robot_name,
                                      const std::string& method, uint64_t seed, const sim::MissionOptions& options,
                                      const std::string& vlm_provider) {
  return openRequestFor(world, methods::builtinProfile(world.spec.profile), robot_name, method, seed, options,
                        vlm_provider);
}

v1::OpenSessionRequest openRequestFor(const sim::SimWorld& world, const methods::Profile& profile,
                                      const std::string& robot_name, const std::string& method, uint64_t seed,
                                      const sim::MissionOptions& options, const std::string& vlm_provider) {
  const methods::MissionBrief brief = methods::MissionBrief::fromWorld(world, profile);
  v1::OpenSessionRequest r;
  r.set_robot_name(robot_name);
  r.set_profile(brief.profile.name);
  r.set_method(method);
  *r.mutable_exploration_bounds() = wire::toWire(brief.bounds_W);
  for (const std::string& c : brief.class_names) r.add_class_names(c);
  for (uint16_t id : brief.target_classes) r.add_target_classes(brief.class_names[id]);
  r.set_vlm_provider(vlm_provider);
  r.set_seed(seed);
  r.set_panorama_width(static_cast<uint32_t>(std::max(0, options.panorama_width)));
  r.set_panorama_height(static_cast<uint32_t>(std::max(0, options.panorama_height)));
  r.set_occupancy_only(!options.semantic_mapping);
  return r;
}

v1::SensorFrame encodeFrame(const sim::SensorFrameView& f, const sim::SpotParams& spot,
                            const std::vector<std::string>& class_names) {
  v1::SensorFrame out;
  out.set_mission_time_s(f.t_s);
  const double whole = std::floor(f.t_s);
  out.mutable_stamp()->set_seconds(static_cast<int64_t>(whole));
  out.mutable_stamp()->set_nanos(static_cast<int32_t>((f.t_s - whole) * 1e9));
  *out.mutable_body_pose() = wire::toWire(sim::bodyPose(f.state, spot));
  wire::encodePoints(f.scan.points_W, f.scan.origin_W, out.mutable_cloud());
  if (f.camera != nullptr) {
    v1::Image* im = out.add_images();
    wire::encodePng(f.camera->rgb, im);
    im->set_camera_model("equirectangular");
    wire::setCameraPose(f.camera->T_W_C, im);
    if (f.masks != nullptr) {
      v1::InstanceMask* m = out.add_masks();
      wire::encodeMasks(f.camera->instance, *f.masks, class_names, m);
      m->set_image_index(0);
    }
  }
  return out;
}

RemoteTour::RemoteTour(RobotClient& client, std::string method, sim::SpotParams spot,
                       std::vector<std::string> class_names)
    : client_(client), method_(std::move(method)), spot_(spot), class_names_(std::move(class_names)) {}

sim::FrameFn RemoteTour::frameHook(FrameRecorder* recorder) {
  return [this, recorder](const sim::SensorFrameView& f) {
    const auto t0 = std::chrono::steady_clock::now();
    v1::SensorFrame frame = encodeFrame(f, spot_, class_names_);
    if (recorder != nullptr) recorder->write(frame);
    client_.send(std::move(frame));
    stream_wall_s_ += secondsSince(t0);
  };
}

std::optional<robot::Command> RemoteTour::next(const robot::MissionView& view) {
  const auto t0 = std::chrono::steady_clock::now();
  const v1::RobotCommand cmd = client_.next(view.t_s, wire::toWire(view.state), view.blocked);
  command_wall_s_ += secondsSince(t0);
  if (cmd.kind() == v1::RobotCommand::DONE) {
    end_reason_ = cmd.end_reason();
    return std::nullopt;
  }
  return wire::fromWire(cmd);
}

void RemoteTour::missionEnded() { report_ = client_.report(); }

std::vector<std::pair<double, std::string>> RemoteTour::events() const {
  std::vector<std::pair<double, std::string>> out;
  for (const v1::PlannerEvent& e : report_.events()) out.emplace_back(e.t_s(), e.text());
  return out;
}

std::vector<double> RemoteTour::cycleTimesMs() const {
  return {report_.cycle_ms().begin(), report_.cycle_ms().end()};
}

std::optional<robot::VlmReport> RemoteTour::vlm() const {
  const v1::PlannerReport& r = report_;
  if (!r.uses_vlm()) return std::nullopt;
  robot::VlmReport v;
  v.provider = r.vlm().provider();
  v.provider_is_model = r.vlm().provider_is_model();
  v.sessions = r.vlm().sessions();
  v.consults = r.vlm().consults();
  v.heartbeats = r.vlm().heartbeats();
  v.skipped_consults = r.vlm().skipped_consults();
  v.arrivals = r.vlm().arrivals();
  v.failures = r.vlm().failures();
  v.tokens_estimated = r.vlm().tokens_estimated();
  for (const v1::TokenPoint& p : r.vlm().tokens()) v.tokens_k_at.emplace_back(p.t_s(), p.k_tokens());
  return v;
}

}  // namespace pose::client
