#include "pose/record/mcap_reader.hpp"

#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "mcap_format.hpp"
#include "pose/core/error.hpp"
#include "pose/core/file_io.hpp"

namespace pose::record {

using namespace mcap;

namespace {

/// Bounds-checked little-endian reads over bytes[begin, end); errors name the file and the
/// absolute byte offset.
class Cursor {
 public:
  Cursor(std::string_view bytes, size_t begin, size_t end, const std::string* what)
      : bytes_(bytes), pos_(begin), end_(end), what_(what) {}

  template <typename T>
  T get(const std::string& field) {
    need(sizeof(T), field);
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  std::string_view bytes(uint64_t n, const std::string& field) {
    need(n, field);
    const std::string_view s = bytes_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::string string(const std::string& field) { return std::string(bytes(get<uint32_t>(field + " length"), field)); }
  /// The next `n` bytes as a cursor of their own.
  Cursor sub(uint64_t n, const std::string& field) {
    need(n, field);
    Cursor c(bytes_, pos_, pos_ + n, what_);
    pos_ += n;
    return c;
  }
  /// A record: opcode, uint64 length, content (returned as a cursor).
  Cursor record(uint8_t* op) {
    *op = get<uint8_t>("record opcode");
    const auto n = get<uint64_t>("record length");
    return sub(n, "record of opcode " + std::to_string(*op) + " (" + std::to_string(n) + " bytes)");
  }
  std::map<std::string, std::string> stringMap(const std::string& field) {
    Cursor m = sub(get<uint32_t>(field + " length"), field);
    std::map<std::string, std::string> out;
    while (!m.atEnd()) {
      std::string k = m.string(field + " key");
      out[k] = m.string(field + " value");
    }
    return out;
  }
  template <typename K, typename V>
  std::map<K, V> fixedMap(const std::string& field) {
    Cursor m = sub(get<uint32_t>(field + " length"), field);
    std::map<K, V> out;
    while (!m.atEnd()) {
      const K k = m.get<K>(field + " key");
      out[k] = m.get<V>(field + " value");
    }
    return out;
  }
  bool atEnd() const { return pos_ >= end_; }
  size_t pos() const { return pos_; }
  size_t end() const { return end_; }
  [[noreturn]] void fail(const std::string& problem) const {
    throw FormatError(*what_ + ": " + problem + " at byte " + std::to_string(pos_));
  }

 private:
  void need(uint64_t n, const std::string& field) const {
    if (n <= end_ - pos_) return;
    const bool at_file_end = end_ == bytes_.size();
    fail(std::string(at_file_end ? "truncated: the file ends inside " : "record too short for ") + field + " (" +
         std::to_string(n) + " bytes needed, " + std::to_string(end_ - pos_) + " left)");
  }
  std::string_view bytes_;
  size_t pos_, end_;
  const std::string* what_;
};

McapSchemaInfo readSchema(Cursor& c) {
  McapSchemaInfo s;
  s.id = c.get<uint16_t>("Schema.id");
  s.name = c.string("Schema.name");
  s.encoding = c.string("Schema.encoding");
  s.data = c.string("Schema.data");
  return s;
}

McapChannelInfo readChannel(Cursor& c) {
  McapChannelInfo ch;
  ch.id = c.get<uint16_t>("Channel.id");
  ch.schema_id = c.get<uint16_t>("Channel.schema_id");
  ch.topic = c.string("Channel.topic");
  ch.message_encoding = c.string("Channel.message_encoding");
  ch.metadata = c.stringMap("Channel.metadata");
  return ch;
}

bool same(const McapSchemaInfo& a, const McapSchemaInfo& b) {
  return a.name == b.name && a.encoding == b.encoding && a.data == b.data;
}
bool same(const McapChannelInfo& a, const McapChannelInfo& b) {
  return a.schema_id == b.schema_id && a.topic == b.topic && a.message_encoding == b.message_encoding &&
         a.metadata == b.metadata;
}

/// Reads the data section and the summary in one pass, checking as it goes.
class Parser {
 public:
  Parser(std::string_view bytes, std::string what) : bytes_(bytes), what_(std::move(what)) {}

  McapContents run() {
    Cursor c(bytes_, 0, bytes_.size(), &what_);
    if (bytes_.size() < sizeof kMagic || std::memcmp(bytes_.data(), kMagic, sizeof kMagic) != 0) {
      c.fail("not an MCAP file (no leading magic \\x89MCAP0\\r\\n)");
    }
    c.bytes(sizeof kMagic, "magic");
    uint8_t op = 0;
    Cursor header = c.record(&op);
    if (op != kHeader) c.fail("the first record is opcode " + std::to_string(op) + ", not a Header");
    out_.profile = header.string("Header.profile");
    out_.library = header.string("Header.library");
    bool data_end = false;
    while (true) {
      const size_t start = c.pos();
      if (c.atEnd()) c.fail(data_end ? "truncated: no Footer after the summary" : "truncated: no Data End record");
      Cursor r = c.record(&op);
      if (op == kFooter) {
        footer(r, start);
        break;
      }
      if (!data_end) {
        data_end = dataRecord(op, r, start);
      } else {
        summaryRecord(op, r);
      }
    }
    if (c.end() - c.pos() != sizeof kMagic || std::memcmp(bytes_.data() + c.pos(), kMagic, sizeof kMagic) != 0) {
      c.fail("the Footer is not followed by the closing magic and the end of the file");
    }
    checkSummary(c);
    return std::move(out_);
  }

 private:
  void addSchema(Cursor& r, bool summary) {
    const McapSchemaInfo s = readSchema(r);
    if (s.id == 0) return;  // invalid by the specification; readers ignore it
    const auto it = out_.schemas.find(s.id);
    if (it != out_.schemas.end() && !same(it->second, s)) r.fail("two different Schema records with id " + std::to_string(s.id));
    if (summary && it == out_.schemas.end()) r.fail("the summary's Schema " + std::to_string(s.id) + " is not in the data section");
    out_.schemas[s.id] = s;
  }
  void addChannel(Cursor& r, bool summary) {
    const McapChannelInfo ch = readChannel(r);
    const auto it = out_.channels.find(ch.id);
    if (it != out_.channels.end() && !same(it->second, ch)) r.fail("two different Channel records with id " + std::to_string(ch.id));
    if (summary && it == out_.channels.end()) r.fail("the summary's Channel " + std::to_string(ch.id) + " is not in the data section");
    if (ch.schema_id != 0 && out_.schemas.count(ch.schema_id) == 0) {
      r.fail("Channel " + std::to_string(ch.id) + " refers to schema " + std::to_string(ch.schema_id) + " before it exists");
    }
    out_.channels[ch.id] = ch;
  }
  /// A Message record; `chunk_offset` its offset inside the chunk's records (or -1).
  void addMessage(Cursor& r, int64_t chunk_offset) {
    McapMessage m;
    m.channel_id = r.get<uint16_t>("Message.channel_id");
    m.sequence = r.get<uint32_t>("Message.sequence");
    m.log_time_ns = r.get<uint64_t>("Message.log_time");
    m.publish_time_ns = r.get<uint64_t>("Message.publish_time");
    m.data = std::string(r.bytes(r.end() - r.pos(), "Message.data"));
    if (out_.channels.count(m.channel_id) == 0) r.fail("a Message on channel " + std::to_string(m.channel_id) + " before its Channel record");
    if (chunk_offset >= 0) chunk_messages_[static_cast<uint64_t>(chunk_offset)] = {m.channel_id, m.log_time_ns};
    out_.messages.push_back(std::move(m));
  }

  void chunk(Cursor& r, size_t start) {
    const auto t0 = r.get<uint64_t>("Chunk.message_start_time");
    const auto t1 = r.get<uint64_t>("Chunk.message_end_time");
    const auto size = r.get<uint64_t>("Chunk.uncompressed_size");
    const auto crc = r.get<uint32_t>("Chunk.uncompressed_crc");
    const std::string compression = r.string("Chunk.compression");
    if (!compression.empty()) r.fail("Chunk compressed with '" + compression + "' (this reader reads uncompressed chunks only)");
    Cursor records = r.sub(r.get<uint64_t>("Chunk.records length"), "Chunk.records");
    const size_t begin = records.pos();
    if (records.end() - begin != size) r.fail("Chunk.uncompressed_size " + std::to_string(size) + " differs from its records' size");
    if (crc != 0 && crc32Update(0, bytes_.substr(begin, size)) != crc) r.fail("Chunk CRC mismatch (chunk at byte " + std::to_string(start) + ")");
    chunk_messages_.clear();
    const size_t first = out_.messages.size();
    while (!records.atEnd()) {
      const auto offset = static_cast<int64_t>(records.pos() - begin);
      uint8_t op = 0;
      Cursor inner = records.record(&op);
      if (op == kSchema) addSchema(inner, false);
      else if (op == kChannel) addChannel(inner, false);
      else if (op == kMessage) addMessage(inner, offset);
      else inner.fail("opcode " + std::to_string(op) + " inside a Chunk");
    }
    if (out_.messages.size() > first) {
      uint64_t lo = UINT64_MAX, hi = 0;
      for (size_t k = first; k < out_.messages.size(); ++k) {
        lo = std::min(lo, out_.messages[k].log_time_ns);
        hi = std::max(hi, out_.messages[k].log_time_ns);
      }
      if (lo != t0 || hi != t1) r.fail("Chunk message_start/end_time do not match its messages");
    }
    chunk_starts_.insert(start);
    ++out_.chunks;
  }

  void messageIndex(Cursor& r) {
    const auto channel = r.get<uint16_t>("MessageIndex.channel_id");
    Cursor entries = r.sub(r.get<uint32_t>("MessageIndex.records length"), "MessageIndex.records");
    while (!entries.atEnd()) {
      const auto t = entries.get<uint64_t>("MessageIndex log_time");
      const auto offset = entries.get<uint64_t>("MessageIndex offset");
      const auto it = chunk_messages_.find(offset);
      if (it == chunk_messages_.end() || it->second.first != channel || it->second.second != t) {
        entries.fail("MessageIndex of channel " + std::to_string(channel) + " points at no such message (offset " +
                     std::to_string(offset) + ")");
      }
    }
  }

  /// Returns true at Data End.
  bool dataRecord(uint8_t op, Cursor& r, size_t start) {
    switch (op) {
      case kSchema: addSchema(r, false); break;
      case kChannel: addChannel(r, false); break;
      case kMessage: addMessage(r, -1); break;
      case kChunk: chunk(r, start); break;
      case kMessageIndex: messageIndex(r); break;
      case kDataEnd: {
        const auto crc = r.get<uint32_t>("DataEnd.data_section_crc");
        if (crc != 0 && crc32Update(0, bytes_.substr(0, start)) != crc) r.fail("data section CRC mismatch");
        return true;
      }
      case kHeader:
      case kFooter: r.fail("a second Header/Footer inside the data section");
      default: break;  // attachments, metadata, extensions: not ours to check
    }
    return false;
  }

  void summaryRecord(uint8_t op, Cursor& r) {
    if (summary_start_ == 0) summary_start_ = r.pos() - 9;
    switch (op) {
      case kSchema: addSchema(r, true); break;
      case kChannel: addChannel(r, true); break;
      case kStatistics: {
        McapStatistics s;
        s.message_count = r.get<uint64_t>("Statistics.message_count");
        s.schema_count = r.get<uint16_t>("Statistics.schema_count");
        s.channel_count = r.get<uint32_t>("Statistics.channel_count");
        s.attachment_count = r.get<uint32_t>("Statistics.attachment_count");
        s.metadata_count = r.get<uint32_t>("Statistics.metadata_count");
        s.chunk_count = r.get<uint32_t>("Statistics.chunk_count");
        s.message_start_ns = r.get<uint64_t>("Statistics.message_start_time");
        s.message_end_ns = r.get<uint64_t>("Statistics.message_end_time");
        s.channel_message_counts = r.fixedMap<uint16_t, uint64_t>("Statistics.channel_message_counts");
        out_.statistics = s;
        break;
      }
      case kChunkIndex: {
        McapChunkIndexInfo ix;
        ix.start_ns = r.get<uint64_t>("ChunkIndex.message_start_time");
        ix.end_ns = r.get<uint64_t>("ChunkIndex.message_end_time");
        ix.offset = r.get<uint64_t>("ChunkIndex.chunk_start_offset");
        ix.length = r.get<uint64_t>("ChunkIndex.chunk_length");
        ix.message_index_offsets = r.fixedMap<uint16_t, uint64_t>("ChunkIndex.message_index_offsets");
        ix.message_index_length = r.get<uint64_t>("ChunkIndex.message_index_length");
        ix.compression = r.string("ChunkIndex.compression");
        ix.compressed_size = r.get<uint64_t>("ChunkIndex.compressed_size");
        ix.uncompressed_size = r.get<uint64_t>("ChunkIndex.uncompressed_size");
        if (chunk_starts_.count(ix.offset) == 0) r.fail("ChunkIndex points at no chunk (offset " + std::to_string(ix.offset) + ")");
        out_.chunk_indexes.push_back(ix);
        break;
      }
      case kSummaryOffset: {
        const auto group = r.get<uint8_t>("SummaryOffset.group_opcode");
        const auto at = r.get<uint64_t>("SummaryOffset.group_start");
        const auto length = r.get<uint64_t>("SummaryOffset.group_length");
        // Compared without at + length, which a hostile group_start wraps past 2^64.
        if (at >= r.pos() || length > r.pos() - at || bytes_[at] != static_cast<char>(group)) {
          r.fail("SummaryOffset of opcode " + std::to_string(group) + " points outside its group");
        }
        break;
      }
      default: break;
    }
  }

  void footer(Cursor& r, size_t start) {
    const auto summary_start = r.get<uint64_t>("Footer.summary_start");
    r.get<uint64_t>("Footer.summary_offset_start");
    const auto crc = r.get<uint32_t>("Footer.summary_crc");
    if (summary_start != 0 && summary_start != summary_start_) r.fail("Footer.summary_start does not point at the summary");
    if (crc != 0 && summary_start != 0) {
      const size_t crc_end = start + 1 + 8 + 8 + 8;  // opcode, length, the two offsets
      if (crc32Update(0, bytes_.substr(summary_start, crc_end - summary_start)) != crc) r.fail("summary CRC mismatch");
    }
  }

  void checkSummary(const Cursor& c) const {
    if (out_.statistics) {
      const McapStatistics& s = *out_.statistics;
      if (s.message_count != out_.messages.size()) {
        c.fail("Statistics.message_count " + std::to_string(s.message_count) + " but " +
               std::to_string(out_.messages.size()) + " messages in the data section");
      }
      if (s.chunk_count != out_.chunks) c.fail("Statistics.chunk_count disagrees with the data section");
      std::map<uint16_t, uint64_t> counts;
      for (const McapMessage& m : out_.messages) ++counts[m.channel_id];
      for (const auto& [channel, n] : s.channel_message_counts) {
        const auto it = counts.find(channel);
        if ((it == counts.end() ? 0 : it->second) != n) {
          c.fail("Statistics: channel " + std::to_string(channel) + " count " + std::to_string(n) + " disagrees");
        }
      }
    }
    if (!out_.chunk_indexes.empty() && out_.chunk_indexes.size() != out_.chunks) {
      c.fail(std::to_string(out_.chunk_indexes.size()) + " Chunk Indexes for " + std::to_string(out_.chunks) + " chunks");
    }
  }

  std::string_view bytes_;
  std::string what_;
  McapContents out_;
  std::map<uint64_t, std::pair<uint16_t, uint64_t>> chunk_messages_;  ///< offset in chunk → (channel, time)
  std::set<uint64_t> chunk_starts_;
  uint64_t summary_start_ = 0;
};

}  // namespace

const McapChannelInfo* McapContents::channel(const std::string& topic) const {
  for (const auto& [id, ch] : channels) {
    if (ch.topic == topic) return &ch;
  }
  return nullptr;
}

std::vector<const McapMessage*> McapContents::messagesOn(const std::string& topic) const {
  std::vector<const McapMessage*> out;
  const McapChannelInfo* ch = channel(topic);
  if (ch == nullptr) return out;
  for (const McapMessage& m : messages) {
    if (m.channel_id == ch->id) out.push_back(&m);
  }
  return out;
}

McapContents parseMcap(std::string_view bytes, const std::string& what) { return Parser(bytes, what).run(); }

McapContents readMcap(const std::filesystem::path& path) {
  return parseMcap(readWholeFile(path, "MCAP file", kMaxBinaryFileBytes), "MCAP file '" + path.string() + "'");
}

}  // namespace pose::record
