#pragma once
// RayWalker in 8 double lanes (AVX-512 F/DQ/VL): rays from one common origin, each lane
// doing exactly RayWalker's arithmetic — the same divisions, additions and ordered compares
// — so a lane visits the voxels RayWalker visits, bit for bit. Include only in units
// compiled with -ffp-contract=off (no fused multiply-adds); everything here has internal
// linkage and the target attribute, so no AVX-512 code leaks into baseline functions.
// Shared by the raycast and planning kernels (a private header of the engine's sources).
#include <immintrin.h>

#include <cmath>
#include <cstddef>

#define POSE_AVX512 __attribute__((target("avx512f,avx512dq,avx512vl"), always_inline)) inline

namespace pose::raycast::internal {
namespace {  // NOLINT: internal linkage on purpose (see above)

/// Walk state of 8 rays; keys as 64-bit lanes, so that the double compares' masks apply.
struct Lanes8 {
  __m512d t[3], dt[3];
  __m512i cur[3], end[3], step[3];
};

/// RayWalker's Axis::between for 8 walks from p0 to p1 (voxel units, per lane).
POSE_AVX512 void initAxis8(__m512d p0, __m512d p1, Lanes8* g, int a) {
  const __m512d zero = _mm512_setzero_pd(), inf = _mm512_set1_pd(HUGE_VAL);
  const __m512d cell0 = _mm512_roundscale_pd(p0, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
  const __m512d d = _mm512_sub_pd(p1, p0);
  const __mmask8 pos = _mm512_cmp_pd_mask(d, zero, _CMP_GT_OQ), neg = _mm512_cmp_pd_mask(d, zero, _CMP_LT_OQ);
  g->cur[a] = _mm512_cvttpd_epi64(cell0);
  g->end[a] = _mm512_cvttpd_epi64(_mm512_roundscale_pd(p1, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC));
  g->step[a] = _mm512_mask_mov_epi64(_mm512_mask_mov_epi64(_mm512_setzero_si512(), pos, _mm512_set1_epi64(1)), neg,
                                     _mm512_set1_epi64(-1));
  // 1 / d and -1 / d are exactly 1 / |d|; d = 0 gives +inf, as RayWalker's default.
  g->dt[a] = _mm512_div_pd(_mm512_set1_pd(1.0), _mm512_abs_pd(d));
  // (cell + 1.0 - p0) · t_delta forwards, (p0 - cell) · t_delta backwards, as RayWalker.
  const __m512d fwd = _mm512_sub_pd(_mm512_add_pd(cell0, _mm512_set1_pd(1.0)), p0);
  const __m512d bwd = _mm512_sub_pd(p0, cell0);
  __m512d t = inf;
  t = _mm512_mask_mul_pd(t, pos, fwd, g->dt[a]);
  t = _mm512_mask_mul_pd(t, neg, bwd, g->dt[a]);
  g->t[a] = _mm512_mask_mov_pd(t, _mm512_cmpeq_epi64_mask(g->cur[a], g->end[a]), inf);
}

/// The same for 8 walks from one common p0.
POSE_AVX512 void initAxis8(double p0, __m512d p1, Lanes8* g, int a) { initAxis8(_mm512_set1_pd(p0), p1, g, a); }

/// Lanes for rays [i, i + 8) of `n` (missing lanes end at the origin: empty walks); returns
/// each lane's step count |end - start|₁ (RayWalker::numVoxels() - 1).
POSE_AVX512 __m512i initLanes8(const double origin[3], const double* const ends[3], size_t i, size_t n, Lanes8* g) {
  const size_t m = n > i ? (n - i < 8 ? n - i : 8) : 0;
  const __mmask8 valid = static_cast<__mmask8>((1u << m) - 1u);
  __m512i steps = _mm512_setzero_si512();
  for (int a = 0; a < 3; ++a) {
    const __m512d p1 = _mm512_mask_loadu_pd(_mm512_set1_pd(origin[a]), valid, ends[a] + (m > 0 ? i : 0));
    initAxis8(origin[a], p1, g, a);
    steps = _mm512_add_epi64(steps, _mm512_abs_epi64(_mm512_sub_epi64(g->end[a], g->cur[a])));
  }
  return steps;
}

/// One RayWalker::step for the lanes in `go`: the branch-free axis choice (ties to the later
/// axis), then t_max += t_delta, or +inf once the axis reaches its end. `moved`, when given,
/// receives the lanes that stepped along each axis; `t_entry`, when given, the parameter at
/// which each moved lane enters its new voxel (RayWalker::entryParameter).
POSE_AVX512 void advanceLanes8(Lanes8* g, __mmask8 go, __mmask8* moved = nullptr, __m512d* t_entry = nullptr) {
  const __mmask8 xy = _mm512_cmp_pd_mask(g->t[0], g->t[1], _CMP_LT_OQ);
  const __mmask8 xz = _mm512_cmp_pd_mask(g->t[0], g->t[2], _CMP_LT_OQ);
  const __mmask8 yz = _mm512_cmp_pd_mask(g->t[1], g->t[2], _CMP_LT_OQ);
  const __mmask8 on_x = static_cast<__mmask8>(xy & xz & go);
  const __mmask8 on_y = static_cast<__mmask8>(~xy & yz & go);
  const __mmask8 on[3] = {on_x, on_y, static_cast<__mmask8>(go & ~on_x & ~on_y)};
  if (t_entry != nullptr) {
    *t_entry = _mm512_mask_mov_pd(*t_entry, on[0], g->t[0]);
    *t_entry = _mm512_mask_mov_pd(*t_entry, on[1], g->t[1]);
    *t_entry = _mm512_mask_mov_pd(*t_entry, on[2], g->t[2]);
  }
  const __m512d inf = _mm512_set1_pd(HUGE_VAL);
  for (int a = 0; a < 3; ++a) {
    g->cur[a] = _mm512_mask_add_epi64(g->cur[a], on[a], g->cur[a], g->step[a]);
    g->t[a] = _mm512_mask_add_pd(g->t[a], on[a], g->t[a], g->dt[a]);
    g->t[a] = _mm512_mask_mov_pd(g->t[a], _mm512_mask_cmpeq_epi64_mask(on[a], g->cur[a], g->end[a]), inf);
    if (moved != nullptr) moved[a] = on[a];
  }
}

/// Linear index ((z - lo_z) · ny + (y - lo_y)) · nx + (x - lo_x) of each lane's key.
/// Signed products (keys below `lo` give the exact negative index, so an index kept by adds
/// from a key outside the grid is right once inside it).
POSE_AVX512 __m512i linearIndex8(const Lanes8& g, const int lo[3], int nx, int ny) {
  const __m512i x = _mm512_sub_epi64(g.cur[0], _mm512_set1_epi64(lo[0]));
  const __m512i y = _mm512_sub_epi64(g.cur[1], _mm512_set1_epi64(lo[1]));
  const __m512i z = _mm512_sub_epi64(g.cur[2], _mm512_set1_epi64(lo[2]));
  const __m512i row = _mm512_add_epi64(_mm512_mul_epi32(z, _mm512_set1_epi64(ny)), y);
  return _mm512_add_epi64(_mm512_mul_epi32(row, _mm512_set1_epi64(nx)), x);
}

}  // namespace
}  // namespace pose::raycast::internal
