// The posture rays' walk on AVX-512: 16 lanes of the lockstep RayWalker (two groups of 8)
// over the region's voxel codes. Each lane visits the voxels RayWalker visits, so the box
// voxel masks equal the scalar walk's. A lane whose ray finished takes the next ray (the
// rays come sorted by length), a safe ray reads no voxel before it enters the box, and the
// (box voxel, mask) pairs of a step are compressed into a buffer that is ORed in at the
// end, so the loop has no data-dependent branch per voxel. Called only when the CPU has
// AVX-512 F, DQ and VL.
// GCC 12's AVX-512 intrinsics pass _mm512_undefined_*() as the unused merge source, which
// -Wmaybe-uninitialized reports inside the system header; the warning is about that idiom.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <vector>

#include "internal/posture_kernel.hpp"
#include "raycast/internal/lockstep_dda_avx512.hpp"

namespace pose::planning::internal {
namespace {

using raycast::internal::Lanes8;

/// 8 lanes walking rays. The voxel codes a step reads never feed back into the walk (a
/// stopped lane just turns dead and keeps stepping until it is refilled), so consecutive
/// steps do not wait for the gather.
struct Group {
  Lanes8 dda;
  __m512i left;        ///< voxels still to step through (0: idle)
  __m512i bits;        ///< the lane's ray bits (posture mask, kSafeBit)
  __m512i region_index, box_index;  ///< linear indices of the current voxel, kept by adds
  __m512i region_step[3], box_step[3];  ///< index change of a step along each axis
  __mmask8 alive = 0;    ///< not stopped yet
  __mmask8 entered = 0;  ///< has reached the box's key range
};

/// Loads the next rays into the idle lanes (the lanes not in `busy`), in ray order.
POSE_AVX512 void refill(const PostureWalkJob& job, size_t* next, __mmask8 busy, Group* g) {
  const __mmask8 idle = static_cast<__mmask8>(~busy);
  const size_t want = static_cast<size_t>(__builtin_popcount(idle));
  const size_t have = job.num_rays - *next < want ? job.num_rays - *next : want;
  if (have == 0) return;
  // The first `have` idle lanes take rays next .. next + have - 1.
  __mmask8 take = 0;
  for (unsigned m = idle, n = 0; n < have; ++n, m &= m - 1) take = static_cast<__mmask8>(take | (m & (~m + 1)));
  const double* const ends[3] = {job.end_x, job.end_y, job.end_z};
  const int64_t region_stride[3] = {1, job.dims[0], static_cast<int64_t>(job.dims[0]) * job.dims[1]};
  const int64_t box_stride[3] = {1, job.box_dims[0], static_cast<int64_t>(job.box_dims[0]) * job.box_dims[1]};
  Lanes8 fresh;
  __m512i steps = _mm512_setzero_si512();
  for (int a = 0; a < 3; ++a) {
    const __m512d p1 = _mm512_mask_expandloadu_pd(_mm512_set1_pd(job.origin[a]), take, ends[a] + *next);
    raycast::internal::initAxis8(job.origin[a], p1, &fresh, a);
    steps = _mm512_add_epi64(steps, _mm512_abs_epi64(_mm512_sub_epi64(fresh.end[a], fresh.cur[a])));
    g->dda.t[a] = _mm512_mask_mov_pd(g->dda.t[a], take, fresh.t[a]);
    g->dda.dt[a] = _mm512_mask_mov_pd(g->dda.dt[a], take, fresh.dt[a]);
    g->dda.cur[a] = _mm512_mask_mov_epi64(g->dda.cur[a], take, fresh.cur[a]);
    g->dda.end[a] = _mm512_mask_mov_epi64(g->dda.end[a], take, fresh.end[a]);
    g->dda.step[a] = _mm512_mask_mov_epi64(g->dda.step[a], take, fresh.step[a]);
    g->region_step[a] = _mm512_mask_mullo_epi64(g->region_step[a], take, fresh.step[a], _mm512_set1_epi64(region_stride[a]));
    g->box_step[a] = _mm512_mask_mullo_epi64(g->box_step[a], take, fresh.step[a], _mm512_set1_epi64(box_stride[a]));
  }
  g->region_index = _mm512_mask_mov_epi64(
      g->region_index, take, raycast::internal::linearIndex8(fresh, job.region_lo, job.dims[0], job.dims[1]));
  // The box index is only read inside the box; outside it may be any value.
  g->box_index = _mm512_mask_mov_epi64(g->box_index, take,
                                       raycast::internal::linearIndex8(fresh, job.box_lo, job.box_dims[0], job.box_dims[1]));
  // Every voxel of the walk is visited, the end voxel included.
  g->left = _mm512_mask_mov_epi64(g->left, take, _mm512_add_epi64(steps, _mm512_set1_epi64(1)));
  g->bits = _mm512_mask_expandloadu_epi64(g->bits, take, job.ray_bits + *next);
  g->alive = static_cast<__mmask8>(g->alive | take);
  g->entered = static_cast<__mmask8>(g->entered & ~take);
  *next += have;
}

/// Keys inside the box's key range, per lane.
POSE_AVX512 __mmask8 inBox(const PostureWalkJob& job, const Lanes8& d, __mmask8 lanes) {
  for (int a = 0; a < 3; ++a) {
    lanes = _mm512_mask_cmpge_epi64_mask(lanes, d.cur[a], _mm512_set1_epi64(job.box_lo[a]));
    lanes = _mm512_mask_cmple_epi64_mask(lanes, d.cur[a], _mm512_set1_epi64(job.box_hi[a]));
  }
  return lanes;
}

/// One step of a group: visit the current voxels (reading codes only where needed), record
/// the counted (box voxel, mask) pairs at out + *n, advance. Returns the busy lanes (alive
/// with voxels left).
POSE_AVX512 __mmask8 step(const PostureWalkJob& job, Group* g, int64_t* out_voxels, int64_t* out_masks, size_t* n) {
  const __mmask8 walking = _mm512_cmpgt_epi64_mask(g->left, _mm512_setzero_si512());
  const __mmask8 safe = _mm512_test_epi64_mask(g->bits, _mm512_set1_epi64(static_cast<long long>(kSafeBit)));
  g->entered = static_cast<__mmask8>(g->entered | inBox(job, g->dda, walking));
  const __mmask8 reading = static_cast<__mmask8>(walking & (g->entered | ~safe));
  const __m256i code = _mm256_and_si256(
      _mm512_mask_i64gather_epi32(_mm256_setzero_si256(), reading, g->region_index,
                                  reinterpret_cast<const int*>(job.codes), 1),
      _mm256_set1_epi32(0xff));
  const __mmask8 live = static_cast<__mmask8>(reading & g->alive);
  const __mmask8 stop = _mm256_mask_cmpeq_epi32_mask(live, code, _mm256_set1_epi32(kStop));
  const __mmask8 count = _mm256_mask_cmpeq_epi32_mask(live, code, _mm256_set1_epi32(kCount));
  _mm512_storeu_si512(out_voxels + *n, _mm512_maskz_compress_epi64(count, g->box_index));
  _mm512_storeu_si512(out_masks + *n, _mm512_maskz_compress_epi64(count, g->bits));
  *n += static_cast<size_t>(__builtin_popcount(count));
  g->alive = static_cast<__mmask8>(g->alive & ~stop);
  __mmask8 moved[3];
  raycast::internal::advanceLanes8(&g->dda, walking, moved);
  for (int a = 0; a < 3; ++a) {
    g->region_index = _mm512_mask_add_epi64(g->region_index, moved[a], g->region_index, g->region_step[a]);
    g->box_index = _mm512_mask_add_epi64(g->box_index, moved[a], g->box_index, g->box_step[a]);
  }
  g->left = _mm512_mask_sub_epi64(g->left, walking, g->left, _mm512_set1_epi64(1));
  return static_cast<__mmask8>(g->alive & _mm512_cmpgt_epi64_mask(g->left, _mm512_setzero_si512()));
}

POSE_AVX512 __mmask8 busyLanes(const Group& g) {
  return static_cast<__mmask8>(g.alive & _mm512_cmpgt_epi64_mask(g.left, _mm512_setzero_si512()));
}

__attribute__((target("avx512f,avx512dq,avx512vl"))) void walkAll(const PostureWalkJob& job,
                                                                  std::vector<int64_t>* voxels,
                                                                  std::vector<int64_t>* masks) {
  // Two groups as plain locals (not an array), so that their state stays in registers.
  Group a, b;
  a.left = a.bits = a.region_index = a.box_index = _mm512_setzero_si512();
  b.left = b.bits = b.region_index = b.box_index = _mm512_setzero_si512();
  for (int k = 0; k < 3; ++k) a.region_step[k] = a.box_step[k] = b.region_step[k] = b.box_step[k] = _mm512_setzero_si512();
  size_t next = 0, n = 0;
  __mmask8 busy_a = 0, busy_b = 0;
  int64_t* out_voxels = voxels->data();
  int64_t* out_masks = masks->data();
  const size_t flush = voxels->size() - 16;
  for (;;) {
    // Refill once half a group is idle: a refill costs about as much as a few steps.
    if (next < job.num_rays) {
      if (__builtin_popcount(static_cast<unsigned>(busy_a)) <= 4) {
        refill(job, &next, busy_a, &a);
        busy_a = busyLanes(a);
      }
      if (__builtin_popcount(static_cast<unsigned>(busy_b)) <= 4) {
        refill(job, &next, busy_b, &b);
        busy_b = busyLanes(b);
      }
    }
    if ((busy_a | busy_b) == 0) break;
    busy_a = step(job, &a, out_voxels, out_masks, &n);
    busy_b = step(job, &b, out_voxels, out_masks, &n);
    if (n >= flush) {
      for (size_t k = 0; k < n; ++k) job.voxel_masks[out_voxels[k]] |= static_cast<uint32_t>(out_masks[k]);
      n = 0;
    }
  }
  for (size_t k = 0; k < n; ++k) job.voxel_masks[out_voxels[k]] |= static_cast<uint32_t>(out_masks[k]);
}

}  // namespace

void walkPostureRaysAvx512(const PostureWalkJob& job) {
  // The pair buffer: flushed every 4096 pairs; room for the 16 a step may add.
  std::vector<int64_t> voxels(4096 + 16), masks(4096 + 16);
  walkAll(job, &voxels, &masks);
}

}  // namespace pose::planning::internal
