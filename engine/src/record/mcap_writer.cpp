#include "pose/record/mcap_writer.hpp"

#include <algorithm>
#include <utility>

#include "mcap_format.hpp"
#include "pose/core/error.hpp"

namespace pose::record {

using namespace mcap;

namespace {

std::string schemaRecord(uint16_t id, const std::string& name, const std::string& encoding, const std::string& data) {
  std::string c;
  put<uint16_t>(&c, id);
  putString(&c, name);
  putString(&c, encoding);
  putString(&c, data);  // uint32 length-prefixed bytes
  std::string r;
  putRecord(&r, kSchema, c);
  return r;
}

std::string channelRecord(uint16_t id, uint16_t schema_id, const std::string& topic, const std::string& encoding,
                          const std::map<std::string, std::string>& metadata) {
  std::string entries;
  for (const auto& [k, v] : metadata) {
    putString(&entries, k);
    putString(&entries, v);
  }
  std::string c;
  put<uint16_t>(&c, id);
  put<uint16_t>(&c, schema_id);
  putString(&c, topic);
  putString(&c, encoding);
  putString(&c, entries);  // Map: uint32 byte length + entries
  std::string r;
  putRecord(&r, kChannel, c);
  return r;
}

}  // namespace

McapWriter::McapWriter(const std::filesystem::path& path, McapWriterOptions options)
    : path_(path), options_(std::move(options)) {
  out_.open(path, std::ios::binary | std::ios::trunc);
  if (!out_) throw IoError("cannot create MCAP file '" + path.string() + "'");
  std::string head(kMagic, sizeof kMagic);
  std::string header;
  putString(&header, options_.profile);
  putString(&header, options_.library);
  putRecord(&head, kHeader, header);
  emit(head);
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (const Error&) {  // NOTE: a destructor must not throw; close() reports to callers that call it
  }
}

void McapWriter::emit(const std::string& bytes) {
  out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out_) throw IoError("cannot write MCAP file '" + path_.string() + "' (at byte " + std::to_string(position_) + ")");
  data_crc_ = crc32Update(data_crc_, bytes);
  position_ += bytes.size();
}

uint16_t McapWriter::addSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  if (closed_) throw InvalidArgument("McapWriter: addSchema after close ('" + path_.string() + "')");
  const auto id = static_cast<uint16_t>(schemas_.size() + 1);
  schemas_.push_back({id, name, encoding, data});
  chunk_ += schemaRecord(id, name, encoding, data);
  return id;
}

uint16_t McapWriter::addChannel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                                const std::map<std::string, std::string>& metadata) {
  if (closed_) throw InvalidArgument("McapWriter: addChannel after close ('" + path_.string() + "')");
  if (schema_id > schemas_.size()) {
    throw InvalidArgument("McapWriter::addChannel: schema_id = " + std::to_string(schema_id) + " (topic '" + topic +
                          "'; " + std::to_string(schemas_.size()) + " schemas registered)");
  }
  const auto id = static_cast<uint16_t>(channels_.size());
  channels_.push_back({id, schema_id, topic, message_encoding, metadata});
  sequence_.push_back(0);
  channel_messages_.push_back(0);
  chunk_ += channelRecord(id, schema_id, topic, message_encoding, metadata);
  return id;
}

void McapWriter::write(uint16_t channel_id, uint64_t log_time_ns, std::string_view data) {
  if (closed_) throw InvalidArgument("McapWriter: write after close ('" + path_.string() + "')");
  if (channel_id >= channels_.size()) {
    throw InvalidArgument("McapWriter::write: channel_id = " + std::to_string(channel_id) + " (" +
                          std::to_string(channels_.size()) + " channels registered)");
  }
  chunk_index_[channel_id].emplace_back(log_time_ns, chunk_.size());
  put<uint8_t>(&chunk_, kMessage);
  put<uint64_t>(&chunk_, 2 + 4 + 8 + 8 + data.size());
  put<uint16_t>(&chunk_, channel_id);
  put<uint32_t>(&chunk_, sequence_[channel_id]++);
  put<uint64_t>(&chunk_, log_time_ns);
  put<uint64_t>(&chunk_, log_time_ns);  // publish time: not known apart from the log time
  chunk_.append(data);
  chunk_start_ns_ = chunk_has_messages_ ? std::min(chunk_start_ns_, log_time_ns) : log_time_ns;
  chunk_end_ns_ = chunk_has_messages_ ? std::max(chunk_end_ns_, log_time_ns) : log_time_ns;
  start_ns_ = stats_.messages > 0 ? std::min(start_ns_, log_time_ns) : log_time_ns;
  end_ns_ = stats_.messages > 0 ? std::max(end_ns_, log_time_ns) : log_time_ns;
  chunk_has_messages_ = true;
  ++channel_messages_[channel_id];
  ++stats_.messages;
  if (chunk_.size() >= options_.chunk_size_bytes) flushChunk();
}

