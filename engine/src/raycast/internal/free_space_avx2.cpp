// The AVX2 free-space pass: 8 rays in lockstep (two groups of 4 lanes of the lockstep
// RayWalker), so the marks equal the scalar pass's bit for bit. Called only when the CPU has
// AVX2.
#include "raycast/internal/lockstep_dda_avx2.hpp"
#include "pose/raycast/internal/free_space_kernels.hpp"

namespace pose::raycast::internal {
namespace {

/// Stores kFreeBit for the current voxel of each active lane (the sink for clamped blocks
/// and idle lanes), then advances the active lanes; returns whether any lane was active.
POSE_AVX2 bool stepGroup(const FreeSpaceJob& job, Lanes4* g, __m256i* left) {
  const __m256i active = _mm256_cmpgt_epi64(*left, _mm256_setzero_si256());
  if (_mm256_testz_si256(active, active)) return false;
  const __m256i seven = _mm256_set1_epi64x(7);
  const __m256i lx = _mm256_sub_epi64(g->cur[0], _mm256_set1_epi64x(job.window_key[0]));
  const __m256i ly = _mm256_sub_epi64(g->cur[1], _mm256_set1_epi64x(job.window_key[1]));
  const __m256i lz = _mm256_sub_epi64(g->cur[2], _mm256_set1_epi64x(job.window_key[2]));
  const __m256i row = _mm256_add_epi64(_mm256_mul_epu32(_mm256_srli_epi64(lz, 3), _mm256_set1_epi64x(job.blocks_y)),
                                       _mm256_srli_epi64(ly, 3));
  const __m256i block = _mm256_add_epi64(_mm256_mul_epu32(row, _mm256_set1_epi64x(job.blocks_x)), _mm256_srli_epi64(lx, 3));
  const __m256i offset =
      _mm256_or_si256(_mm256_and_si256(lx, seven), _mm256_or_si256(_mm256_slli_epi64(_mm256_and_si256(ly, seven), 3),
                                                                   _mm256_slli_epi64(_mm256_and_si256(lz, seven), 6)));
  const __m128i base = _mm256_mask_i64gather_epi32(_mm_set1_epi32(static_cast<int>(job.sink)),
                                                   reinterpret_cast<const int*>(job.bases), block, low32x4(active), 4);
  alignas(16) uint32_t idx[4];
  _mm_store_si128(reinterpret_cast<__m128i*>(idx), _mm_add_epi32(base, low32x4(offset)));
  for (int j = 0; j < 4; ++j) __atomic_store_n(job.marks + idx[j], uint8_t{1}, __ATOMIC_RELAXED);
  advanceLanes4(g, active);
  *left = _mm256_add_epi64(*left, active);  // active lanes are -1
  return true;
}

__attribute__((target("avx2"))) void markGroups(const FreeSpaceJob& job, size_t begin, size_t end) {
  const double* const ends[3] = {job.end_x, job.end_y, job.end_z};
  for (size_t i = begin; i < end; i += 8) {
    Lanes4 a, b;
    // Voxels to mark per lane: every voxel of the walk but the end voxel.
    __m256i left_a = initLanes4(job.origin, ends, i, end, &a);
    __m256i left_b = initLanes4(job.origin, ends, i + 4, end, &b);
    // Two independent groups per iteration: their dependency chains overlap.
    while (static_cast<int>(stepGroup(job, &a, &left_a)) | static_cast<int>(stepGroup(job, &b, &left_b))) {
    }
  }
}

}  // namespace

void markFreeSpaceAvx2(const FreeSpaceJob& job, size_t begin, size_t end, bool /*atomic: stores are relaxed atomics*/) {
  markGroups(job, begin, end);
}

}  // namespace pose::raycast::internal
