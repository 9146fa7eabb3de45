// The object model snapshot reader (POSEOBJS: semantic::decodeObjects), as a resume reads it.
#include "fuzz_support.hpp"
#include "pose/semantic/object_snapshot.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  pose::fuzz::expectTypedErrors([&] {
    const pose::semantic::ObjectMap objects = pose::semantic::decodeObjects(pose::fuzz::bytes(data, size), "fuzz.poseobj");
    // What decodes encodes and decodes again to the same bytes.
    const std::string once = pose::semantic::encodeObjects(objects);
    if (pose::semantic::encodeObjects(pose::semantic::decodeObjects(once, "again")) != once) std::abort();
  });
  return 0;
}
