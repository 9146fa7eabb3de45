#pragma once
/// Little-endian byte buffers for the engine's binary snapshots (map, object models): a
/// writer of trivially copyable values, and a reader that names the snapshot and the field
/// when the bytes run out.
#include <bit>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>

#include "pose/core/error.hpp"

namespace pose {

static_assert(std::endian::native == std::endian::little,
              "snapshot I/O writes host byte order and assumes little-endian");

class ByteWriter {
 public:
  template <typename T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    putBytes(&value, sizeof(T));
  }
  void putBytes(const void* data, size_t n) { bytes_.append(static_cast<const char*>(data), n); }
  /// uint64 length, then the bytes.
  void putString(std::string_view s) {
    put(static_cast<uint64_t>(s.size()));
    putBytes(s.data(), s.size());
  }
  const std::string& bytes() const { return bytes_; }
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

/// Reads from `bytes` (not owned) starting at `offset`. `what` names the source in errors,
/// e.g. "map snapshot 'a.posemap'"; FormatError "<what> is truncated: ends while reading
/// <field> (<n> bytes in file)".
class ByteReader {
 public:
  ByteReader(std::string_view bytes, size_t offset, std::string what)
      : bytes_(bytes), offset_(offset), what_(std::move(what)) {}
  template <typename T>
  T get(const std::string& field) {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    getBytes(&value, sizeof(T), field);
    return value;
  }
  void getBytes(void* out, size_t n, const std::string& field) {
    require(n, field);
    if (n > 0) std::memcpy(out, bytes_.data() + offset_, n);
    offset_ += n;
  }
  std::string getString(const std::string& field) {
    const auto n = get<uint64_t>(field + " length");
    require(n, field);
    std::string s(bytes_.substr(offset_, n));
    offset_ += n;
    return s;
  }
  size_t offset() const { return offset_; }
  size_t remaining() const { return bytes_.size() - offset_; }
  const std::string& what() const { return what_; }

 private:
  void require(uint64_t n, const std::string& field) const {
    if (n > remaining()) {
      throw FormatError(what_ + " is truncated: ends while reading " + field + " (" + std::to_string(bytes_.size()) +
                        " bytes in file)");
    }
  }

  std::string_view bytes_;
  size_t offset_;
  std::string what_;
};

}  // namespace pose
