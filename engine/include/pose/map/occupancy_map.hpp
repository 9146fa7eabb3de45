#pragma once
/// Block-sparse probabilistic occupancy map (OctoMap semantics, nvblox/Bonxai layout).
///
/// Voxels live in dense 8³ blocks held in a hash map keyed by block index, so the map is
/// unbounded and only observed space costs memory. Each voxel stores its occupancy log-odds
/// as 16-bit fixed point (kLogOddsScale units per log-odds unit) or kUnknownLogOdds.
///
/// Thread safety: const methods may run concurrently; any mutation needs exclusive access
/// (except applyUpdates on distinct blocks, see there).
#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <tsl/robin_map.h>

#include "pose/core/types.hpp"
#include "pose/map/block_summary.hpp"
#include "pose/map/voxel_key.hpp"

namespace pose::map {

enum class VoxelState : uint8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

/// Fixed-point log-odds: stored = round(log_odds * kLogOddsScale).
inline constexpr double kLogOddsScale = 4096.0;
/// Stored value of a voxel that was never observed.
inline constexpr int16_t kUnknownLogOdds = INT16_MIN;

/// Sensor model and resolution. Probabilities as in OctoMap (same defaults).
struct OccupancyMapOptions {
  double resolution_m = 0.1;          ///< voxel edge length
  double prob_hit = 0.7;              ///< P(occupied | endpoint in voxel)
  double prob_miss = 0.4;             ///< P(occupied | ray passed through voxel)
  double clamp_min = 0.1192;          ///< lower clamping probability
  double clamp_max = 0.971;           ///< upper clamping probability
  double occupancy_threshold = 0.5;   ///< occupied iff P >= threshold
};

/// Dense block of kVoxelsPerBlock voxels, x fastest (see voxelOffset()), with its summary
/// and generation. Readable by anyone; written only through OccupancyMap, which keeps the
/// summary exact and the generation current.
class OccupancyBlock {
 public:
  OccupancyBlock() { log_odds_.fill(kUnknownLogOdds); }
  /// Stored fixed-point log-odds per voxel (kUnknownLogOdds: never observed).
  const std::array<int16_t, kVoxelsPerBlock>& log_odds() const { return log_odds_; }
  /// Voxel counts per class, exact after every write.
  const BlockSummary& summary() const { return summary_; }
  /// Stamp of the last write that changed this block: unique in the process (never reused,
  /// also across maps), kept by copyFrom. Equal stamps mean equal contents, so a cache that
  /// recorded it knows the block is unchanged.
  uint64_t generation() const { return generation_; }

 private:
  friend class OccupancyMap;
  std::array<int16_t, kVoxelsPerBlock> log_odds_;
  BlockSummary summary_;
  uint64_t generation_ = 0;
};

/// Voxel counts per state.
struct StateCounts {
  size_t unknown = 0;
  size_t free = 0;
  size_t occupied = 0;
  size_t known() const { return free + occupied; }
  size_t total() const { return unknown + free + occupied; }
};

class OccupancyMap {
 public:
  /// Throws InvalidArgument naming the field when an option is out of range.
  explicit OccupancyMap(const OccupancyMapOptions& options = {});
  OccupancyMap(const OccupancyMap&) = delete;  // maps are large: copy explicitly
  OccupancyMap& operator=(const OccupancyMap&) = delete;
  OccupancyMap(OccupancyMap&&) noexcept = default;
  OccupancyMap& operator=(OccupancyMap&&) noexcept = default;
  ~OccupancyMap() = default;

  /// Deep copy of `other` (options and voxels) into this map.
  void copyFrom(const OccupancyMap& other);
  /// Removes every voxel; options are kept.
  void clear();

  const OccupancyMapOptions& options() const { return options_; }
  double resolution() const { return options_.resolution_m; }

  // --- Coordinates -------------------------------------------------------------------
  /// Key of the voxel containing p_W. Throws OutOfRange for non-finite or too distant points.
  VoxelKey keyOf(const Vector3d& p_W) const;
  /// Like keyOf but reports failure by returning false instead of throwing.
  bool tryKeyOf(const Vector3d& p_W, VoxelKey* key) const noexcept;
  /// Centre of a voxel in the world frame.
  Vector3d centerOf(const VoxelKey& key) const {
    return (key.cast<double>().array() + 0.5).matrix() * options_.resolution_m;
  }

