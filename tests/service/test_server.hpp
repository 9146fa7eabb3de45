#pragma once
// An in-process planning server on a free loopback port, and small frame builders.
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include <grpcpp/generic/generic_stub.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include "pose/client/robot_client.hpp"
#include "pose/v1/pose.grpc.pb.h"
#include "server/planning_server.hpp"
#include "wire/wire.hpp"

namespace pose::test {

/// Runs f, expecting a client::RpcError with `code` whose message contains `needle`.
template <typename F>
void expectRpcError(F&& f, grpc::StatusCode code, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no error; expected code " << code << " with '" << needle << "'";
  } catch (const client::RpcError& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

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

/// One unary call of `method` ("/pose.v1.Queries/CastRays") with raw request bytes, through
/// the generic stub (what a client of another make may send). Returns the status; the
/// response bytes in *response.
inline grpc::Status rawUnaryCall(const std::shared_ptr<grpc::Channel>& channel, const std::string& method,
                                 const std::string& request, std::string* response = nullptr) {
  grpc::GenericStub stub(channel);
  grpc::CompletionQueue cq;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  grpc::Slice slice(request);
  grpc::ByteBuffer in(&slice, 1), out;
  auto call = stub.PrepareUnaryCall(&ctx, method, in, &cq);
  call->StartCall();
  grpc::Status status;
  call->Finish(&out, &status, reinterpret_cast<void*>(1));
  void* tag = nullptr;
  bool ok = false;
  cq.Next(&tag, &ok);
  if (response != nullptr) {
    response->clear();
    std::vector<grpc::Slice> slices;
    if (status.ok() && out.Dump(&slices).ok()) {
      for (const auto& sl : slices) response->append(reinterpret_cast<const char*>(sl.begin()), sl.size());
    }
  }
  return status;
}

/// StreamFrames with raw messages (any bytes): writes each, half-closes, returns the status
/// and the summary.
inline grpc::Status rawFrameStream(const std::shared_ptr<grpc::Channel>& channel,
                                   const std::vector<std::string>& messages, v1::StreamSummary* summary) {
  grpc::GenericStub stub(channel);
  grpc::CompletionQueue cq;
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  auto await = [&cq] {
    void* tag = nullptr;
    bool ok = false;
    cq.Next(&tag, &ok);
    return ok;
  };
  auto call = stub.PrepareCall(&ctx, "/pose.v1.Sensors/StreamFrames", &cq);
  call->StartCall(reinterpret_cast<void*>(1));
  await();
  for (const std::string& m : messages) {
    grpc::Slice slice(m);
    grpc::ByteBuffer b(&slice, 1);
    call->Write(b, reinterpret_cast<void*>(2));
    if (!await()) break;
  }
  call->WritesDone(reinterpret_cast<void*>(3));
  await();
  grpc::ByteBuffer reply;
  call->Read(&reply, reinterpret_cast<void*>(4));
  const bool got = await();
  grpc::Status status;
  call->Finish(&status, reinterpret_cast<void*>(5));
  await();
  if (got && summary != nullptr) {
    std::vector<grpc::Slice> slices;
    std::string bytes;
    if (reply.Dump(&slices).ok()) {
      for (const auto& sl : slices) bytes.append(reinterpret_cast<const char*>(sl.begin()), sl.size());
    }
    summary->ParseFromString(bytes);
  }
  return status;
}

}  // namespace pose::test
