#pragma once
// RayWalker in 4 double lanes (AVX2): rays from one common origin, each lane doing exactly
// RayWalker's arithmetic — the same divisions, additions and ordered compares — so a lane
// visits the voxels RayWalker visits, bit for bit. Include only in units compiled with
// -ffp-contract=off; everything here has internal linkage and the target attribute, so no
// AVX2 code leaks into baseline functions. Shared by the raycast and planning kernels.
#include <immintrin.h>

#include <cmath>
#include <cstddef>

#define POSE_AVX2 __attribute__((target("avx2"), always_inline)) inline

namespace pose::raycast::internal {
namespace {  // NOLINT: internal linkage on purpose (see above)

/// Walk state of 4 rays; keys as 64-bit lanes, so that the double compares' masks apply.
struct Lanes4 {
  __m256d t[3], dt[3];
  __m256i cur[3], end[3], step[3];
};

POSE_AVX2 __m256i abs64x4(__m256i v) {
  const __m256i neg = _mm256_cmpgt_epi64(_mm256_setzero_si256(), v);
  return _mm256_sub_epi64(_mm256_xor_si256(v, neg), neg);
}

/// RayWalker's Axis::between for 4 ends p1 of walks from the common p0 (voxel units).
POSE_AVX2 void initAxis4(double p0, __m256d p1, Lanes4* g, int a) {
  const __m256d zero = _mm256_setzero_pd(), inf = _mm256_set1_pd(HUGE_VAL);
  const double cell0 = std::floor(p0);
  const __m256d d = _mm256_sub_pd(p1, _mm256_set1_pd(p0));
  const __m256d pos = _mm256_cmp_pd(d, zero, _CMP_GT_OQ), neg = _mm256_cmp_pd(d, zero, _CMP_LT_OQ);
  g->cur[a] = _mm256_set1_epi64x(static_cast<int>(cell0));
  g->end[a] = _mm256_cvtepi32_epi64(_mm256_cvttpd_epi32(_mm256_round_pd(p1, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC)));
  g->step[a] = _mm256_or_si256(_mm256_and_si256(_mm256_castpd_si256(pos), _mm256_set1_epi64x(1)),
                               _mm256_castpd_si256(neg));  // all ones = -1
  // 1 / d and -1 / d are exactly 1 / |d|; d = 0 gives +inf, as RayWalker's default.
  g->dt[a] = _mm256_div_pd(_mm256_set1_pd(1.0), _mm256_andnot_pd(_mm256_set1_pd(-0.0), d));
  __m256d t = inf;
  t = _mm256_blendv_pd(t, _mm256_mul_pd(_mm256_set1_pd(cell0 + 1.0 - p0), g->dt[a]), pos);
  t = _mm256_blendv_pd(t, _mm256_mul_pd(_mm256_set1_pd(p0 - cell0), g->dt[a]), neg);
  g->t[a] = _mm256_blendv_pd(t, inf, _mm256_castsi256_pd(_mm256_cmpeq_epi64(g->cur[a], g->end[a])));
}

/// Lanes for rays [i, i + 4) of `n` (missing lanes end at the origin: empty walks); returns
/// each lane's step count |end - start|₁ (RayWalker::numVoxels() - 1).
POSE_AVX2 __m256i initLanes4(const double origin[3], const double* const ends[3], size_t i, size_t n, Lanes4* g) {
  __m256i steps = _mm256_setzero_si256();
  for (int a = 0; a < 3; ++a) {
    alignas(32) double p1[4];
    for (size_t j = 0; j < 4; ++j) p1[j] = i + j < n ? ends[a][i + j] : origin[a];
    initAxis4(origin[a], _mm256_load_pd(p1), g, a);
    steps = _mm256_add_epi64(steps, abs64x4(_mm256_sub_epi64(g->end[a], g->cur[a])));
  }
  return steps;
}

/// One RayWalker::step for the lanes in `go` (all-ones lanes): the branch-free axis choice
/// (ties to the later axis), then t_max += t_delta, or +inf once the axis reaches its end.
POSE_AVX2 void advanceLanes4(Lanes4* g, __m256i go) {
  const __m256i xy = _mm256_castpd_si256(_mm256_cmp_pd(g->t[0], g->t[1], _CMP_LT_OQ));
  const __m256i xz = _mm256_castpd_si256(_mm256_cmp_pd(g->t[0], g->t[2], _CMP_LT_OQ));
  const __m256i yz = _mm256_castpd_si256(_mm256_cmp_pd(g->t[1], g->t[2], _CMP_LT_OQ));
  const __m256i on_x = _mm256_and_si256(_mm256_and_si256(xy, xz), go);
  const __m256i on_y = _mm256_and_si256(_mm256_andnot_si256(xy, yz), go);
  const __m256i on[3] = {on_x, on_y, _mm256_andnot_si256(_mm256_or_si256(on_x, on_y), go)};
  const __m256d inf = _mm256_set1_pd(HUGE_VAL);
  for (int a = 0; a < 3; ++a) {
    g->cur[a] = _mm256_add_epi64(g->cur[a], _mm256_and_si256(g->step[a], on[a]));
    const __m256d moved = _mm256_castsi256_pd(on[a]);
    g->t[a] = _mm256_blendv_pd(g->t[a], _mm256_add_pd(g->t[a], g->dt[a]), moved);
    const __m256d at_end = _mm256_and_pd(moved, _mm256_castsi256_pd(_mm256_cmpeq_epi64(g->cur[a], g->end[a])));
    g->t[a] = _mm256_blendv_pd(g->t[a], inf, at_end);
  }
}

/// Linear index ((z - lo_z) · ny + (y - lo_y)) · nx + (x - lo_x) of each lane's key.
/// Signed products (keys below `lo` give the exact negative index, so an index kept by adds
/// from a key outside the grid is right once inside it).
POSE_AVX2 __m256i linearIndex4(const Lanes4& g, const int lo[3], int nx, int ny) {
  const __m256i x = _mm256_sub_epi64(g.cur[0], _mm256_set1_epi64x(lo[0]));
  const __m256i y = _mm256_sub_epi64(g.cur[1], _mm256_set1_epi64x(lo[1]));
  const __m256i z = _mm256_sub_epi64(g.cur[2], _mm256_set1_epi64x(lo[2]));
  const __m256i row = _mm256_add_epi64(_mm256_mul_epi32(z, _mm256_set1_epi64x(ny)), y);
  return _mm256_add_epi64(_mm256_mul_epi32(row, _mm256_set1_epi64x(nx)), x);
}

/// The low 32 bits of each 64-bit lane, packed into 4 lanes.
POSE_AVX2 __m128i low32x4(__m256i v) {
  return _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(v, _mm256_setr_epi32(0, 2, 4, 6, 0, 2, 4, 6)));
}

}  // namespace
}  // namespace pose::raycast::internal
