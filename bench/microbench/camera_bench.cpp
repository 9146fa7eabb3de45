// One 1024 × 512 panorama of the warehouse from Spot at its start (rgb + instance, the
// channels a mission's frames need), by the per-pixel reference kernel (one rtcIntersect1
// per pixel, as the camera rendered before packets), by the packet kernel (the default, the
// same pixels), and by the coherent-packet kernel (faster; not bit-identical); then the
// instance image alone and all channels. items = rays (pixels).
#include <benchmark/benchmark.h>

#include "pose/methods/profile.hpp"
#include "pose/sensors/omni_camera.hpp"
#include "pose/sim/scene_spec.hpp"
#include "pose/sim/sim_world.hpp"
#include "pose/sim/spot.hpp"

namespace pose::bench {
namespace {

void panorama(benchmark::State& state, sensors::RenderKernel kernel, uint8_t channels) {
  static const sim::SimWorld world = sim::buildWorld(sim::loadBuiltinScene("warehouse"));
  const sim::SpotParams spot = methods::builtinProfile(world.spec.profile).spot;
  const sim::PlanarPose& s = world.spec.starts.front();
  const Isometry3d T_W_C = sim::cameraPose(robot::BodyState{s.x_m, s.y_m, s.yaw_rad, 0.0, 0.0}, spot);
  const sensors::Panorama pano(1024, 512);
  sensors::RenderOptions options;
  options.kernel = kernel;
  options.channels = channels;
  int hits = 0;
  for (auto _ : state) {
    const sensors::CameraFrame f = pano.render(world.scene, T_W_C, options);
    benchmark::DoNotOptimize(f.instance.data);
    hits = f.instance.empty() ? 0 : cv::countNonZero(f.instance);
  }
  state.SetItemsProcessed(state.iterations() * 1024 * 512);
  state.counters["object_px"] = hits;
}

constexpr uint8_t kKept = sensors::kRgbChannel | sensors::kInstanceChannel;
BENCHMARK_CAPTURE(panorama, per_pixel, sensors::RenderKernel::kPerPixel, kKept)
    ->Name("BM_Panorama/per_pixel/rgb_instance")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(panorama, packets, sensors::RenderKernel::kPackets, kKept)
    ->Name("BM_Panorama/packets/rgb_instance")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(panorama, coherent_packets, sensors::RenderKernel::kCoherentPackets, kKept)
    ->Name("BM_Panorama/coherent_packets/rgb_instance")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(panorama, packets_instance, sensors::RenderKernel::kPackets, sensors::kInstanceChannel)
    ->Name("BM_Panorama/packets/instance")->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_CAPTURE(panorama, packets_all, sensors::RenderKernel::kPackets, sensors::kAllChannels)
    ->Name("BM_Panorama/packets/all")->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace pose::bench
