// Every pose.v1 request type through the server's own path, without gRPC: the first byte
// picks the RPC, the rest is parsed as its request message; rpc_dispatch.hpp says how.
#include <google/protobuf/stubs/logging.h>

#include "fuzz_support.hpp"
#include "rpc_dispatch.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static pose::fuzz::Harness* h = [] {
    google::protobuf::SetLogHandler(nullptr);  // proto3's "invalid UTF-8" lines: the parse fails anyway
    return new pose::fuzz::Harness();          // lives for the process (libFuzzer never returns)
  }();
  if (size == 0) return 0;
  pose::fuzz::expectTypedErrors([&] { pose::fuzz::run(*h, data[0], data + 1, size - 1); });
  if (++h->runs >= 500 || h->state.sessions().size() != 1) h->reset();
  return 0;
}
