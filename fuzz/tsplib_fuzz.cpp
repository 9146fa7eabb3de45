// TSPLIB instances (planning::parseTsplib), as `pose tsp` and the benchmarks read them.
#include "fuzz_support.hpp"
#include "pose/planning/tsp/tsplib.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  pose::fuzz::expectTypedErrors([&] { (void)pose::planning::parseTsplib(pose::fuzz::bytes(data, size), "fuzz.tsp"); });
  return 0;
}
