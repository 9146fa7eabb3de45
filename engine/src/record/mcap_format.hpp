#pragma once
// MCAP's constants and primitive encodings (https://mcap.dev/spec, "Serialization"):
// little-endian integers, String = uint32 length + UTF-8, Map/Array = uint32 byte length +
// entries, records = opcode byte + uint64 content length + content. Shared by the writer
// and the reader of this module.
#include <zlib.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

namespace pose::record::mcap {

inline constexpr char kMagic[8] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

/// CRC-32 (zlib's, the one the specification names) continued from `crc` over `bytes`.
inline uint32_t crc32Update(uint32_t crc, std::string_view bytes) {
  return static_cast<uint32_t>(
      ::crc32(crc, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())));
}

template <typename T>
void put(std::string* out, T value) {
  char b[sizeof(T)];
  std::memcpy(b, &value, sizeof(T));  // little-endian hosts only (core/byte_io.hpp asserts it)
  out->append(b, sizeof(T));
}
inline void putString(std::string* out, std::string_view s) {
  put<uint32_t>(out, static_cast<uint32_t>(s.size()));
  out->append(s);
}
/// A record: opcode, uint64 content length, content.
inline void putRecord(std::string* out, Op op, std::string_view content) {
  put<uint8_t>(out, op);
  put<uint64_t>(out, content.size());
  out->append(content);
}

/// Bytes of a record with `content_size` bytes of content.
inline constexpr uint64_t recordSize(uint64_t content_size) { return 1 + 8 + content_size; }

}  // namespace pose::record::mcap
