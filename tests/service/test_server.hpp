#pragma once
// An in-process planning server on a free loopback port, and small frame builders.
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "pose/client/robot_client.hpp"
#include "pose/v1/pose.grpc.pb.h"
#include "server/planning_server.hpp"
#include "wire/wire.hpp"

namespace pose::test {

struct TestServer {
  explicit TestServer(service::ServerOptions o = {}) {
    o.listen = "127.0.0.1:0";
    o.log = nullptr;  // quiet tests
    server = std::make_unique<service::PlanningServer>(o);
    server->start();
    target = "127.0.0.1:" + std::to_string(server->port());
  }
  client::ClientOptions clientOptions() const {
    client::ClientOptions c;
    c.target = target;
    c.deadline_s = 30.0;
    return c;
  }
  std::unique_ptr<service::PlanningServer> server;
  std::string target;
};

/// OpenSession for a 10 x 10 x 3 m volume.
inline v1::OpenSessionRequest openRequest(const std::string& robot, const std::string& method = "sedem") {
  v1::OpenSessionRequest r;
  r.set_robot_name(robot);
  r.set_method(method);
  r.mutable_exploration_bounds()->mutable_max()->set_x(10);
  r.mutable_exploration_bounds()->mutable_max()->set_y(10);
  r.mutable_exploration_bounds()->mutable_max()->set_z(3);
  r.add_class_names("background");
  r.add_class_names("machine");
  r.add_target_classes("machine");
  r.set_occupancy_only(true);
  return r;
}

/// A scan of a wall at x = 5.05 m (voxel centres, y 3..7, z 0.2..2.2) seen from (1, 5, 1).
inline v1::SensorFrame wallFrame(double t_s = 0.0) {
  std::vector<Vector3f> pts;
  for (int j = 0; j < 40; ++j)
    for (int k = 0; k < 20; ++k) {
      pts.emplace_back(5.05f, 3.05f + 0.1f * static_cast<float>(j), 0.25f + 0.1f * static_cast<float>(k));
    }
  v1::SensorFrame f;
  f.set_mission_time_s(t_s);
  wire::encodePoints(pts, Vector3d(1, 5, 1), f.mutable_cloud());
  return f;
}

}  // namespace pose::test
