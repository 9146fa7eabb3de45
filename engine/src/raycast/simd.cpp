#include "pose/raycast/simd.hpp"

#include <cstdlib>
#include <cstring>

#include "pose/core/error.hpp"

namespace pose::raycast {

bool cpuSupports(SimdPath path) {
  switch (path) {
    case SimdPath::kScalar: return true;
    case SimdPath::kAvx2: return __builtin_cpu_supports("avx2") != 0;
    case SimdPath::kAvx512:
      return __builtin_cpu_supports("avx512f") != 0 && __builtin_cpu_supports("avx512dq") != 0 &&
             __builtin_cpu_supports("avx512vl") != 0;
  }
  return false;
}

std::string simdPathName(SimdPath path) {
  switch (path) {
    case SimdPath::kScalar: return "scalar";
    case SimdPath::kAvx2: return "avx2";
    case SimdPath::kAvx512: return "avx512";
  }
  return "?";
}

SimdPath simdPath() {
  const char* forced = std::getenv("POSE_SIMD");
  if (forced == nullptr || *forced == '\0') {
    if (cpuSupports(SimdPath::kAvx512)) return SimdPath::kAvx512;
    return cpuSupports(SimdPath::kAvx2) ? SimdPath::kAvx2 : SimdPath::kScalar;
  }
  for (SimdPath p : {SimdPath::kScalar, SimdPath::kAvx2, SimdPath::kAvx512}) {
    if (simdPathName(p) != forced) continue;
    if (!cpuSupports(p)) {
      throw InvalidArgument("POSE_SIMD = '" + std::string(forced) + "': this CPU cannot run that path");
    }
    return p;
  }
  throw InvalidArgument("POSE_SIMD = '" + std::string(forced) + "': must be scalar, avx2 or avx512");
}

}  // namespace pose::raycast
