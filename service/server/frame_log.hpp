#pragma once
/// The write-ahead log of a session's accepted frames: append-only segment files, one
/// length-prefixed record per frame with a CRC-32 on its header and one on its payload
/// (the SensorFrame's protobuf bytes), so that a restarted server replays exactly the
/// frames it had acknowledged on top of the last snapshot.
///
/// Segment `frames-<first>.wal`: header "POSEWAL1", u32 version (1), u32 0, u64 first
/// sequence number; then records: u32 payload length, u64 sequence number (the frame count
/// once this frame is mapped: first, first + 1, ...), u32 CRC-32 of those 12 bytes, the
/// payload, u32 CRC-32 of the payload. Little-endian.
///
/// Reading: a last record cut short (a write the process did not finish), or a tail of zero
/// bytes (a file system that extended the file before a power cut), is a torn tail: the
/// reader stops there and says so, and the caller logs it. Damage followed by more data, a
/// foreign header or a sequence number out of order is corruption: FormatError naming the
/// file and the byte offset.
#include <cstdint>
#include <filesystem>
#include <istream>
#include <string>
#include <string_view>
#include <vector>

namespace pose::service {

/// When appended records reach the disk (fdatasync): after each record; when the frames
/// are acknowledged (before a StreamSummary or a NextCommand answer); every interval; or
/// when the OS writes its page cache (a crashed process loses nothing written either way:
/// the policy matters for power cuts and kernel crashes).
enum class WalSync { kAlways, kBatch, kInterval, kNone };
/// "always", "batch", "interval" or "none"; throws InvalidArgument naming the choices.
WalSync walSyncFromName(const std::string& name);
const char* walSyncName(WalSync sync);

/// `frames-<first, 20 digits>.wal`.
std::string frameLogName(uint64_t first_seq);
/// The segments in `dir`, sorted by first sequence number.
std::vector<std::pair<uint64_t, std::filesystem::path>> listFrameLogs(const std::filesystem::path& dir);

/// Appends records to a new segment. Not thread-safe: a session calls it under its lock.
class FrameLogWriter {
 public:
  /// Creates <dir>/frameLogName(first_seq), replacing a file of that name, with its header
  /// synced. Throws IoError naming the file.
  FrameLogWriter(const std::filesystem::path& dir, uint64_t first_seq);
  ~FrameLogWriter();
  FrameLogWriter(const FrameLogWriter&) = delete;
  FrameLogWriter& operator=(const FrameLogWriter&) = delete;

  /// Appends one record (one write(2) of header, payload and CRC). `seq` must be the next
  /// number. Throws IoError.
  void append(uint64_t seq, std::string_view payload);
  /// fdatasync when something was appended since the last sync. Throws IoError.
  void sync();
  uint64_t nextSeq() const { return next_seq_; }
  uint64_t bytes() const { return bytes_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  uint64_t next_seq_ = 0;
  uint64_t bytes_ = 0;
  bool dirty_ = false;
};

struct FrameLogRecord {
  uint64_t seq = 0;
  std::string payload;
};

/// Reads one segment record by record, from any stream (a file, or bytes for the fuzzer).
class FrameLogReader {
 public:
  /// Reads and checks the header; throws FormatError naming `source` for a foreign one. An
  /// incomplete header (a crash while the segment was created) is a torn, empty segment.
  FrameLogReader(std::istream& in, std::string source);
  uint64_t firstSeq() const { return first_seq_; }
  /// The next record; false at the end of the segment, or at a torn tail (then torn() is
  /// true and tornReason() says what was dropped). Throws FormatError for corruption.
  bool next(FrameLogRecord* record);
  bool torn() const { return torn_; }
  const std::string& tornReason() const { return torn_reason_; }

 private:
  /// Marks the tail from `offset_` torn when only zero bytes (or nothing) follow `have`
  /// bytes already read; otherwise throws FormatError with `what`.
  bool tornOrCorrupt(const std::string& have, const std::string& what);

  std::istream& in_;
  std::string source_;
  uint64_t first_seq_ = 0;
  uint64_t expected_seq_ = 0;
  uint64_t offset_ = 0;
  bool torn_ = false;
  std::string torn_reason_;
};

/// Largest payload a record may hold (a corrupt length beyond it is not a torn tail).
inline constexpr uint32_t kMaxFrameLogPayload = 1u << 30;

}  // namespace pose::service
