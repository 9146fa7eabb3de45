#pragma once
/// A small writer of MCAP files (https://mcap.dev/spec, major version 0), written against the
/// published specification because no Debian package of an MCAP library exists.
///
/// Layout it writes:
///   magic, Header, then chunks: Chunk (Schema / Channel records where first registered,
///   Message records) followed by one Message Index per channel in it; Data End (CRC-32 of
///   everything before it); the summary section — every Schema, every Channel, one
///   Statistics, one Chunk Index per chunk, grouped by opcode; one Summary Offset per group;
///   Footer (summary CRC-32) and the closing magic.
/// The summary and the indexes let a viewer (Foxglove, `mcap` CLI, @mcap/core's indexed
/// reader) seek by time without reading the data section. Chunks are uncompressed
/// (compression ""): every reader can read them without a decompressor.
///
/// Times are uint64 nanoseconds since an epoch of the caller's choosing (the missions use
/// simulated time: t = 0 is the mission's start). Messages need not be written in time
/// order; each chunk records its earliest and latest log time and readers that read by
/// time use those.
///
/// Not thread-safe: one writer per file, callers serialise.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace pose::record {

struct McapWriterOptions {
  /// A chunk is closed once its records reach this many bytes (a large message makes a
  /// chunk of its own). Smaller chunks seek finer; each costs ~100 bytes of index.
  size_t chunk_size_bytes = 1u << 20;
  std::string profile;                  ///< Header.profile ("" = none of the well-known ones)
  std::string library = "pose-engine mcap_writer";
};

/// What has been written so far.
struct McapWriterStats {
  uint64_t messages = 0;
  uint32_t chunks = 0;
  uint64_t bytes = 0;  ///< file size once closed
};

class McapWriter {
 public:
  /// Creates (truncates) `path` and writes the magic and Header. Throws IoError.
  explicit McapWriter(const std::filesystem::path& path, McapWriterOptions options = {});
  /// Closes the file if close() was not called (errors are swallowed there: call close()).
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  /// Registers a schema; returns its id (1, 2, ...). `encoding` e.g. "jsonschema".
  uint16_t addSchema(const std::string& name, const std::string& encoding, const std::string& data);
  /// Registers a channel on `topic`; `schema_id` 0 = no schema. Returns its id (0, 1, ...).
  /// Throws InvalidArgument for an unknown schema id.
  uint16_t addChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                      const std::map<std::string, std::string>& metadata = {});
  /// Writes one message (sequence numbers count per channel from 0; publish time = log
  /// time). Throws InvalidArgument for an unknown channel, IoError when the disk refuses.
  void write(uint16_t channel_id, uint64_t log_time_ns, std::string_view data);

  /// Flushes the last chunk and writes Data End, the summary, the summary offsets, the
  /// Footer and the magic. Idempotent. Throws IoError.
  void close();
  bool closed() const { return closed_; }
  const McapWriterStats& stats() const { return stats_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  struct Schema {
    uint16_t id;
    std::string name, encoding, data;
  };
  struct Channel {
    uint16_t id, schema_id;
    std::string topic, message_encoding;
    std::map<std::string, std::string> metadata;
  };
  struct ChunkIndex {
    uint64_t start_ns, end_ns, offset, length;
    std::map<uint16_t, uint64_t> message_index_offsets;
    uint64_t message_index_length, records_size;
  };

  /// Appends bytes to the data section (file, running CRC, position).
  void emit(const std::string& bytes);
  void flushChunk();

  std::filesystem::path path_;
  McapWriterOptions options_;
  std::ofstream out_;
  uint64_t position_ = 0;
  uint32_t data_crc_ = 0;
  bool closed_ = false;

  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<uint32_t> sequence_;         ///< next sequence number per channel
  std::vector<uint64_t> channel_messages_; ///< messages per channel

  std::string chunk_;  ///< records of the open chunk
  uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  bool chunk_has_messages_ = false;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;  ///< channel → (time, offset)
  std::vector<ChunkIndex> chunk_indexes_;

  uint64_t start_ns_ = 0, end_ns_ = 0;
  McapWriterStats stats_;
};

}  // namespace pose::record
