#pragma once
// Whole-file reads with a bound: every file the engine reads into memory (scenes, tours,
// profiles, TSPLIB instances, map snapshots, recordings) goes through here, so a path to a
// device (/dev/zero never ends), a FIFO or a file past the bound fails with a message
// instead of taking the machine's memory.
#include <cstdint>
#include <filesystem>
#include <string>

namespace pose {

/// Text inputs: scene files, tours, parameter files, TSPLIB instances, tour corpora.
inline constexpr uint64_t kMaxTextFileBytes = uint64_t{256} << 20;
/// Binary inputs: map and object snapshots, frame logs' neighbours, MCAP recordings.
inline constexpr uint64_t kMaxBinaryFileBytes = uint64_t{8} << 30;

/// The bytes of a regular file of at most `max_bytes`. Throws IoError naming `what` and the
/// path: "cannot open <what> '<path>'", "<what> '<path>' is not a regular file", or
/// "<what> '<path>' is N bytes (at most M)".
std::string readWholeFile(const std::filesystem::path& path, const std::string& what, uint64_t max_bytes);

}  // namespace pose
