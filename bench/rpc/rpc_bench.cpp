// Throughput of the planning service on loopback against the same work in-process:
//  - BM_CastRays/{in_process,rpc}/N: N rays on the map of the 12 benchmark scans (items = rays);
//  - BM_SensorStream/os1_64{,_with_images}: OS-1-64 frames (64 x 1024 returns, FLOAT32 xyz),
//    optionally with a 1024 x 512 panorama and its instance mask as PNG, streamed and mapped
//    by the server (items = frames; each iteration streams 10 frames and waits until the
//    server has mapped them).
// The server runs in this process on 127.0.0.1 and shares its cores with the client.
#include <benchmark/benchmark.h>

#include <memory>

#include "microbench/bench_scans.hpp"
#include "pose/client/robot_client.hpp"
#include "pose/core/random.hpp"
#include "pose/map/occupancy_map.hpp"
#include "pose/raycast/ray_queries.hpp"
#include "pose/raycast/scan_inserter.hpp"
#include "pose/sensors/fusion.hpp"
#include "pose/sensors/omni_camera.hpp"
#include "server/planning_server.hpp"
#include "wire/wire.hpp"

namespace pose::bench {
namespace {

v1::OpenSessionRequest openRoom(const std::string& robot, const AlignedBox3d& room, bool images) {
  v1::OpenSessionRequest r;
  r.set_robot_name(robot);
  r.set_method("sedem");
  *r.mutable_exploration_bounds() = wire::toWire(room);
  r.add_class_names("background");
  r.add_class_names("thing");
  r.set_occupancy_only(!images);
  return r;
}

v1::SensorFrame scanFrame(const sensors::LidarScan& scan) {
  v1::SensorFrame f;
  wire::encodePoints(scan.points_W, scan.origin_W, f.mutable_cloud());
  return f;
}

/// One server with a session holding the map of the benchmark scans, and the same map
/// in-process; built once.
struct Fixture {
  Fixture() {
    const BenchScans& data = benchScans();
    service::ServerOptions o;
    o.listen = "127.0.0.1:0";
    o.log = nullptr;
    server = std::make_unique<service::PlanningServer>(o);
    server->start();
    client::ClientOptions co;
    co.target = "127.0.0.1:" + std::to_string(server->port());
    rpc = std::make_unique<client::RobotClient>(co);
    rpc->open(openRoom("bench", data.world.room_W, false));
    raycast::ScanInserter inserter({.max_range_m = 8.0});
    for (const sensors::LidarScan& s : data.scans) {
      inserter.insert(s.origin_W, s.points_W, &local);
      rpc->send(scanFrame(s));
    }
    rpc->finishStream();
    // Rays: origins near the loop's poses, uniformly random directions.
    const size_t n = 1000000;
    rays.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const Isometry3d& T = data.world.trajectory[i % data.world.trajectory.size()];
      const Vector3d d(gaussianFromCounter(7, i, 0), gaussianFromCounter(7, i, 1), gaussianFromCounter(7, i, 2));
      rays[i] = {T.translation(), d.normalized()};
    }
  }
  std::unique_ptr<service::PlanningServer> server;
  std::unique_ptr<client::RobotClient> rpc;
  map::OccupancyMap local{map::OccupancyMapOptions{.resolution_m = 0.1}};
  std::vector<wire::Ray> rays;
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_CastRaysInProcess(benchmark::State& state) {
  Fixture& f = fixture();
  const auto n = static_cast<size_t>(state.range(0));
  std::vector<Vector3d> o(n), d(n);
  for (size_t i = 0; i < n; ++i) {
    o[i] = f.rays[i].origin;
    d[i] = f.rays[i].direction;
  }
  for (auto _ : state) {
    const auto res = raycast::castRays(f.local, o, d, 8.0);
    benchmark::DoNotOptimize(res.data());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
}

/// Includes packing the request, the loopback transfer, the server's decode and cast, and
/// unpacking nothing (the response's arrays are used as they arrive).
void BM_CastRaysRpc(benchmark::State& state) {
  Fixture& f = fixture();
  const auto n = static_cast<size_t>(state.range(0));
  for (auto _ : state) {
    v1::CastRaysRequest r;
    r.mutable_map()->set_session_id(f.rpc->sessionId());
    r.set_rays(wire::encodeRays(std::span(f.rays.data(), n)));
    r.set_max_range_m(8.0);
    const v1::CastRaysResponse res = f.rpc->castRays(r);
    benchmark::DoNotOptimize(res.outcomes_size());
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * n));
}

void BM_SensorStream(benchmark::State& state) {
  const bool images = state.range(0) != 0;
  Fixture& f = fixture();
  const BenchScans& data = benchScans();
  // Frames built beforehand: what a robot driver hands over (its own encoding is not timed).
  std::vector<v1::SensorFrame> frames;
  const sensors::Panorama camera(1024, 512);
  for (size_t k = 0; k < data.scans.size(); ++k) {
    v1::SensorFrame fr = scanFrame(data.scans[k]);
    if (images) {
      const sensors::CameraFrame cf = camera.render(data.world.scene, data.world.trajectory[k]);
      v1::Image* im = fr.add_images();
      wire::encodePng(cf.rgb, im);
      wire::setCameraPose(cf.T_W_C, im);
      const auto masks = sensors::masksFromInstanceImage(cf.instance, [](int32_t) { return uint16_t{1}; });
      wire::encodeMasks(cf.instance, masks, {"background", "thing"}, fr.add_masks());
    }
    frames.push_back(std::move(fr));
  }
  client::ClientOptions co;
  co.target = "127.0.0.1:" + std::to_string(f.server->port());
  client::RobotClient c(co);
  c.open(openRoom(images ? "stream-images" : "stream-scans", data.world.room_W, images));
  size_t bytes = 0, sent = 0;
  constexpr int kBatch = 10;
  for (auto _ : state) {
    for (int k = 0; k < kBatch; ++k) {
      const v1::SensorFrame& fr = frames[sent++ % frames.size()];
      bytes += fr.ByteSizeLong();
      c.send(fr);
    }
    const v1::StreamSummary s = c.finishStream();  // the server has mapped the batch
    if (s.frames_accepted() != kBatch) state.SkipWithError("frames rejected");
  }
  c.close(false);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations() * kBatch));
  state.SetBytesProcessed(static_cast<int64_t>(bytes));
  state.counters["MB/frame"] = static_cast<double>(bytes) / static_cast<double>(sent) / 1e6;
}

BENCHMARK(BM_CastRaysInProcess)->Name("BM_CastRays/in_process")->Arg(10000)->Arg(100000)->Arg(1000000)
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_CastRaysRpc)->Name("BM_CastRays/rpc")->Arg(10000)->Arg(100000)->Arg(1000000)
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_SensorStream)->Name("BM_SensorStream/os1_64_scan_only")->Arg(0)->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_SensorStream)->Name("BM_SensorStream/os1_64_with_images")->Arg(1)->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace pose::bench
