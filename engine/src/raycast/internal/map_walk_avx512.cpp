// Lockstep map walks on AVX-512: 16 lanes of RayWalker (two groups of 8), each reading its
// voxel's stored log-odds through a dense table of block pointers (two gathers), stopping
// exactly where the scalar walk stops. A lane whose ray ended takes the next ray. Called
// only when the CPU has AVX-512 F, DQ and VL.
// GCC 12's AVX-512 intrinsics pass _mm512_undefined_*() as the unused merge source, which
// -Wmaybe-uninitialized reports inside the system header; the warning is about that idiom.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include "pose/raycast/internal/map_walk_kernels.hpp"
#include "raycast/internal/lockstep_dda_avx512.hpp"

namespace pose::raycast::internal {
namespace {

struct Group {
  Lanes8 dda;
  __m512i left;     ///< voxels still to visit (0: idle)
  __m512i ray;      ///< the lane's ray index
  __m512d t_entry;  ///< entry parameter of the current voxel
};

/// Loads the next rays into the idle lanes (the lanes not in `busy`), in ray order.
POSE_AVX512 void refill(const MapWalkJob& job, size_t* next, __mmask8 busy, Group* g) {
  const __mmask8 idle = static_cast<__mmask8>(~busy);
  const size_t want = static_cast<size_t>(__builtin_popcount(idle));
  const size_t have = job.num_rays - *next < want ? job.num_rays - *next : want;
  if (have == 0) return;
  __mmask8 take = 0;  // the first `have` idle lanes
  for (unsigned m = idle, n = 0; n < have; ++n, m &= m - 1) take = static_cast<__mmask8>(take | (m & (~m + 1)));
  const double* const ends[3] = {job.end_x, job.end_y, job.end_z};
  const double* const origins[3] = {job.origin_x, job.origin_y, job.origin_z};
  Lanes8 fresh;
  __m512i steps = _mm512_setzero_si512();
  for (int a = 0; a < 3; ++a) {
    const __m512d o = origins[a] != nullptr ? _mm512_mask_expandloadu_pd(_mm512_set1_pd(0.0), take, origins[a] + *next)
                                            : _mm512_set1_pd(job.origin[a]);
    const __m512d p1 = _mm512_mask_expandloadu_pd(o, take, ends[a] + *next);
    initAxis8(o, p1, &fresh, a);
    steps = _mm512_add_epi64(steps, _mm512_abs_epi64(_mm512_sub_epi64(fresh.end[a], fresh.cur[a])));
    g->dda.t[a] = _mm512_mask_mov_pd(g->dda.t[a], take, fresh.t[a]);
    g->dda.dt[a] = _mm512_mask_mov_pd(g->dda.dt[a], take, fresh.dt[a]);
    g->dda.cur[a] = _mm512_mask_mov_epi64(g->dda.cur[a], take, fresh.cur[a]);
    g->dda.end[a] = _mm512_mask_mov_epi64(g->dda.end[a], take, fresh.end[a]);
    g->dda.step[a] = _mm512_mask_mov_epi64(g->dda.step[a], take, fresh.step[a]);
  }
  // Every voxel of the walk is visited, the end voxel included; the first is entered at 0.
  g->left = _mm512_mask_mov_epi64(g->left, take, _mm512_add_epi64(steps, _mm512_set1_epi64(1)));
  g->t_entry = _mm512_mask_mov_pd(g->t_entry, take, _mm512_setzero_pd());
  const __m512i lane_rank = _mm512_maskz_expand_epi64(take, _mm512_setr_epi64(0, 1, 2, 3, 4, 5, 6, 7));
  g->ray = _mm512_mask_add_epi64(g->ray, take, lane_rank, _mm512_set1_epi64(static_cast<long long>(*next)));
  *next += have;
}

/// The stored log-odds of each walking lane's current voxel (sign-extended to 32 bits).
POSE_AVX512 __m256i readVoxels(const MapWalkJob& job, const Lanes8& d, __mmask8 walking) {
  const __m512i seven = _mm512_set1_epi64(7);
  __m512i b[3];
  for (int a = 0; a < 3; ++a) b[a] = _mm512_sub_epi64(_mm512_srai_epi64(d.cur[a], 3), _mm512_set1_epi64(job.block_lo[a]));
  const __m512i row = _mm512_add_epi64(_mm512_mul_epi32(b[2], _mm512_set1_epi64(job.block_dims[1])), b[1]);
  const __m512i block = _mm512_add_epi64(_mm512_mul_epi32(row, _mm512_set1_epi64(job.block_dims[0])), b[0]);
  const __m512i ptr = _mm512_mask_i64gather_epi64(_mm512_setzero_si512(), walking, block, job.blocks, 8);
  const __m512i offset =
      _mm512_or_si512(_mm512_and_si512(d.cur[0], seven), _mm512_or_si512(_mm512_slli_epi64(_mm512_and_si512(d.cur[1], seven), 3),
                                                                         _mm512_slli_epi64(_mm512_and_si512(d.cur[2], seven), 6)));
  const __m512i addr = _mm512_add_epi64(ptr, _mm512_slli_epi64(offset, 1));
  const __m256i word = _mm512_mask_i64gather_epi32(_mm256_setzero_si256(), walking, addr, nullptr, 1);
  return _mm256_srai_epi32(_mm256_slli_epi32(word, 16), 16);  // the low int16
}

/// Records the stops of a first-hit walk.
POSE_AVX512 void recordHits(const MapWalkJob& job, const Group& g, __mmask8 stop, __mmask8 unknown) {
  alignas(64) int64_t ray[8], key[3][8];
  alignas(64) double t[8];
  _mm512_store_si512(ray, g.ray);
  for (int a = 0; a < 3; ++a) _mm512_store_si512(key[a], g.dda.cur[a]);
  _mm512_store_pd(t, g.t_entry);
  for (unsigned m = stop; m != 0; m &= m - 1) {
    const int j = __builtin_ctz(m);
    const size_t r = static_cast<size_t>(ray[j]);
    job.outcome[r] = ((unknown >> j) & 1u) != 0 ? kWalkUnknown : kWalkOccupied;
    for (int a = 0; a < 3; ++a) job.hit_key[3 * r + static_cast<size_t>(a)] = static_cast<int32_t>(key[a][j]);
    job.hit_t[r] = t[j];
  }
}

/// One step of a group; returns the lanes still walking.
POSE_AVX512 __mmask8 step(const MapWalkJob& job, Group* g, size_t* found) {
  const __mmask8 walking = _mm512_cmpgt_epi64_mask(g->left, _mm512_setzero_si512());
  const __m256i raw = readVoxels(job, g->dda, walking);
  const __mmask8 unknown = _mm256_mask_cmpeq_epi32_mask(walking, raw, _mm256_set1_epi32(INT16_MIN));
  const __mmask8 occupied = _mm256_mask_cmpge_epi32_mask(walking, raw, _mm256_set1_epi32(job.occupied_raw));
  __mmask8 stop = occupied;
  if (job.outcome != nullptr) {
    if (job.stop_at_unknown) stop = static_cast<__mmask8>(stop | unknown);
    if (stop != 0) recordHits(job, *g, stop, unknown);
  } else {
    __mmask8 counted = unknown;
    __m512i packed = _mm512_setzero_si512();
    for (int a = 0; a < 3; ++a) {
      counted = _mm512_mask_cmpge_epi64_mask(counted, g->dda.cur[a], _mm512_set1_epi64(job.count_lo[a]));
      counted = _mm512_mask_cmple_epi64_mask(counted, g->dda.cur[a], _mm512_set1_epi64(job.count_hi[a]));
      packed = _mm512_or_si512(packed, _mm512_slli_epi64(_mm512_sub_epi64(g->dda.cur[a], _mm512_set1_epi64(job.count_lo[a])),
                                                         static_cast<unsigned>(21 * a)));
    }
    _mm512_storeu_si512(job.found + *found, _mm512_maskz_compress_epi64(counted, packed));
    *found += static_cast<size_t>(__builtin_popcount(counted));
  }
  const __mmask8 go = static_cast<__mmask8>(walking & ~stop);
  g->left = _mm512_maskz_sub_epi64(go, g->left, _mm512_set1_epi64(1));  // stopped lanes: 0
  __mmask8 moved[3];
  advanceLanes8(&g->dda, go, moved, &g->t_entry);
  return _mm512_cmpgt_epi64_mask(g->left, _mm512_setzero_si512());
}

__attribute__((target("avx512f,avx512dq,avx512vl"))) size_t walkAll(const MapWalkJob& job) {
  Group a, b;  // plain locals, so that their state stays in registers
  a.left = b.left = a.ray = b.ray = _mm512_setzero_si512();
  a.t_entry = b.t_entry = _mm512_setzero_pd();
  size_t next = 0, found = 0;
  __mmask8 busy_a = 0, busy_b = 0;
  for (;;) {
    // Refill once half a group is idle: a refill costs about as much as a few steps.
    if (next < job.num_rays) {
      if (__builtin_popcount(static_cast<unsigned>(busy_a)) <= 4) {
        refill(job, &next, busy_a, &a);
        busy_a = _mm512_cmpgt_epi64_mask(a.left, _mm512_setzero_si512());
      }
      if (__builtin_popcount(static_cast<unsigned>(busy_b)) <= 4) {
        refill(job, &next, busy_b, &b);
        busy_b = _mm512_cmpgt_epi64_mask(b.left, _mm512_setzero_si512());
      }
    }
    if ((busy_a | busy_b) == 0) break;
    busy_a = step(job, &a, &found);
    busy_b = step(job, &b, &found);
  }
  return found;
}

}  // namespace

size_t walkMapAvx512(const MapWalkJob& job) { return walkAll(job); }

}  // namespace pose::raycast::internal