void McapWriter::flushChunk() {
  if (chunk_.empty()) return;
  ChunkIndex ix{};
  ix.start_ns = chunk_has_messages_ ? chunk_start_ns_ : 0;
  ix.end_ns = chunk_has_messages_ ? chunk_end_ns_ : 0;
  ix.offset = position_;
  ix.records_size = chunk_.size();
  std::string head;
  put<uint64_t>(&head, ix.start_ns);
  put<uint64_t>(&head, ix.end_ns);
  put<uint64_t>(&head, chunk_.size());            // uncompressed_size
  put<uint32_t>(&head, crc32Update(0, chunk_));   // uncompressed_crc
  putString(&head, "");                           // compression: none
  put<uint64_t>(&head, chunk_.size());            // records, uint64 length-prefixed
  std::string rec;
  put<uint8_t>(&rec, kChunk);
  put<uint64_t>(&rec, head.size() + chunk_.size());
  rec += head;
  emit(rec);
  emit(chunk_);
  ix.length = recordSize(head.size() + chunk_.size());

  // One Message Index per channel in the chunk, entries in time order.
  std::string indexes;
  for (auto& [channel, entries] : chunk_index_) {
    std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    ix.message_index_offsets[channel] = position_ + indexes.size();
    std::string c;
    put<uint16_t>(&c, channel);
    put<uint32_t>(&c, static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, offset] : entries) {
      put<uint64_t>(&c, t);
      put<uint64_t>(&c, offset);
    }
    putRecord(&indexes, kMessageIndex, c);
  }
  ix.message_index_length = indexes.size();
  emit(indexes);
  chunk_indexes_.push_back(std::move(ix));
  ++stats_.chunks;
  chunk_.clear();
  chunk_index_.clear();
  chunk_has_messages_ = false;
}

void McapWriter::close() {
  if (closed_) return;
  closed_ = true;
  flushChunk();
  std::string data_end;
  {
    std::string c;
    put<uint32_t>(&c, data_crc_);
    putRecord(&data_end, kDataEnd, c);
  }
  emit(data_end);

  // Summary section, grouped by opcode; each group's place goes into a Summary Offset.
  const uint64_t summary_start = position_;
  std::string summary;
  std::vector<std::tuple<Op, uint64_t, uint64_t>> groups;
  auto group = [&](Op op, const std::string& records) {
    if (records.empty()) return;
    groups.emplace_back(op, summary_start + summary.size(), records.size());
    summary += records;
  };
  std::string schemas, channels, statistics, chunk_indexes;
  for (const Schema& s : schemas_) schemas += schemaRecord(s.id, s.name, s.encoding, s.data);
  for (const Channel& c : channels_) channels += channelRecord(c.id, c.schema_id, c.topic, c.message_encoding, c.metadata);
  {
    std::string counts;
    for (const Channel& c : channels_) {
      put<uint16_t>(&counts, c.id);
      put<uint64_t>(&counts, channel_messages_[c.id]);
    }
    std::string c;
    put<uint64_t>(&c, stats_.messages);
    put<uint16_t>(&c, static_cast<uint16_t>(schemas_.size()));
    put<uint32_t>(&c, static_cast<uint32_t>(channels_.size()));
    put<uint32_t>(&c, 0);  // attachments
    put<uint32_t>(&c, 0);  // metadata
    put<uint32_t>(&c, stats_.chunks);
    put<uint64_t>(&c, stats_.messages > 0 ? start_ns_ : 0);
    put<uint64_t>(&c, stats_.messages > 0 ? end_ns_ : 0);
    putString(&c, counts);
    putRecord(&statistics, kStatistics, c);
  }
  for (const ChunkIndex& ix : chunk_indexes_) {
    std::string offsets;
    for (const auto& [channel, offset] : ix.message_index_offsets) {
      put<uint16_t>(&offsets, channel);
      put<uint64_t>(&offsets, offset);
    }
    std::string c;
    put<uint64_t>(&c, ix.start_ns);
    put<uint64_t>(&c, ix.end_ns);
    put<uint64_t>(&c, ix.offset);
    put<uint64_t>(&c, ix.length);
    putString(&c, offsets);
    put<uint64_t>(&c, ix.message_index_length);
    putString(&c, "");          // compression
    put<uint64_t>(&c, ix.records_size);  // compressed size = uncompressed size
    put<uint64_t>(&c, ix.records_size);
    putRecord(&chunk_indexes, kChunkIndex, c);
  }
  group(kSchema, schemas);
  group(kChannel, channels);
  group(kStatistics, statistics);
  group(kChunkIndex, chunk_indexes);
  const uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& [op, start, length] : groups) {
    std::string c;
    put<uint8_t>(&c, op);
    put<uint64_t>(&c, start);
    put<uint64_t>(&c, length);
    putRecord(&summary, kSummaryOffset, c);
  }
  // Footer: the summary CRC covers the summary, the summary offsets and the footer up to
  // (not including) the CRC itself.
  put<uint8_t>(&summary, kFooter);
  put<uint64_t>(&summary, 8 + 8 + 4);
  put<uint64_t>(&summary, groups.empty() ? 0 : summary_start);
  put<uint64_t>(&summary, groups.empty() ? 0 : summary_offset_start);
  put<uint32_t>(&summary, crc32Update(0, summary));
  summary.append(kMagic, sizeof kMagic);
  emit(summary);
  out_.close();
  if (!out_) throw IoError("cannot close MCAP file '" + path_.string() + "'");
  stats_.bytes = position_;
}

}  // namespace pose::record
