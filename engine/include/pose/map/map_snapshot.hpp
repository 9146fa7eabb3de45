#pragma once
/// Versioned binary snapshot of an OccupancyMap.
///
/// Layout (little-endian): magic "POSEOMAP", uint32 version, 6 × float64 options
/// (resolution, prob_hit, prob_miss, clamp_min, clamp_max, occupancy_threshold),
/// uint64 block count, then per block (ascending packed index) int32 x, y, z and
/// kVoxelsPerBlock int16 log-odds, and finally a CRC-32 of everything after the magic.
/// The same map always produces the same bytes.
#include <filesystem>
#include <string>
#include <string_view>

#include "pose/map/occupancy_map.hpp"

namespace pose::map {

inline constexpr uint32_t kSnapshotVersion = 1;

/// Writes the snapshot atomically (temporary file, then rename). Throws IoError.
void saveSnapshot(const OccupancyMap& map, const std::filesystem::path& path);

/// Reads a snapshot. Throws IoError if the file cannot be read, FormatError naming the file
/// and the problem if it is foreign, of another version, truncated or corrupt.
OccupancyMap loadSnapshot(const std::filesystem::path& path);

/// The snapshot's bytes (what saveSnapshot writes), e.g. for a message.
std::string encodeSnapshot(const OccupancyMap& map);
/// Reads snapshot bytes; throws FormatError naming `source` and the problem.
OccupancyMap decodeSnapshot(std::string_view bytes, const std::string& source);

}  // namespace pose::map
