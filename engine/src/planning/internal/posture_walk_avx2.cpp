// The posture rays' walk on AVX2: 8 lanes of the lockstep RayWalker (two groups of 4) over
// the region's voxel codes. Each lane visits the voxels RayWalker visits, so the box voxel
// masks equal the scalar walk's. The rays come sorted by length, so a group's lanes finish
// close together; a safe ray reads no voxel before it enters the box. Called only when the
// CPU has AVX2.
#include "internal/posture_kernel.hpp"
#include "raycast/internal/lockstep_dda_avx2.hpp"

namespace pose::planning::internal {
namespace {

using raycast::internal::Lanes4;

struct Group {
  Lanes4 dda;
  __m256i left;     ///< voxels still to visit (0: idle)
  __m256i safe;     ///< all ones: the ray cannot stop before the box
  __m256i entered;  ///< all ones: the lane has reached the box's key range
  uint32_t masks[4];
};

POSE_AVX2 __m256i inBox(const PostureWalkJob& job, const Lanes4& d) {
  __m256i in = _mm256_set1_epi64x(-1);
  for (int a = 0; a < 3; ++a) {
    const __m256i below = _mm256_cmpgt_epi64(_mm256_set1_epi64x(job.box_lo[a]), d.cur[a]);
    const __m256i above = _mm256_cmpgt_epi64(d.cur[a], _mm256_set1_epi64x(job.box_hi[a]));
    in = _mm256_andnot_si256(_mm256_or_si256(below, above), in);
  }
  return in;
}

/// One step of a group; returns whether any lane was busy.
POSE_AVX2 bool step(const PostureWalkJob& job, Group* g) {
  const __m256i active = _mm256_cmpgt_epi64(g->left, _mm256_setzero_si256());
  if (_mm256_testz_si256(active, active)) return false;
  g->entered = _mm256_or_si256(g->entered, _mm256_and_si256(inBox(job, g->dda), active));
  const __m256i reading = _mm256_and_si256(active, _mm256_or_si256(g->entered, _mm256_xor_si256(g->safe, _mm256_set1_epi64x(-1))));
  __m256i stop = _mm256_setzero_si256();
  if (!_mm256_testz_si256(reading, reading)) {
    const __m256i idx = raycast::internal::linearIndex4(g->dda, job.region_lo, job.dims[0], job.dims[1]);
    const __m128i reading32 = raycast::internal::low32x4(reading);
    const __m128i code = _mm_and_si128(
        _mm256_mask_i64gather_epi32(_mm_setzero_si128(), reinterpret_cast<const int*>(job.codes), idx, reading32, 1),
        _mm_set1_epi32(0xff));
    stop = _mm256_cvtepi32_epi64(_mm_and_si128(reading32, _mm_cmpeq_epi32(code, _mm_set1_epi32(kStop))));
    int count = _mm_movemask_ps(_mm_castsi128_ps(_mm_and_si128(reading32, _mm_cmpeq_epi32(code, _mm_set1_epi32(kCount)))));
    if (count != 0) {
      alignas(32) int64_t box_index[4];
      _mm256_store_si256(reinterpret_cast<__m256i*>(box_index),
                         raycast::internal::linearIndex4(g->dda, job.box_lo, job.box_dims[0], job.box_dims[1]));
      while (count != 0) {
        const int j = __builtin_ctz(static_cast<unsigned>(count));
        count &= count - 1;
        job.voxel_masks[box_index[j]] |= g->masks[j];
      }
    }
  }
  const __m256i go = _mm256_andnot_si256(stop, active);
  g->left = _mm256_and_si256(_mm256_add_epi64(g->left, go), go);  // go lanes count down; stopped ones: 0
  raycast::internal::advanceLanes4(&g->dda, go);
  return true;
}

POSE_AVX2 void initGroup(const PostureWalkJob& job, const double* const ends[3], size_t i, Group* g) {
  const size_t n = job.num_rays;
  alignas(32) int64_t valid[4], safe[4];
  for (size_t j = 0; j < 4; ++j) {
    const bool ray = i + j < n;
    valid[j] = ray ? -1 : 0;
    safe[j] = ray && (job.ray_bits[i + j] & kSafeBit) != 0 ? -1 : 0;
    g->masks[j] = ray ? static_cast<uint32_t>(job.ray_bits[i + j]) : 0;
  }
  // Every voxel of the walk is visited, the end voxel included; idle lanes visit nothing.
  g->left = _mm256_and_si256(_mm256_add_epi64(raycast::internal::initLanes4(job.origin, ends, i, n, &g->dda),
                                              _mm256_set1_epi64x(1)),
                             _mm256_load_si256(reinterpret_cast<const __m256i*>(valid)));
  g->safe = _mm256_load_si256(reinterpret_cast<const __m256i*>(safe));
  g->entered = _mm256_setzero_si256();
}

__attribute__((target("avx2"))) void walkGroups(const PostureWalkJob& job) {
  const double* const ends[3] = {job.end_x, job.end_y, job.end_z};
  for (size_t i = 0; i < job.num_rays; i += 8) {
    Group a, b;
    initGroup(job, ends, i, &a);
    initGroup(job, ends, i + 4, &b);
    while (static_cast<int>(step(job, &a)) | static_cast<int>(step(job, &b))) {
    }
  }
}

}  // namespace

void walkPostureRaysAvx2(const PostureWalkJob& job) { walkGroups(job); }

}  // namespace pose::planning::internal
