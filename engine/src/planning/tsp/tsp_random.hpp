#pragma once
// The tour solver's random stream (private to the tsp module).
#include <cstdint>

#include "pose/core/random.hpp"

namespace pose::planning::internal {

/// Next value of a SplitMix64 stream.
inline uint64_t nextRandom(uint64_t* state) {
  *state += 0x9e3779b97f4a7c15ULL;
  return mix64(*state);
}

}  // namespace pose::planning::internal
