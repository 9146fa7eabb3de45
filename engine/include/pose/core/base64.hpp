#pragma once
/// RFC 4648 base64 (standard alphabet, padded): images in data URLs, binary fields of JSON
/// messages (MCAP recordings), binary buffers of the 3D report's data file.
#include <cstddef>
#include <cstdint>
#include <string>

namespace pose {

inline std::string base64Encode(const void* data, size_t n) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* in = static_cast<const uint8_t*>(data);
  std::string out((n + 2) / 3 * 4, '=');
  size_t i = 0, o = 0;
  for (; i + 2 < n; i += 3) {
    const uint32_t v = (uint32_t{in[i]} << 16) | (uint32_t{in[i + 1]} << 8) | in[i + 2];
    out[o++] = kAlphabet[(v >> 18) & 63];
    out[o++] = kAlphabet[(v >> 12) & 63];
    out[o++] = kAlphabet[(v >> 6) & 63];
    out[o++] = kAlphabet[v & 63];
  }
  if (i < n) {
    const uint32_t v = (uint32_t{in[i]} << 16) | (i + 1 < n ? uint32_t{in[i + 1]} << 8 : 0u);
    out[o++] = kAlphabet[(v >> 18) & 63];
    out[o++] = kAlphabet[(v >> 12) & 63];
    if (i + 1 < n) out[o] = kAlphabet[(v >> 6) & 63];
  }
  return out;
}

}  // namespace pose
