// Image decoding (wire::decodeImage, wire::decodeMasks): any bytes under either label, any
// declared size; the header checks must keep the decoder within the pixel budget.
#include <opencv2/core.hpp>

#include "fuzz_support.hpp"
#include "wire/wire.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 5) return 0;
  // data[0]: encoding and pixel type; data[1..4]: declared width and height (16 bits each).
  pose::v1::Image image;
  image.set_encoding((data[0] & 1) != 0 ? pose::v1::Image::JPEG : pose::v1::Image::PNG);
  image.set_width(static_cast<uint32_t>(data[1]) | (static_cast<uint32_t>(data[2]) << 8));
  image.set_height(static_cast<uint32_t>(data[3]) | (static_cast<uint32_t>(data[4]) << 8));
  image.set_data(data + 5, size - 5);
  constexpr uint64_t kBudget = 1 << 18;
  pose::fuzz::expectTypedErrors([&] {
    if ((data[0] & 2) != 0) {
      pose::v1::InstanceMask mask;
      *mask.mutable_ids() = image;
      pose::v1::MaskLabel* l = mask.add_labels();
      l->set_mask_id(data[0] >> 2);
      l->set_class_name("machine");
      l->set_score(0.5f);
      std::vector<pose::robot::MaskInfo> masks;
      const cv::Mat ids = pose::wire::decodeMasks(mask, {"background", "machine"}, &masks, "masks[0]", kBudget);
      if (ids.type() != CV_32SC1 || static_cast<uint64_t>(ids.total()) > kBudget) std::abort();
    } else {
      const cv::Mat m = pose::wire::decodeImage(image, CV_8UC3, "images[0]", kBudget);
      if (m.type() != CV_8UC3 || static_cast<uint64_t>(m.total()) > kBudget) std::abort();
    }
  });
  return 0;
}
