#pragma once
/// Batched insertion of range scans into an OccupancyMap (OctoMap's insertPointCloud
/// semantics): every ray clears the voxels it passes through and marks its endpoint voxel
/// occupied; a ray longer than max_range is cut there and only clears free space. Per scan
/// the free and occupied voxel sets are collected first, occupied wins, then each voxel is
/// updated once. The parallel run gives exactly the serial result.
///
/// Cost: one DDA walk per ray plus one byte mark per voxel step; hash lookups only once
/// per touched block per scan. A map block whose voxels are all at the lower clamp is
/// crossed without marking (a miss there changes nothing, the saving OctoMap relies on);
/// endpoints in it are still hits. The free-space walk runs on the SIMD path simdPath()
/// picks (POSE_SIMD forces one); every path gives the same map, bit for bit.
#include <cstddef>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "pose/map/occupancy_map.hpp"

namespace pose::raycast {

struct ScanInsertOptions {
  /// Rays are cut at this range (metres); must be > 0, may be +infinity.
  double max_range_m = 8.0;
  /// Spread rays over oneTBB worker threads.
  bool parallel = true;
  /// Scans whose voxel extent (box of the origin and all ray ends, in whole blocks) fits in
  /// this many voxels are marked in a dense scratch window (1 byte per voxel, kept between
  /// scans); larger ones, e.g. long-range outdoor scans, in a sparse block hash. Both give
  /// the same map; 0 forces the sparse path.
  size_t dense_window_max_voxels = size_t{1} << 26;
};

/// What one insertion did. Points are never silently dropped: each lands in one count.
struct ScanInsertStats {
  size_t points_total = 0;        ///< points passed in
  size_t points_endpoint = 0;     ///< within range: endpoint marked occupied
  size_t points_truncated = 0;    ///< beyond max_range: cut, free space only
  size_t points_non_finite = 0;   ///< NaN/inf coordinates: skipped
  size_t points_out_of_range = 0; ///< finite but beyond the key range: skipped
  size_t voxels_free = 0;         ///< voxels updated with a miss (none in clamped blocks)
  size_t voxels_occupied = 0;     ///< voxels updated with a hit
  size_t blocks_touched = 0;      ///< map blocks updated (lastTouchedBlocks().size())
};

/// Owns its options and scratch buffers; reuse one instance across scans.
/// Not thread-safe (it parallelises internally).
class ScanInserter {
 public:
  explicit ScanInserter(const ScanInsertOptions& options = {});
  ~ScanInserter();
  ScanInserter(ScanInserter&&) noexcept;
  ScanInserter& operator=(ScanInserter&&) noexcept;

  const ScanInsertOptions& options() const { return options_; }

  /// Inserts one scan taken from origin_W; points_W are world-frame endpoints (metres).
  /// Throws InvalidArgument for an empty scan or a non-finite origin, OutOfRange for an
  /// origin beyond the key range. The map is untouched when it throws.
  ScanInsertStats insert(const Vector3d& origin_W, std::span<const Vector3f> points_W,
                         map::OccupancyMap* map);

  /// Packed indices (map::packBlock) of the blocks the last insert() updated, ascending:
  /// lets incremental consumers (coverage, frontiers) look only at what changed. A clamped
  /// block the scan only crossed is not among them (it did not change).
  const std::vector<uint64_t>& lastTouchedBlocks() const { return last_touched_; }

 private:
  struct Scratch;
  // The passes of insert(): 0 classifies the rays and bounds their keys; 1 marks free and
  // occupied voxels (dense window or sparse block hash; the map is read only); 2 applies
  // one update per marked voxel, blocks in ascending packed order.
  ScanInsertStats classifyRays(const Vector3d& origin_W, const map::VoxelKey& origin_key,
                               std::span<const Vector3f> points_W, const map::OccupancyMap& map);
  bool markDense(const Vector3d& origin_W, const map::OccupancyMap& map, int simd_path);
  void markSparse(const Vector3d& origin_W, const map::OccupancyMap& map);
  void applyMarks(bool dense, map::OccupancyMap* map, ScanInsertStats* stats);
  ScanInsertOptions options_;
  std::unique_ptr<Scratch> scratch_;
  std::vector<uint64_t> last_touched_;
};

}  // namespace pose::raycast
