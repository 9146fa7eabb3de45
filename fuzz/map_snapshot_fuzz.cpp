// The occupancy map snapshot reader (POSEOMAP: map::decodeSnapshot), as CastRays and
// EvaluatePostureGrid take it from any client and a resume from disk.
#include "fuzz_support.hpp"
#include "pose/map/map_snapshot.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  pose::fuzz::expectTypedErrors([&] {
    const pose::map::OccupancyMap m = pose::map::decodeSnapshot(pose::fuzz::bytes(data, size), "fuzz.posemap");
    // A snapshot that decodes is a usable map: count it, and it survives a round trip.
    const auto counts = m.countAll();
    const pose::map::OccupancyMap again = pose::map::decodeSnapshot(pose::map::encodeSnapshot(m), "again");
    if (again.countAll().occupied != counts.occupied || again.countAll().free != counts.free) std::abort();
  });
  return 0;
}
