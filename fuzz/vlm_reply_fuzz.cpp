// What a vision-language model answers (vlm::parseVerdict / parseHeartbeat / parseArrival):
// text from a remote service, validated against the request's candidates and grid.
#include <cmath>

#include "fuzz_support.hpp"
#include "pose/vlm/verdict.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string reply = pose::fuzz::bytes(data, size);
  const std::vector<int> candidates = {1, 3, 7, 12};
  const std::vector<double> pitches = {-0.5, -0.25, 0.0, 0.25, 0.5}, rolls = {-0.35, 0.0, 0.35};
  pose::fuzz::expectTypedErrors([&] {
    std::string error;
    if (const auto v = pose::vlm::parseVerdict(reply, candidates, 3, &error)) {
      if (static_cast<int>(v->keep.size()) > 3 || !(v->confidence >= 0.0 && v->confidence <= 1.0)) std::abort();
    }
    (void)pose::vlm::parseHeartbeat(reply, &error);
    if (const auto a = pose::vlm::parseArrival(reply, pitches, rolls, 2, &error)) {
      for (const auto& [p, r] : a->postures_rad) {
        if (!std::isfinite(p) || !std::isfinite(r)) std::abort();
      }
    }
  });
  return 0;
}
