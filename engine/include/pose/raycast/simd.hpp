#pragma once
/// Runtime choice of the SIMD path of the ray kernels (scan insertion's free-space pass, the
/// posture grid's box walk). The build stays portable x86-64; the AVX2 and AVX-512 walkers
/// live in their own translation units, compiled with function target attributes, and run
/// only where the CPU has them. Every path gives bit-identical results (the same double
/// additions and comparisons as RayWalker, lane by lane).
#include <string>

namespace pose::raycast {

enum class SimdPath {
  kScalar,  ///< RayWalker, one ray at a time (any x86-64)
  kAvx2,    ///< 8 rays in lockstep (two groups of 4 double lanes)
  kAvx512,  ///< 16 rays in lockstep (two groups of 8 double lanes; AVX-512 F + DQ + VL)
};

/// The path kernels take now: POSE_SIMD (scalar | avx2 | avx512) when set, else the widest
/// this CPU runs. Read at every call (cheap), so a test can switch paths by setting the
/// variable. Throws InvalidArgument naming POSE_SIMD for an unknown value or a path this CPU
/// cannot run.
SimdPath simdPath();
/// Whether this CPU can run `path`.
bool cpuSupports(SimdPath path);
/// "scalar", "avx2" or "avx512".
std::string simdPathName(SimdPath path);

}  // namespace pose::raycast
