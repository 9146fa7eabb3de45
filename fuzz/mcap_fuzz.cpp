// The MCAP reader (record::parseMcap): recordings of `pose sim --mcap` and of the server, and
// any other MCAP file handed to it (unchunked or with uncompressed chunks).
#include "fuzz_support.hpp"
#include "pose/record/mcap_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  pose::fuzz::expectTypedErrors([&] {
    const std::string bytes = pose::fuzz::bytes(data, size);
    const pose::record::McapContents c = pose::record::parseMcap(bytes, "fuzz.mcap");
    // What parses is consistent: every message is on a channel the file declared, and the
    // per-topic view finds exactly the messages.
    size_t on_topics = 0;
    for (const pose::record::McapMessage& m : c.messages) {
      if (c.channels.count(m.channel_id) == 0) std::abort();
    }
    for (const auto& [id, ch] : c.channels) on_topics += c.messagesOn(ch.topic).size();
    if (c.channels.size() == 1 && on_topics != c.messages.size()) std::abort();
  });
  return 0;
}
