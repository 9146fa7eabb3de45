// The AVX-512 free-space pass: 16 rays in lockstep (two groups of 8 lanes of the lockstep
// RayWalker), so the marks equal the scalar pass's bit for bit. Called only when the CPU has
// AVX-512 F, DQ and VL.
// GCC 12's AVX-512 intrinsics pass _mm512_undefined_*() as the unused merge source, which
// -Wmaybe-uninitialized reports inside the system header; the warning is about that idiom.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "raycast/internal/lockstep_dda_avx512.hpp"
#include "pose/raycast/internal/free_space_kernels.hpp"

namespace pose::raycast::internal {
namespace {

/// Stores kFreeBit for the current voxel of each active lane (the sink for clamped blocks
/// and idle lanes), then advances the active lanes; returns the lanes that were active.
POSE_AVX512 __mmask8 stepGroup(const FreeSpaceJob& job, Lanes8* g, __m512i* left) {
  const __mmask8 active = _mm512_cmpgt_epi64_mask(*left, _mm512_setzero_si512());
  if (active == 0) return 0;
  const __m512i seven = _mm512_set1_epi64(7);
  const __m512i lx = _mm512_sub_epi64(g->cur[0], _mm512_set1_epi64(job.window_key[0]));
  const __m512i ly = _mm512_sub_epi64(g->cur[1], _mm512_set1_epi64(job.window_key[1]));
  const __m512i lz = _mm512_sub_epi64(g->cur[2], _mm512_set1_epi64(job.window_key[2]));
  const __m512i row = _mm512_add_epi64(_mm512_mul_epu32(_mm512_srli_epi64(lz, 3), _mm512_set1_epi64(job.blocks_y)),
                                       _mm512_srli_epi64(ly, 3));
  const __m512i block = _mm512_add_epi64(_mm512_mul_epu32(row, _mm512_set1_epi64(job.blocks_x)), _mm512_srli_epi64(lx, 3));
  const __m512i offset =
      _mm512_or_si512(_mm512_and_si512(lx, seven), _mm512_or_si512(_mm512_slli_epi64(_mm512_and_si512(ly, seven), 3),
                                                                   _mm512_slli_epi64(_mm512_and_si512(lz, seven), 6)));
  const __m256i base = _mm512_mask_i64gather_epi32(_mm256_set1_epi32(static_cast<int>(job.sink)), active, block,
                                                   reinterpret_cast<const int*>(job.bases), 4);
  alignas(32) uint32_t idx[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(idx), _mm256_add_epi32(base, _mm512_cvtepi64_epi32(offset)));
  for (int j = 0; j < 8; ++j) __atomic_store_n(job.marks + idx[j], uint8_t{1}, __ATOMIC_RELAXED);
  advanceLanes8(g, active);
  *left = _mm512_mask_sub_epi64(*left, active, *left, _mm512_set1_epi64(1));
  return active;
}

__attribute__((target("avx512f,avx512dq,avx512vl"))) void markGroups(const FreeSpaceJob& job, size_t begin,
                                                                     size_t end) {
  const double* const ends[3] = {job.end_x, job.end_y, job.end_z};
  for (size_t i = begin; i < end; i += 16) {
    Lanes8 a, b;
    // Voxels to mark per lane: every voxel of the walk but the end voxel.
    __m512i left_a = initLanes8(job.origin, ends, i, end, &a);
    __m512i left_b = initLanes8(job.origin, ends, i + 8, end, &b);
    // Two independent groups per iteration: their dependency chains overlap.
    while ((stepGroup(job, &a, &left_a) | stepGroup(job, &b, &left_b)) != 0) {
    }
  }
}

}  // namespace

void markFreeSpaceAvx512(const FreeSpaceJob& job, size_t begin, size_t end, bool /*atomic: stores are relaxed atomics*/) {
  markGroups(job, begin, end);
}

}  // namespace pose::raycast::internal
