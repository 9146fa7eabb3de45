#pragma once
// Forcing a SIMD path for one benchmark (POSE_SIMD, see pose/raycast/simd.hpp).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <exception>

#include "pose/raycast/simd.hpp"

namespace pose::bench {

/// Sets POSE_SIMD = path for the benchmark's lifetime ("" leaves the CPU's choice); skips
/// the benchmark, naming why, on a CPU that cannot run the path.
class ForcedSimdPath {
 public:
  ForcedSimdPath(benchmark::State& state, const char* path) {
    if (*path == '\0') return;
    setenv("POSE_SIMD", path, 1);
    try {
      (void)raycast::simdPath();
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      ok_ = false;
    }
  }
  ~ForcedSimdPath() { unsetenv("POSE_SIMD"); }
  bool ok() const { return ok_; }

 private:
  bool ok_ = true;
};

}  // namespace pose::bench