  // --- Voxel access ------------------------------------------------------------------
  VoxelState state(const VoxelKey& key) const;
  /// Stored fixed-point log-odds, kUnknownLogOdds for a never observed voxel.
  int16_t rawLogOdds(const VoxelKey& key) const;
  /// Occupancy probability, or NaN for unknown.
  double probability(const VoxelKey& key) const;
  /// One hit (endpoint) or miss (pass-through) update, clamped. Throws OutOfRange.
  void update(const VoxelKey& key, bool hit);
  /// Sets the stored fixed-point value directly (tests, tools).
  void setRawLogOdds(const VoxelKey& key, int16_t value);

  /// State of a stored fixed-point value under this map's threshold.
  VoxelState stateOf(int16_t raw) const {
    if (raw == kUnknownLogOdds) return VoxelState::kUnknown;
    return raw >= threshold_q_ ? VoxelState::kOccupied : VoxelState::kFree;
  }
  /// New stored value after one hit/miss update of `raw` (OctoMap's updateNodeLogOdds).
  int16_t updatedValue(int16_t raw, bool hit) const {
    const int32_t base = raw == kUnknownLogOdds ? 0 : raw;
    int32_t v = base + (hit ? hit_q_ : miss_q_);
    v = v < clamp_min_q_ ? clamp_min_q_ : (v > clamp_max_q_ ? clamp_max_q_ : v);
    return static_cast<int16_t>(v);
  }
  /// Summary class of a stored value (kClampedFree: free and exactly at the lower clamp).
  VoxelClass classOf(int16_t raw) const {
    if (raw == kUnknownLogOdds) return VoxelClass::kUnknown;
    if (raw >= threshold_q_) return VoxelClass::kOccupied;
    return raw == clamp_min_q_ ? VoxelClass::kClampedFree : VoxelClass::kFree;
  }
  /// Summary of kVoxelsPerBlock stored values, counted from scratch.
  BlockSummary summarize(const int16_t* log_odds) const;
  /// Stored values at or above this are occupied.
  int16_t occupiedThresholdRaw() const { return threshold_q_; }

  // --- Blocks ------------------------------------------------------------------------
  /// Block at `index` or nullptr when it was never allocated.
  const OccupancyBlock* findBlock(const BlockIndex& index) const;
  /// Summary of the block at `index` (all unknown when it was never allocated).
  const BlockSummary& summaryOf(const BlockIndex& index) const {
    const OccupancyBlock* b = findBlock(index);
    return b ? b->summary() : kUnallocatedSummary;
  }
  /// Generation of the block at `index`, 0 when it was never allocated (a new block keeps 0
  /// until a voxel of it changes: it still holds what an absent block means, all unknown).
  uint64_t generationOf(const BlockIndex& index) const {
    const OccupancyBlock* b = findBlock(index);
    return b ? b->generation() : 0;
  }
  /// Block at `index`, allocated (all unknown) on first use. Pointers stay valid until clear().
  OccupancyBlock& getOrCreateBlock(const BlockIndex& index);

  /// What applyUpdates did to one block.
  struct BlockUpdateResult {
    int misses = 0;        ///< voxels given a miss
    int hits = 0;          ///< voxels given a hit
    bool changed = false;  ///< some stored value changed (then the block took `stamp`)
  };
  /// Batched update of one block, one code per voxel (voxelOffset order): 0 leaves the voxel
  /// alone, 1 applies a miss, any code with bit 1 (value 2) set applies a hit. The summary is
  /// recounted and the generation set to `stamp` if a value changed. Safe to call from
  /// several threads at once on distinct blocks (it touches nothing else of the map).
  BlockUpdateResult applyUpdates(OccupancyBlock& block, const uint8_t* codes, uint64_t stamp);
  /// Replaces a whole block's values (snapshot loading); allocates it if needed.
  void setBlock(const BlockIndex& index, const int16_t* log_odds);
  /// Starts a batch of writes: returns a fresh stamp for applyUpdates and records it as this
  /// map's last write.
  uint64_t beginWrite();
  /// Stamp of the last write (or clear) that changed this map; copyFrom copies it. Equal
  /// stamps mean equal contents (for maps of equal options).
  uint64_t lastWriteStamp() const { return last_write_stamp_; }
  /// Recounts every block's summary from its voxels and compares it with the kept one;
  /// returns "" when all agree, else a description of the first disagreement (tests).
  std::string checkSummaries() const;
  size_t numBlocks() const { return blocks_.size(); }
  size_t numAllocatedVoxels() const { return blocks_.size() * kVoxelsPerBlock; }
  /// Block indices in ascending packed order (deterministic, thread-count independent).
  std::vector<BlockIndex> sortedBlockIndices() const;
  /// Increments whenever a block is allocated or the map is cleared; lets readers cache misses.
  uint64_t allocationGeneration() const { return generation_; }
  /// Heap bytes held by blocks and the hash table.
  size_t memoryUsageBytes() const;

