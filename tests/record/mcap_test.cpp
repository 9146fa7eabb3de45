// Our MCAP writer read back by our strict reader: chunks, indexes, summary, CRCs; and every
// truncation or flipped byte reported as a FormatError, never a crash. (The reference reader,
// npm @mcap/core, reads a mission's file in record_mcap_reference_reader.)
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "common/test_tmp.hpp"
#include "pose/core/error.hpp"
#include "pose/record/mcap_reader.hpp"
#include "pose/record/mcap_writer.hpp"

namespace pose::record {
namespace {

namespace fs = std::filesystem;

std::string readBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Two channels, 200 messages of growing size, chunks of ~4 kB, one message out of time order.
fs::path writeSample(const std::string& name) {
  const fs::path p = test::freshTmpDir(name) / "sample.mcap";
  McapWriterOptions o;
  o.chunk_size_bytes = 4096;
  McapWriter w(p, o);
  const uint16_t schema = w.addSchema("pose.Test", "jsonschema", R"({"type":"object"})");
  const uint16_t a = w.addChannel(schema, "/a", "json", {{"note", "first"}});
  const uint16_t b = w.addChannel(0, "/b", "json");
  for (int k = 0; k < 200; ++k) {
    const std::string payload = "{\"k\":" + std::to_string(k) + ",\"pad\":\"" + std::string(static_cast<size_t>(k), 'x') + "\"}";
    w.write(k % 3 == 0 ? b : a, static_cast<uint64_t>(k) * 1000000, payload);
  }
  w.write(a, 5, "{\"late\":true}");  // earlier than everything before it
  w.close();
  EXPECT_EQ(w.stats().messages, 201u);
  EXPECT_GT(w.stats().chunks, 5u);
  EXPECT_EQ(w.stats().bytes, fs::file_size(p));
  return p;
}

TEST(McapWriter, EmptyFileIsValid) {
  const fs::path p = test::freshTmpDir("mcap_empty") / "empty.mcap";
  {
    McapWriter w(p);
    w.close();
    w.close();  // idempotent
  }
  const McapContents c = readMcap(p);
  EXPECT_TRUE(c.messages.empty());
  EXPECT_EQ(c.library, "pose-engine mcap_writer");
  ASSERT_TRUE(c.statistics);
  EXPECT_EQ(c.statistics->message_count, 0u);
}

TEST(McapWriter, ChunksIndexesAndSummaryReadBack) {
  const McapContents c = readMcap(writeSample("mcap_sample"));
  ASSERT_EQ(c.messages.size(), 201u);
  ASSERT_EQ(c.channels.size(), 2u);
  EXPECT_EQ(c.channel("/a")->metadata.at("note"), "first");
  EXPECT_EQ(c.schemas.at(c.channel("/a")->schema_id).name, "pose.Test");
  EXPECT_EQ(c.channel("/b")->schema_id, 0);
  // File order is write order; sequence numbers count per channel.
  for (int k = 0; k < 200; ++k) {
    EXPECT_EQ(c.messages[static_cast<size_t>(k)].log_time_ns, static_cast<uint64_t>(k) * 1000000);
    EXPECT_NE(c.messages[static_cast<size_t>(k)].data.find("\"k\":" + std::to_string(k) + ","), std::string::npos);
  }
  EXPECT_EQ(c.messagesOn("/b").size(), 67u);
  EXPECT_EQ(c.messagesOn("/b").back()->sequence, 66u);
  ASSERT_TRUE(c.statistics);
  EXPECT_EQ(c.statistics->message_count, 201u);
  EXPECT_EQ(c.statistics->channel_message_counts.at(c.channel("/a")->id), 134u);
  EXPECT_EQ(c.statistics->message_start_ns, 0u);
  EXPECT_EQ(c.statistics->message_end_ns, 199000000u);
  EXPECT_EQ(c.statistics->chunk_count, c.chunks);
  ASSERT_EQ(c.chunk_indexes.size(), c.chunks);
  EXPECT_EQ(c.chunk_indexes.back().start_ns, 5u);  // the late message's chunk
  for (const McapChunkIndexInfo& ix : c.chunk_indexes) {
    EXPECT_LE(ix.start_ns, ix.end_ns);
    EXPECT_EQ(ix.compression, "");
    EXPECT_FALSE(ix.message_index_offsets.empty());
  }
}

TEST(McapReader, EveryTruncationIsReportedByName) {
  const std::string bytes = readBytes(writeSample("mcap_truncate"));
  size_t checked = 0;
  for (size_t n = 0; n < bytes.size(); n += (n < 64 || bytes.size() - n < 64) ? 1 : 97) {
    try {
      parseMcap(std::string_view(bytes).substr(0, n), "cut");
      ADD_FAILURE() << "a file cut to " << n << " of " << bytes.size() << " bytes was accepted";
    } catch (const FormatError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("cut: ", 0), 0u) << what;
      if (n >= 8) {
        EXPECT_TRUE(what.find("truncated") != std::string::npos || what.find("closing magic") != std::string::npos) << what;
      }
    }
    ++checked;
  }
  EXPECT_GT(checked, 200u);
}

TEST(McapReader, FlippedBytesAreReportedNeverCrash) {
  const std::string bytes = readBytes(writeSample("mcap_flip"));
  size_t refused = 0, trials = 0;
  for (size_t at = 0; at < bytes.size(); at += 13) {
    std::string b = bytes;
    b[at] = static_cast<char>(b[at] ^ 0x5A);
    ++trials;
    try {
      parseMcap(b, "flipped");
    } catch (const FormatError&) {
      ++refused;
    }
  }
  // Every byte is covered by a CRC (chunk, data section, summary) or is framing.
  EXPECT_EQ(refused, trials);
}

// Found by pose_fuzz_mcap: a SummaryOffset whose group_start + group_length wraps past 2^64
// passed the bounds check and the reader indexed the file at group_start (out of bounds).
TEST(McapReader, ASummaryOffsetThatWrapsPastTheFileIsRefused) {
  std::string bytes = readBytes(writeSample("mcap_wrap"));
  auto u64 = [&](size_t at) {
    uint64_t v = 0;
    for (int k = 7; k >= 0; --k) v = (v << 8) | static_cast<uint8_t>(bytes[at + static_cast<size_t>(k)]);
    return v;
  };
  auto put64 = [&](size_t at, uint64_t v) {
    for (int k = 0; k < 8; ++k) bytes[at + static_cast<size_t>(k)] = static_cast<char>((v >> (8 * k)) & 0xFF);
  };
  size_t summary_offset = 0, footer = 0;
  for (size_t at = 8; at + 9 <= bytes.size() - 8;) {  // records between the two magics
    const auto op = static_cast<uint8_t>(bytes[at]);
    if (op == 0x0E && summary_offset == 0) summary_offset = at;
    if (op == 0x02) footer = at;
    at += 9 + u64(at + 1);
  }
  ASSERT_NE(summary_offset, 0u);
  ASSERT_NE(footer, 0u);
  const auto group = bytes[summary_offset + 9];
  const uint64_t length = u64(summary_offset + 9 + 1 + 8);
  const uint64_t start = ~uint64_t{0} - length + 2;  // start + length == 1 (mod 2^64)
  put64(summary_offset + 9 + 1, start);
  for (int k = 0; k < 4; ++k) bytes[footer + 9 + 16 + static_cast<size_t>(k)] = 0;  // summary CRC: unchecked
  // The file sits in a larger buffer whose byte at file + start (wrapped: before the file)
  // holds the group's opcode, so a reader that indexes there finds what it looks for.
  const size_t before = static_cast<size_t>(0 - start);
  std::string buffer(before + 16, '\0');
  buffer[16] = group;
  buffer += bytes;
  try {
    parseMcap(std::string_view(buffer).substr(before + 16), "wrapped");
    FAIL() << "accepted";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("points outside its group"), std::string::npos) << e.what();
  }
}

TEST(McapWriter, RefusesUnknownIds) {
  const fs::path p = test::freshTmpDir("mcap_ids") / "ids.mcap";
  McapWriter w(p);
  EXPECT_THROW(w.addChannel(3, "/x", "json"), InvalidArgument);
  EXPECT_THROW(w.write(0, 0, "{}"), InvalidArgument);
  w.close();
  EXPECT_THROW(w.write(0, 0, "{}"), InvalidArgument);
}

}  // namespace
}  // namespace pose::record
