#include "pose/map/occupancy_map.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <sstream>

#include "pose/core/error.hpp"

namespace pose::map {
namespace {

double logit(double p) { return std::log(p / (1.0 - p)); }

/// Block generations come from one process-wide counter, so a stamp is never reused, also
/// across maps (a copy keeps its source's stamps, which then still mean the same contents).
std::atomic<uint64_t> g_next_stamp{1};
uint64_t nextStamp() { return g_next_stamp.fetch_add(1, std::memory_order_relaxed); }

void requireProbability(double p, const char* field) {
  requireArgument(std::isfinite(p) && p > 0.0 && p < 1.0, "OccupancyMapOptions", field, p,
                  "must lie in (0, 1)");
}

}  // namespace

void validate(const OccupancyMapOptions& o) {
  requireArgument(std::isfinite(o.resolution_m) && o.resolution_m > 0.0, "OccupancyMapOptions",
                  "resolution_m", o.resolution_m, "must be finite and > 0");
  requireArgument(o.resolution_m >= 1e-3 && o.resolution_m <= 100.0, "OccupancyMapOptions",
                  "resolution_m", o.resolution_m, "must lie in [0.001, 100] m");
  requireProbability(o.prob_hit, "prob_hit");
  requireProbability(o.prob_miss, "prob_miss");
  requireProbability(o.clamp_min, "clamp_min");
  requireProbability(o.clamp_max, "clamp_max");
  requireProbability(o.occupancy_threshold, "occupancy_threshold");
  requireArgument(o.prob_hit > 0.5, "OccupancyMapOptions", "prob_hit", o.prob_hit,
                  "must be > 0.5 (a hit raises occupancy)");
  requireArgument(o.prob_miss < 0.5, "OccupancyMapOptions", "prob_miss", o.prob_miss,
                  "must be < 0.5 (a miss lowers occupancy)");
  requireArgument(o.clamp_min < o.clamp_max, "OccupancyMapOptions", "clamp_min", o.clamp_min,
                  "must be < clamp_max");
  // int16 fixed point at kLogOddsScale: |log-odds| must stay below 32767 / 4096 ≈ 8.
  const double kMaxAbsLogOdds = 7.9;
  requireArgument(std::abs(logit(o.clamp_max)) <= kMaxAbsLogOdds, "OccupancyMapOptions",
                  "clamp_max", o.clamp_max, "log-odds must be within ±7.9 (P <= 0.9996)");
  requireArgument(std::abs(logit(o.clamp_min)) <= kMaxAbsLogOdds, "OccupancyMapOptions",
                  "clamp_min", o.clamp_min, "log-odds must be within ±7.9 (P >= 0.0004)");
}

int16_t quantizeLogOdds(double probability) {
  const double q = std::round(logit(probability) * kLogOddsScale);
  constexpr double kLo = std::numeric_limits<int16_t>::min() + 1;  // keep the sentinel free
  constexpr double kHi = std::numeric_limits<int16_t>::max();
  return static_cast<int16_t>(std::clamp(q, kLo, kHi));
}

OccupancyMap::OccupancyMap(const OccupancyMapOptions& options) : options_(options) {
  validate(options_);
  inv_resolution_ = 1.0 / options_.resolution_m;
  hit_q_ = quantizeLogOdds(options_.prob_hit);
  miss_q_ = quantizeLogOdds(options_.prob_miss);
  clamp_min_q_ = quantizeLogOdds(options_.clamp_min);
  clamp_max_q_ = quantizeLogOdds(options_.clamp_max);
  threshold_q_ = quantizeLogOdds(options_.occupancy_threshold);
}

void OccupancyMap::copyFrom(const OccupancyMap& other) {
  if (this == &other) return;
  options_ = other.options_;
  inv_resolution_ = other.inv_resolution_;
  hit_q_ = other.hit_q_;
  miss_q_ = other.miss_q_;
  clamp_min_q_ = other.clamp_min_q_;
  clamp_max_q_ = other.clamp_max_q_;
  threshold_q_ = other.threshold_q_;
  blocks_.clear();
  blocks_.reserve(other.blocks_.size());
  for (const auto& [packed, block] : other.blocks_) {
    blocks_.emplace(packed, std::make_unique<OccupancyBlock>(*block));
  }
  ++generation_;
  last_write_stamp_ = other.last_write_stamp_;
}

void OccupancyMap::clear() {
  blocks_.clear();
  ++generation_;
  last_write_stamp_ = nextStamp();
}

uint64_t OccupancyMap::beginWrite() {
  last_write_stamp_ = nextStamp();
  return last_write_stamp_;
}

BlockSummary OccupancyMap::summarize(const int16_t* log_odds) const {
  // Branch-free counts (vectorised by the compiler); free is what is left.
  int unknown = 0, occupied = 0, clamped = 0;
  const int16_t thr = threshold_q_, cmin = clamp_min_q_;
  for (int i = 0; i < kVoxelsPerBlock; ++i) {
    const int16_t v = log_odds[i];
    unknown += v == kUnknownLogOdds;
    occupied += v >= thr;
    clamped += (v == cmin) & (v < thr);
  }
  BlockSummary s;
  s.unknown = static_cast<uint16_t>(unknown);
  s.occupied = static_cast<uint16_t>(occupied);
  s.clamped_free = static_cast<uint16_t>(clamped);
  s.free = static_cast<uint16_t>(kVoxelsPerBlock - unknown - occupied - clamped);
  return s;
}

void OccupancyMap::setVoxel(OccupancyBlock& block, int offset, int16_t value) {
  int16_t& v = block.log_odds_[static_cast<size_t>(offset)];
  if (v == value) return;
  block.summary_.add(classOf(v), -1);
  block.summary_.add(classOf(value), 1);
  v = value;
  block.generation_ = beginWrite();
}

OccupancyMap::BlockUpdateResult OccupancyMap::applyUpdates(OccupancyBlock& block, const uint8_t* codes,
                                                           uint64_t stamp) {
  BlockUpdateResult r;
  int changed = 0;
  auto& v = block.log_odds_;
  for (int i = 0; i < kVoxelsPerBlock; ++i) {
    const uint8_t c = codes[i];
    if (c == 0) continue;
    const bool hit = (c & 2) != 0;
    const int16_t nv = updatedValue(v[static_cast<size_t>(i)], hit);
    changed |= nv != v[static_cast<size_t>(i)];
    v[static_cast<size_t>(i)] = nv;
    (hit ? r.hits : r.misses) += 1;
  }
  r.changed = changed != 0;
  if (r.changed) {
    block.summary_ = summarize(v.data());
    block.generation_ = stamp;
  }
  return r;
}

void OccupancyMap::setBlock(const BlockIndex& index, const int16_t* log_odds) {
  OccupancyBlock& block = getOrCreateBlock(index);
  std::copy(log_odds, log_odds + kVoxelsPerBlock, block.log_odds_.begin());
  block.summary_ = summarize(block.log_odds_.data());
  block.generation_ = beginWrite();
}

std::string OccupancyMap::checkSummaries() const {
  for (const BlockIndex& index : sortedBlockIndices()) {
    const OccupancyBlock& b = *findBlock(index);
    const BlockSummary kept = b.summary(), counted = summarize(b.log_odds().data());
    if (kept == counted) continue;
    std::ostringstream os;
    os << "block (" << index.x() << ", " << index.y() << ", " << index.z() << "): kept summary unknown/free/"
       << "clamped/occupied = " << kept.unknown << "/" << kept.free << "/" << kept.clamped_free << "/"
       << kept.occupied << ", voxels give " << counted.unknown << "/" << counted.free << "/"
       << counted.clamped_free << "/" << counted.occupied;
    return os.str();
  }
  return "";
}

bool OccupancyMap::tryKeyOf(const Vector3d& p_W, VoxelKey* key) const noexcept {
  const Vector3d scaled = p_W * inv_resolution_;
  constexpr double kLimit = static_cast<double>(kMaxKeyAbs);
  for (int i = 0; i < 3; ++i) {
    const double f = std::floor(scaled[i]);
    if (!(f >= -kLimit && f < kLimit)) return false;  // also rejects NaN
    (*key)[i] = static_cast<int>(f);
  }
  return true;
}

VoxelKey OccupancyMap::keyOf(const Vector3d& p_W) const {
  VoxelKey key;
  if (!tryKeyOf(p_W, &key)) {
    std::ostringstream os;
    os << "OccupancyMap::keyOf: point (" << p_W.x() << ", " << p_W.y() << ", " << p_W.z()
       << ") m is not finite or lies beyond the key range of ±" << kMaxKeyAbs << " voxels ("
       << kMaxKeyAbs * options_.resolution_m << " m at " << options_.resolution_m << " m)";
    throw OutOfRange(os.str());
  }
  return key;
}

const OccupancyBlock* OccupancyMap::findBlock(const BlockIndex& index) const {
  const auto it = blocks_.find(packBlock(index));
  return it == blocks_.end() ? nullptr : it->second.get();
}

OccupancyBlock& OccupancyMap::getOrCreateBlock(const BlockIndex& index) {
  auto [it, inserted] = blocks_.try_emplace(packBlock(index));
  if (inserted) {
    it.value() = std::make_unique<OccupancyBlock>();
    ++generation_;
  }
  return *it->second;
}

namespace {
void requireKeyInRange(const VoxelKey& key, const char* what) {
  if (keyInRange(key)) return;
  std::ostringstream os;
  os << what << ": voxel key (" << key.x() << ", " << key.y() << ", " << key.z()
     << ") lies outside [-" << kMaxKeyAbs << ", " << kMaxKeyAbs << ")";
  throw OutOfRange(os.str());
}
}  // namespace

int16_t OccupancyMap::rawLogOdds(const VoxelKey& key) const {
  if (!keyInRange(key)) return kUnknownLogOdds;
  const OccupancyBlock* block = findBlock(blockOf(key));
  return block ? block->log_odds()[voxelOffset(key)] : kUnknownLogOdds;
}

VoxelState OccupancyMap::state(const VoxelKey& key) const { return stateOf(rawLogOdds(key)); }

double OccupancyMap::probability(const VoxelKey& key) const {
  const int16_t raw = rawLogOdds(key);
  if (raw == kUnknownLogOdds) return std::numeric_limits<double>::quiet_NaN();
  return 1.0 / (1.0 + std::exp(-static_cast<double>(raw) / kLogOddsScale));
}

void OccupancyMap::update(const VoxelKey& key, bool hit) {
  requireKeyInRange(key, "OccupancyMap::update");
  OccupancyBlock& block = getOrCreateBlock(blockOf(key));
  const int offset = voxelOffset(key);
  setVoxel(block, offset, updatedValue(block.log_odds_[static_cast<size_t>(offset)], hit));
}

void OccupancyMap::setRawLogOdds(const VoxelKey& key, int16_t value) {
  requireKeyInRange(key, "OccupancyMap::setRawLogOdds");
  setVoxel(getOrCreateBlock(blockOf(key)), voxelOffset(key), value);
}

std::vector<BlockIndex> OccupancyMap::sortedBlockIndices() const {
  std::vector<uint64_t> packed;
  packed.reserve(blocks_.size());
  for (const auto& entry : blocks_) packed.push_back(entry.first);
  std::sort(packed.begin(), packed.end());
  std::vector<BlockIndex> out;
  out.reserve(packed.size());
  for (uint64_t p : packed) out.push_back(unpackBlock(p));
  return out;
}

size_t OccupancyMap::memoryUsageBytes() const {
  // Each bucket of tsl::robin_map holds the key, the value and a distance/hash word.
  constexpr size_t kBucketBytes = sizeof(uint64_t) + sizeof(std::unique_ptr<OccupancyBlock>) + 8;
  return blocks_.size() * sizeof(OccupancyBlock) + blocks_.bucket_count() * kBucketBytes;
}

bool OccupancyMap::keyRangeOfBox(const AlignedBox3d& box_W, VoxelKey* min_key,
                                 VoxelKey* max_key) const {
  if (box_W.isEmpty()) return false;
  constexpr double kLimit = static_cast<double>(kMaxKeyAbs);
  for (int i = 0; i < 3; ++i) {
    // Voxel k has centre (k + 0.5)·res; it is inside iff min <= centre <= max.
    double lo = std::ceil(box_W.min()[i] * inv_resolution_ - 0.5);
    double hi = std::floor(box_W.max()[i] * inv_resolution_ - 0.5);
    if (!std::isfinite(lo) || !std::isfinite(hi)) {
      throw InvalidArgument("OccupancyMap box query: box bounds must be finite");
    }
    lo = std::max(lo, -kLimit);
    hi = std::min(hi, kLimit - 1);
    if (lo > hi) return false;
    (*min_key)[i] = static_cast<int>(lo);
    (*max_key)[i] = static_cast<int>(hi);
  }
  return true;
}

StateCounts OccupancyMap::countInBox(const AlignedBox3d& box_W) const {
  StateCounts counts;
  VoxelKey lo, hi;
  if (!keyRangeOfBox(box_W, &lo, &hi)) return counts;
  const BlockIndex block_lo = blockOf(lo), block_hi = blockOf(hi);
  BlockIndex b;
  for (b.z() = block_lo.z(); b.z() <= block_hi.z(); ++b.z()) {
    for (b.y() = block_lo.y(); b.y() <= block_hi.y(); ++b.y()) {
      for (b.x() = block_lo.x(); b.x() <= block_hi.x(); ++b.x()) {
        // Key range of this block clipped to the query.
        const VoxelKey first = (b * kBlockSize).cwiseMax(lo);
        const VoxelKey last = ((b.array() + 1) * kBlockSize - 1).matrix().cwiseMin(hi);
        const OccupancyBlock* block = findBlock(b);
        if (block == nullptr) {
          const Vector3i extent = last - first + Vector3i::Ones();
          counts.unknown += static_cast<size_t>(extent.x()) * extent.y() * extent.z();
          continue;
        }
        VoxelKey k;
        for (k.z() = first.z(); k.z() <= last.z(); ++k.z())
          for (k.y() = first.y(); k.y() <= last.y(); ++k.y())
            for (k.x() = first.x(); k.x() <= last.x(); ++k.x()) {
              switch (stateOf(block->log_odds()[voxelOffset(k)])) {
                case VoxelState::kUnknown: ++counts.unknown; break;
                case VoxelState::kFree: ++counts.free; break;
                case VoxelState::kOccupied: ++counts.occupied; break;
              }
            }
      }
    }
  }
  return counts;
}

StateCounts OccupancyMap::countAll() const {
  StateCounts counts;
  for (const auto& entry : blocks_) {
    for (int16_t v : entry.second->log_odds()) {
      switch (stateOf(v)) {
        case VoxelState::kUnknown: break;  // unallocated space is unbounded: not counted
        case VoxelState::kFree: ++counts.free; break;
        case VoxelState::kOccupied: ++counts.occupied; break;
      }
    }
  }
  return counts;
}

const OccupancyBlock* OccupancyMap::ConstAccessor::lookup(const VoxelKey& key) {
  const uint64_t packed = packBlock(blockOf(key));
  if (packed == cached_packed_ && cached_generation_ == map_->generation_) return cached_block_;
  const auto it = map_->blocks_.find(packed);
  cached_block_ = it == map_->blocks_.end() ? nullptr : it->second.get();
  cached_packed_ = packed;
  cached_generation_ = map_->generation_;
  return cached_block_;
}

OccupancyBlock& OccupancyMap::Accessor::block(const VoxelKey& key) {
  const uint64_t packed = packBlock(blockOf(key));
  if (packed == cached_packed_ && cached_block_ != nullptr) return *cached_block_;
  cached_block_ = &map_->getOrCreateBlock(blockOf(key));
  cached_packed_ = packed;
  return *cached_block_;
}

int16_t OccupancyMap::Accessor::rawLogOdds(const VoxelKey& key) {
  const uint64_t packed = packBlock(blockOf(key));
  if (packed == cached_packed_ && cached_block_ != nullptr) {
    return cached_block_->log_odds()[voxelOffset(key)];
  }
  // A miss is not cached (see class comment).
  const auto it = map_->blocks_.find(packed);
  if (it == map_->blocks_.end()) return kUnknownLogOdds;
  OccupancyBlock* found = it->second.get();
  cached_block_ = found;
  cached_packed_ = packed;
  return found->log_odds()[voxelOffset(key)];
}

}  // namespace pose::map
