// The scalar free-space pass: RayWalker per ray, crossing clamped blocks with skipBlock.
#include <atomic>

#include "pose/raycast/internal/free_space_kernels.hpp"

namespace pose::raycast::internal {
namespace {

template <bool kAtomic>
void markRange(const FreeSpaceJob& job, size_t begin, size_t end) {
  const Vector3d origin(job.origin[0], job.origin[1], job.origin[2]);
  const map::BlockIndex window_block(job.window_key[0] >> map::kBlockSizeLog2, job.window_key[1] >> map::kBlockSizeLog2,
                                     job.window_key[2] >> map::kBlockSizeLog2);
  auto local = [&](const map::BlockIndex& b) {
    const map::BlockIndex l = b - window_block;
    return static_cast<uint32_t>((l.z() * job.blocks_y + l.y()) * job.blocks_x + l.x());
  };
  for (size_t i = begin; i < end; ++i) {
    // Voxel units already: the walker's products with 1.0 are exact.
    RayWalker walker(origin, Vector3d(job.end_x[i], job.end_y[i], job.end_z[i]), 1.0);
    walkFreeSpace(
        walker, [&](const map::BlockIndex& b) { return job.bases[local(b)] == job.sink; },
        [&](const map::VoxelKey& k) POSE_ALWAYS_INLINE_LAMBDA {
          const uint32_t lb = local(map::blockOf(k));
          uint8_t* m = job.marks + job.bases[lb] + static_cast<uint32_t>(map::voxelOffset(k));
          if constexpr (kAtomic) {
            std::atomic_ref<uint8_t>(*m).store(1, std::memory_order_relaxed);
          } else {
            *m = 1;
          }
        });
  }
}

}  // namespace

void markFreeSpaceScalar(const FreeSpaceJob& job, size_t begin, size_t end, bool atomic) {
  if (atomic) {
    markRange<true>(job, begin, end);
  } else {
    markRange<false>(job, begin, end);
  }
}

}  // namespace pose::raycast::internal
