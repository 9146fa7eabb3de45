// Scene files (sim::parseScene): YAML from the user's disk.
#include "fuzz_support.hpp"
#include "pose/sim/scene_spec.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  pose::fuzz::expectTypedErrors(
      [&] { (void)pose::sim::parseScene(pose::fuzz::bytes(data, size), "fuzz.yaml", "/nonexistent-fuzz-dir"); });
  return 0;
}
