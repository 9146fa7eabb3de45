#pragma once
/// A strict reader of the MCAP files this module writes (and of any unchunked or
/// uncompressed-chunk MCAP file): it reads the whole file front to back, checks every
/// record's framing, each chunk's CRC-32, the Data End CRC-32, the summary's CRC-32, that
/// each Message Index points at messages of its channel, and that the summary's Statistics
/// and Chunk Indexes agree with what the data section holds. For the tests and for
/// checking a recording after the fact; viewers use their own readers.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pose::record {

struct McapSchemaInfo {
  uint16_t id = 0;
  std::string name, encoding, data;
};

struct McapChannelInfo {
  uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;
  std::map<std::string, std::string> metadata;
};

struct McapMessage {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time_ns = 0, publish_time_ns = 0;
  std::string data;
};

struct McapStatistics {
  uint64_t message_count = 0;
  uint16_t schema_count = 0;
  uint32_t channel_count = 0, attachment_count = 0, metadata_count = 0, chunk_count = 0;
  uint64_t message_start_ns = 0, message_end_ns = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
};

struct McapChunkIndexInfo {
  uint64_t start_ns = 0, end_ns = 0, offset = 0, length = 0;
  std::map<uint16_t, uint64_t> message_index_offsets;
  uint64_t message_index_length = 0;
  std::string compression;
  uint64_t compressed_size = 0, uncompressed_size = 0;
};

struct McapContents {
  std::string profile, library;
  std::map<uint16_t, McapSchemaInfo> schemas;
  std::map<uint16_t, McapChannelInfo> channels;
  std::vector<McapMessage> messages;  ///< in file order
  uint32_t chunks = 0;                ///< Chunk records in the data section
  std::optional<McapStatistics> statistics;         ///< from the summary section
  std::vector<McapChunkIndexInfo> chunk_indexes;    ///< from the summary section

  /// The channel on `topic`, or null.
  const McapChannelInfo* channel(const std::string& topic) const;
  /// Messages on `topic`, in file order.
  std::vector<const McapMessage*> messagesOn(const std::string& topic) const;
};

/// Parses MCAP bytes. Throws FormatError "<what>: <problem> at byte <offset>" for a foreign,
/// truncated or corrupt file (a compressed chunk is refused by name: this reader has no
/// decompressor).
McapContents parseMcap(std::string_view bytes, const std::string& what);
/// Reads and parses a file; IoError if it cannot be read.
McapContents readMcap(const std::filesystem::path& path);

}  // namespace pose::record
