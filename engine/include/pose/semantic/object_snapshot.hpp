#pragma once
/// Versioned binary snapshot of an ObjectMap: what a planning server saves at shutdown so
/// that a resumed session gets its object models back, key frames included.
///
/// Layout (little-endian): magic "POSEOBJS", uint32 version, the map options, next id and
/// association counters, uint64 object count, then per object its id, class, voxel keys,
/// centre sum, box, dense cloud, counters and per-sector statistics with the key frame
/// (pose, time, roi, crop and mask as PNG), and finally a CRC-32 of everything after the
/// magic. Voxel keys are written sorted, so the same models always give the same bytes.
#include <string>
#include <string_view>

#include "pose/semantic/object_map.hpp"

namespace pose::semantic {

inline constexpr uint32_t kObjectSnapshotVersion = 1;

std::string encodeObjects(const ObjectMap& objects);
/// Throws FormatError naming `source` and the defect (foreign, other version, truncated,
/// corrupt, trailing bytes).
ObjectMap decodeObjects(std::string_view bytes, const std::string& source);

}  // namespace pose::semantic
