// Fusion + association + object-model update for one frame: a 64 × 1024 scan and a
// 1024 × 512 panorama from a viewpoint 3.6 m south of forklift_1 in factory_a. Rendering
// the frame and simulating the scan are not timed (a robot gets them from its sensors).
#include <benchmark/benchmark.h>

#include <cmath>
#include <unordered_map>

#include "pose/sensors/fusion.hpp"
#include "pose/semantic/object_map.hpp"
#include "pose/sim/sim_world.hpp"
#include "pose/sim/spot.hpp"

namespace pose::bench {
namespace {

void BM_Fusion(benchmark::State& state) {
  const sim::SimWorld world = sim::buildWorld(sim::loadBuiltinScene("factory_a"));
  const sim::SpotParams spot;
  const robot::BodyState st{7.0, 2.4, kPi / 2, -15 * kDegToRad, 0.0};
  const sensors::LidarModel lidar;  // 64 × 1024
  const sensors::LidarScan scan = lidar.simulate(world.scene, sim::lidarPose(st, spot));
  const sensors::Panorama pano(1024, 512);
  const sensors::CameraFrame frame = pano.render(world.scene, sim::cameraPose(st, spot));
  std::unordered_map<int32_t, uint16_t> class_of;
  for (const sim::ObjectSpec& o : world.spec.objects) class_of[static_cast<int32_t>(o.instance_id)] = world.classId(o.semantic_class);
  sensors::FusionOptions options;
  options.num_classes = static_cast<int>(world.class_names.size());
  semantic::ObjectMap objects;
  size_t detections = 0;
  for (auto _ : state) {
    const auto masks = sensors::masksFromInstanceImage(frame.instance, [&](int32_t id) { return class_of[id]; });
    const sensors::FusionResult fused = sensors::fuseScan(scan.points_W, pano, frame.instance, frame.T_W_C, masks, options);
    objects.integrate(fused.detections, frame.rgb, frame.T_W_C, 0.0);
    detections = fused.detections.size();
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["detections"] = static_cast<double>(detections);
  state.counters["lidar_points"] = static_cast<double>(scan.points_W.size());
}
BENCHMARK(BM_Fusion)->Name("BM_Fusion/64x1024_pano1024x512")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace pose::bench
