// A sensor frame as StreamFrames receives it: the protobuf bytes, then wire::decodeFrame —
// points in any record layout, the panorama (PNG/JPEG headers before decoding), the camera
// pose, the instance masks and their labels — within a session's limits.
#include <google/protobuf/stubs/logging.h>

#include "fuzz_support.hpp"
#include "wire/wire.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const bool quiet = [] {
    google::protobuf::SetLogHandler(nullptr);  // proto3's "invalid UTF-8" lines: the parse fails anyway
    return true;
  }();
  (void)quiet;
  pose::v1::SensorFrame frame;
  if (!frame.ParseFromArray(data, static_cast<int>(size))) return 0;  // the server names the type
  pose::wire::FrameFormat format;
  format.panorama_width = 64;
  format.panorama_height = 32;
  format.class_names = {"background", "machine", "shelf"};
  format.max_points = 100000;
  format.max_image_pixels = 1 << 16;
  pose::fuzz::expectTypedErrors([&] {
    const pose::wire::DecodedFrame d = pose::wire::decodeFrame(frame, format);
    // What decodes is what the mapper may take: sizes agree, values are finite.
    if (d.has_image && (d.rgb.cols != 64 || d.rgb.rows != 32)) std::abort();
    if (d.has_masks && (d.instance.cols != d.rgb.cols || d.instance.rows != d.rgb.rows)) std::abort();
    for (const auto& p : d.points_W) {
      if (!p.allFinite()) std::abort();
    }
    if (!d.origin_W.allFinite() || !d.T_W_C.matrix().allFinite()) std::abort();
  });
  return 0;
}
