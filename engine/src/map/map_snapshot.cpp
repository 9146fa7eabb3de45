#include "pose/map/map_snapshot.hpp"

#include <zlib.h>

#include <array>
#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "pose/core/byte_io.hpp"
#include "pose/core/error.hpp"
#include "pose/core/file_io.hpp"

namespace pose::map {
namespace {

constexpr std::array<char, 8> kMagic = {'P', 'O', 'S', 'E', 'O', 'M', 'A', 'P'};
constexpr size_t kBlockRecordBytes = 3 * sizeof(int32_t) + kVoxelsPerBlock * sizeof(int16_t);

uint32_t crcOf(const char* data, size_t n) {
  return static_cast<uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(data), static_cast<uInt>(n)));
}

}  // namespace

std::string encodeSnapshot(const OccupancyMap& map) {
  ByteWriter w;
  w.putBytes(kMagic.data(), kMagic.size());
  w.put(kSnapshotVersion);
  const OccupancyMapOptions& o = map.options();
  for (double v : {o.resolution_m, o.prob_hit, o.prob_miss, o.clamp_min, o.clamp_max,
                   o.occupancy_threshold}) {
    w.put(v);
  }
  const std::vector<BlockIndex> indices = map.sortedBlockIndices();
  w.put(static_cast<uint64_t>(indices.size()));
  for (const BlockIndex& index : indices) {
    w.put(static_cast<int32_t>(index.x()));
    w.put(static_cast<int32_t>(index.y()));
    w.put(static_cast<int32_t>(index.z()));
    w.putBytes(map.findBlock(index)->log_odds().data(), kVoxelsPerBlock * sizeof(int16_t));
  }
  const uint32_t crc = crcOf(w.bytes().data() + kMagic.size(), w.bytes().size() - kMagic.size());
  w.put(crc);
  return w.take();
}

void saveSnapshot(const OccupancyMap& map, const std::filesystem::path& path) {
  const std::string bytes = encodeSnapshot(map);
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError("cannot open '" + tmp.string() + "' for writing");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out) throw IoError("write failed for '" + tmp.string() + "'");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw IoError("cannot rename '" + tmp.string() + "' to '" + path.string() + "': " +
                        ec.message());
}

OccupancyMap loadSnapshot(const std::filesystem::path& path) {
  return decodeSnapshot(readWholeFile(path, "map snapshot", kMaxBinaryFileBytes), path.string());
}

OccupancyMap decodeSnapshot(std::string_view bytes, const std::string& file) {
  if (bytes.size() < kMagic.size() ||
      std::memcmp(bytes.data(), kMagic.data(), kMagic.size()) != 0) {
    throw FormatError("'" + file + "' is not a POSE map snapshot (bad magic)");
  }
  ByteReader r(bytes, kMagic.size(), "map snapshot '" + file + "'");
  const auto version = r.get<uint32_t>("version");
  if (version != kSnapshotVersion) {
    throw FormatError("map snapshot '" + file + "' has version " + std::to_string(version) +
                      "; this build reads version " + std::to_string(kSnapshotVersion));
  }
  OccupancyMapOptions o;
  o.resolution_m = r.get<double>("resolution_m");
  o.prob_hit = r.get<double>("prob_hit");
  o.prob_miss = r.get<double>("prob_miss");
  o.clamp_min = r.get<double>("clamp_min");
  o.clamp_max = r.get<double>("clamp_max");
  o.occupancy_threshold = r.get<double>("occupancy_threshold");
  const auto num_blocks = r.get<uint64_t>("block count");
  // The count must fit the file: refuse before allocating for a corrupt header.
  const size_t remaining = bytes.size() - r.offset();
  if (num_blocks > remaining / kBlockRecordBytes) {
    throw FormatError("map snapshot '" + file + "' is truncated: header announces " +
                      std::to_string(num_blocks) + " blocks but only " +
                      std::to_string(remaining / kBlockRecordBytes) + " fit in the file");
  }
  OccupancyMap map = [&] {
    try {
      return OccupancyMap(o);
    } catch (const InvalidArgument& e) {
      throw FormatError("map snapshot '" + file + "' has invalid options: " + e.what());
    }
  }();
  for (uint64_t i = 0; i < num_blocks; ++i) {
    const std::string field = "block " + std::to_string(i);
    BlockIndex index;
    index.x() = r.get<int32_t>(field);
    index.y() = r.get<int32_t>(field);
    index.z() = r.get<int32_t>(field);
    // In 64 bits: index * kBlockSize of a hostile index overflows int32 (UB, and the wrapped
    // key could pass the range check).
    const auto in_range = [](int32_t b) {
      const int64_t k = int64_t{b} * kBlockSize;
      return k >= -int64_t{kMaxKeyAbs} && k < int64_t{kMaxKeyAbs};
    };
    if (!in_range(index.x()) || !in_range(index.y()) || !in_range(index.z())) {
      throw FormatError("map snapshot '" + file + "': " + field + " has an out-of-range index");
    }
    std::array<int16_t, kVoxelsPerBlock> values;
    r.getBytes(values.data(), kVoxelsPerBlock * sizeof(int16_t), field);
    map.setBlock(index, values.data());  // keeps the block's summary exact
  }
  const size_t payload_end = r.offset();
  const auto stored_crc = r.get<uint32_t>("checksum");
  if (r.offset() != bytes.size()) {
    throw FormatError("map snapshot '" + file + "' has " + std::to_string(bytes.size() - r.offset()) +
                      " unexpected trailing bytes");
  }
  const uint32_t crc = crcOf(bytes.data() + kMagic.size(), payload_end - kMagic.size());
  if (crc != stored_crc) {
    throw FormatError("map snapshot '" + file + "' is corrupt (checksum mismatch)");
  }
  return map;
}

}  // namespace pose::map
