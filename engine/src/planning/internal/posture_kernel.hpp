#pragma once
// The walk of the posture grid's rays (POSE eq. 4): every lattice direction towards the
// inflated box is walked once from the sensor over a dense copy of the region's voxels,
// and each unknown box voxel it reaches before an occupied one gets the ray's posture mask
// (bit p: the ray lies in posture p's band) ORed in; G(p) is then the number of box voxels
// with bit p. The same voxels as walking the map ray by ray (posture.cpp keeps that walk as
// the reference), in three implementations with identical results: scalar (RayWalker,
// crossing blocks with nothing to count or stop at) and 8- / 16-lane AVX2 / AVX-512.
// Plain arrays only (the SIMD units must not instantiate inline code of baseline units).
#include <cstddef>
#include <cstdint>

namespace pose::planning::internal {

/// Voxel codes of the region grid.
inline constexpr uint8_t kPass = 0;   ///< free, or unknown outside the box
inline constexpr uint8_t kCount = 1;  ///< unknown inside the box
inline constexpr uint8_t kStop = 2;   ///< occupied
/// Bit of PostureWalkJob::ray_bits: the ray cannot be stopped before it enters the box.
inline constexpr uint64_t kSafeBit = uint64_t{1} << 32;

/// One query's rays over its region, all coordinates in voxel units (metres / resolution,
/// the products RayWalker forms).
struct PostureWalkJob {
  double origin[3] = {0, 0, 0};
  const double* end_x = nullptr;  ///< where each ray leaves the box (or reaches ρ_max)
  const double* end_y = nullptr;
  const double* end_z = nullptr;
  /// Per ray: the posture bits (low 32; ≤ 32 postures) and kSafeBit when no occupied voxel
  /// outside the box can lie on the ray's way to the box (it need not read voxels there).
  const uint64_t* ray_bits = nullptr;
  size_t num_rays = 0;
  int32_t region_lo[3] = {0, 0, 0};  ///< first key of the region (a block corner)
  int32_t dims[3] = {0, 0, 0};       ///< region extent in voxels (whole blocks)
  const uint8_t* codes = nullptr;    ///< per region voxel, x fastest; 3 bytes of padding after
  const uint8_t* pass_blocks = nullptr;  ///< per region block: 1 when all its codes are kPass
  int32_t box_lo[3] = {0, 0, 0};     ///< the box's key range
  int32_t box_hi[3] = {0, 0, 0};
  int32_t box_dims[3] = {0, 0, 0};
  uint32_t* voxel_masks = nullptr;   ///< per box voxel, x fastest
};

void walkPostureRaysScalar(const PostureWalkJob& job);
void walkPostureRaysAvx2(const PostureWalkJob& job);
void walkPostureRaysAvx512(const PostureWalkJob& job);

}  // namespace pose::planning::internal