  // --- Queries -----------------------------------------------------------------------
  /// Counts the voxels whose centres lie inside box_W (bounds inclusive), by state.
  StateCounts countInBox(const AlignedBox3d& box_W) const;
  /// Calls fn(key, state) for every voxel whose centre lies inside box_W, unknown included,
  /// in ascending (z, y, x) order.
  template <typename Fn>
  void forEachVoxelInBox(const AlignedBox3d& box_W, Fn&& fn) const;
  /// Calls fn(key, raw_log_odds) for every observed voxel, blocks in sortedBlockIndices() order.
  template <typename Fn>
  void forEachKnownVoxel(Fn&& fn) const;
  /// Counts every observed voxel by state.
  StateCounts countAll() const;

  /// Inclusive key range of voxels whose centres lie inside box_W; false if empty.
  bool keyRangeOfBox(const AlignedBox3d& box_W, VoxelKey* min_key, VoxelKey* max_key) const;

  /// Read accessor that caches the last block, so walks along rays cost one hash lookup per
  /// block. A cached miss is trusted only while allocationGeneration() is unchanged.
  /// Not thread-safe; create one per thread.
  class ConstAccessor {
   public:
    explicit ConstAccessor(const OccupancyMap& map) : map_(&map) {}
    int16_t rawLogOdds(const VoxelKey& key) {
      const OccupancyBlock* block = lookup(key);
      return block ? block->log_odds()[voxelOffset(key)] : kUnknownLogOdds;
    }
    VoxelState state(const VoxelKey& key) { return map_->stateOf(rawLogOdds(key)); }

    /// Block holding `key`, nullptr when unallocated.
    const OccupancyBlock* block(const VoxelKey& key) { return lookup(key); }

   private:
    const OccupancyBlock* lookup(const VoxelKey& key);
    const OccupancyMap* map_;
    uint64_t cached_packed_ = ~uint64_t{0};
    uint64_t cached_generation_ = ~uint64_t{0};
    const OccupancyBlock* cached_block_ = nullptr;
  };

  /// Write accessor: caches the last block it found or created; never caches a miss, so a
  /// read miss followed by a write to the same block is always correct. Invalid after the
  /// map is cleared or moved. Not thread-safe.
  class Accessor {
   public:
    explicit Accessor(OccupancyMap& map) : map_(&map) {}
    /// Block of `key`, allocated if needed.
    OccupancyBlock& block(const VoxelKey& key);
    /// One hit or miss (summary and generation kept, like OccupancyMap::update).
    void update(const VoxelKey& key, bool hit) {
      OccupancyBlock& b = block(key);
      const int offset = voxelOffset(key);
      map_->setVoxel(b, offset, map_->updatedValue(b.log_odds_[offset], hit));
    }
    int16_t rawLogOdds(const VoxelKey& key);

   private:
    OccupancyMap* map_;
    uint64_t cached_packed_ = ~uint64_t{0};
    OccupancyBlock* cached_block_ = nullptr;
  };

 private:
  using BlockTable = tsl::robin_map<uint64_t, std::unique_ptr<OccupancyBlock>, PackedBlockHash>;
  /// Writes one voxel, keeping the block's summary and generation (and this map's stamp).
  void setVoxel(OccupancyBlock& block, int offset, int16_t value);

  OccupancyMapOptions options_;
  double inv_resolution_ = 10.0;
  int16_t hit_q_ = 0, miss_q_ = 0, clamp_min_q_ = 0, clamp_max_q_ = 0, threshold_q_ = 0;
  BlockTable blocks_;
  uint64_t generation_ = 0;
  uint64_t last_write_stamp_ = 0;
};

/// Validates options; throws InvalidArgument naming the first bad field.
void validate(const OccupancyMapOptions& options);
/// Probability → fixed-point log-odds (saturating to the int16 range minus the sentinel).
int16_t quantizeLogOdds(double probability);

}  // namespace pose::map

#include "pose/map/internal/impl/occupancy_map_impl.hpp"
