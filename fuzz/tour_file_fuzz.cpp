// Scripted tour files (sim::parseTour).
#include "fuzz_support.hpp"
#include "pose/sim/tour.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  pose::fuzz::expectTypedErrors([&] { (void)pose::sim::parseTour(pose::fuzz::bytes(data, size), "fuzz.tour.yaml"); });
  return 0;
}
