// The frame log reader (server/frame_log.hpp), as a resume reads a segment a crash left.
#include <sstream>

#include "fuzz_support.hpp"
#include "server/frame_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  pose::fuzz::expectTypedErrors([&] {
    std::istringstream in(pose::fuzz::bytes(data, size));
    pose::service::FrameLogReader reader(in, "fuzz.wal");
    pose::service::FrameLogRecord record;
    uint64_t expected = reader.firstSeq();
    while (reader.next(&record)) {
      if (record.seq != expected++) std::abort();  // records come in sequence or not at all
    }
  });
  return 0;
}
