#pragma once
/// The rpc_requests harness's dispatch, shared with the property test
/// (tests/service/request_properties_test.cpp): every pose.v1 request type through the
/// server's own path, without gRPC. `rpc % 13` picks the RPC, `data` is parsed as its request
/// message (bytes that do not parse are what the server answers INVALID_ARGUMENT naming the
/// type), then the request goes through the validation layer and into its kernel or session
/// — the same functions the callback services call (query_kernels, ServerState,
/// PlanningSession, wire::decodeFrame). A session id "s" means the harness's session, which
/// has a wall mapped.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "server/query_kernels.hpp"
#include "server/request_validation.hpp"
#include "server/server_state.hpp"

namespace pose::fuzz {


inline v1::OpenSessionRequest sessionRequest(const std::string& robot) {
  v1::OpenSessionRequest r;
  r.set_robot_name(robot);
  r.set_method("sedem");
  *r.mutable_exploration_bounds() = wire::toWire(AlignedBox3d(Vector3d(0, 0, 0), Vector3d(10, 10, 3)));
  r.add_class_names("background");
  r.add_class_names("machine");
  r.add_target_classes("machine");
  r.set_panorama_width(64);
  r.set_panorama_height(32);
  return r;
}

inline v1::SensorFrame wall() {
  std::vector<Vector3f> pts;
  for (int j = 0; j < 40; ++j)
    for (int k = 0; k < 20; ++k) pts.emplace_back(5.05f, 3.05f + 0.1f * static_cast<float>(j), 0.25f + 0.1f * static_cast<float>(k));
  v1::SensorFrame f;
  wire::encodePoints(pts, Vector3d(1, 5, 1), f.mutable_cloud());
  return f;
}

inline service::ServiceLimits smallLimits() {
  service::ServiceLimits l;  // small enough that a run stays within milliseconds
  l.max_sessions = 3;
  l.max_session_area_m2 = 2500.0;
  l.max_ray_steps = 2000000;
  l.max_posture_work = 5000000;
  l.max_posture_box_voxels = 1 << 20;
  l.max_tsp_nodes = 60;
  l.max_tsp_iterations = 50;
  l.max_tsp_time_ms = 5.0;
  l.max_frame_points = 20000;
  l.max_image_pixels = 1 << 14;
  return l;
}

struct Harness {
  Harness() : state(options()) { reset(); }
  static service::ServerOptions options() {
    service::ServerOptions o;
    o.log = nullptr;
    o.worker_threads = 1;
    o.limits = smallLimits();
    return o;
  }
  /// The session "s" stands for, afresh (also every few hundred runs: frames pile up).
  void reset() {
    for (const auto& s : state.sessions()) state.close(s->id(), false);
    session = state.open(sessionRequest("fuzz"));
    session->mapFrame(wire::decodeFrame(wall(), session->frameFormat()));
    runs = 0;
  }
  std::string mapped(const std::string& id) const { return id == "s" ? session->id() : id; }

  service::ServerState state;
  std::shared_ptr<service::PlanningSession> session;
  int runs = 0;
};

template <typename Message>
bool parse(const uint8_t* data, size_t size, Message* m) {
  return m->ParseFromArray(data, static_cast<int>(size));
}

inline void run(Harness& h, uint8_t rpc, const uint8_t* data, size_t size) {
  service::ServerState& state = h.state;
  const service::ServiceLimits& limits = state.options().limits;
  const auto never = [] { return false; };
  switch (rpc % 13) {
    case 0: {
      v1::OpenSessionRequest r;
      if (!parse(data, size, &r)) return;
      r.set_resume(false);  // no state dir here; a resume reads the store (robot_store harness)
      const auto s = state.open(r);
      state.close(s->id(), false);
      return;
    }
    case 1: {
      v1::CloseSessionRequest r;
      if (!parse(data, size, &r)) return;
      if (h.mapped(r.session_id()) == h.session->id()) return;  // keep the harness's session
      state.close(r.session_id(), r.save_snapshot());
      return;
    }
    case 2: {
      for (const auto& s : state.sessions()) (void)s->describe();
      return;
    }
    case 3: {
      v1::SensorFrame f;
      if (!parse(data, size, &f)) return;
      const auto s = state.find(f.session_id().empty() ? h.session->id() : h.mapped(f.session_id()));
      s->mapFrame(wire::decodeFrame(f, s->frameFormat()));
      return;
    }
    case 4:
    case 5: {
      v1::GetTourRequest r;
      if (!parse(data, size, &r)) return;
      (void)state.find(h.mapped(r.session_id()))->tour();
      return;
    }
    case 6: {
      v1::ArrivalReport r;
      if (!parse(data, size, &r)) return;
      r.set_session_id(h.mapped(r.session_id()));
      const service::ArrivalQuery q = service::validateArrival(r, limits);
      (void)state.find(r.session_id())->arrival(q);
      return;
    }
    case 7: {
      v1::ExportMapRequest r;
      if (!parse(data, size, &r)) return;
      (void)state.find(h.mapped(r.session_id()))->exportMap(r);
      return;
    }
    case 8: {
      v1::NextCommandRequest r;
      if (!parse(data, size, &r)) return;
      r.set_session_id(h.mapped(r.session_id()));
      const service::NextCommandQuery q = service::validateNextCommand(r, limits);
      (void)state.find(r.session_id())->nextCommand(q);
      return;
    }
    case 9: {
      v1::GetReportRequest r;
      if (!parse(data, size, &r)) return;
      (void)state.find(h.mapped(r.session_id()))->report();
      return;
    }
    case 10: {
      v1::CastRaysRequest r;
      if (!parse(data, size, &r)) return;
      if (r.map().source_case() == v1::MapSource::kSessionId) r.mutable_map()->set_session_id(h.mapped(r.map().session_id()));
      (void)service::castRays(state, r, never);
      return;
    }
    case 11: {
      v1::PostureGridRequest r;
      if (!parse(data, size, &r)) return;
      if (r.map().source_case() == v1::MapSource::kSessionId) r.mutable_map()->set_session_id(h.mapped(r.map().session_id()));
      (void)service::evaluatePostureGrid(state, r, never);
      return;
    }
    case 12: {
      v1::SolveTspRequest r;
      if (!parse(data, size, &r)) return;
      (void)service::solveTsp(state, r, never, 20.0);
      return;
    }
  }
}


}  // namespace pose::fuzz
