#include "server/frame_log.hpp"

#include <fcntl.h>
#include <sys/uio.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>

#include "pose/core/error.hpp"

namespace pose::service {
namespace {

constexpr char kMagic[8] = {'P', 'O', 'S', 'E', 'W', 'A', 'L', '1'};
constexpr uint32_t kVersion = 1;
constexpr size_t kHeaderBytes = 24;
constexpr size_t kRecordHeaderBytes = 16;  // length, sequence, header CRC

uint32_t crc(const void* data, size_t n, uint32_t seed = 0) {
  return static_cast<uint32_t>(crc32(seed, static_cast<const Bytef*>(data), static_cast<uInt>(n)));
}

/// CRC-32 of a payload of any size (zlib's length is 32-bit).
uint32_t crcOf(std::string_view bytes) {
  uint32_t c = 0;
  for (size_t at = 0; at < bytes.size(); at += 1u << 30) {
    c = crc(bytes.data() + at, std::min<size_t>(1u << 30, bytes.size() - at), c);
  }
  return c;
}

void writeAll(int fd, const iovec* parts, int count, const std::filesystem::path& path) {
  std::vector<iovec> v(parts, parts + count);
  size_t first = 0;
  while (first < v.size()) {
    const ssize_t n = ::writev(fd, v.data() + first, static_cast<int>(v.size() - first));
    if (n < 0) {
      if (errno == EINTR) continue;
      throw IoError("cannot append to '" + path.string() + "': " + std::strerror(errno));
    }
    auto left = static_cast<size_t>(n);
    while (first < v.size() && left >= v[first].iov_len) left -= v[first++].iov_len;
    if (first < v.size()) {
      v[first].iov_base = static_cast<char*>(v[first].iov_base) + left;
      v[first].iov_len -= left;
    }
  }
}

}  // namespace

WalSync walSyncFromName(const std::string& name) {
  if (name == "always") return WalSync::kAlways;
  if (name == "batch") return WalSync::kBatch;
  if (name == "interval") return WalSync::kInterval;
  if (name == "none") return WalSync::kNone;
  throw InvalidArgument("wal sync '" + name + "' is not always, batch, interval or none");
}

const char* walSyncName(WalSync s) {
  switch (s) {
    case WalSync::kAlways: return "always";
    case WalSync::kBatch: return "batch";
    case WalSync::kInterval: return "interval";
    case WalSync::kNone: return "none";
  }
  return "?";
}

std::string frameLogName(uint64_t first_seq) {
  char name[48];
  std::snprintf(name, sizeof(name), "frames-%020llu.wal", static_cast<unsigned long long>(first_seq));
  return name;
}

std::vector<std::pair<uint64_t, std::filesystem::path>> listFrameLogs(const std::filesystem::path& dir) {
  std::vector<std::pair<uint64_t, std::filesystem::path>> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() != 31 || name.rfind("frames-", 0) != 0 || name.substr(27) != ".wal") continue;
    // Ours are %020llu of a uint64_t; 20 digits past its range (or not digits) are not ours.
    // from_chars, not stoull: that would throw out_of_range at a stray name in the folder.
    const char* digits = name.data() + 7;
    uint64_t first = 0;
    const auto [end, err] = std::from_chars(digits, digits + 20, first);
    if (err != std::errc() || end != digits + 20) continue;
    out.emplace_back(first, e.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

FrameLogWriter::FrameLogWriter(const std::filesystem::path& dir, uint64_t first_seq)
    : path_(dir / frameLogName(first_seq)), next_seq_(first_seq) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw IoError("cannot create '" + path_.string() + "': " + std::strerror(errno));
  char header[kHeaderBytes] = {};
  std::memcpy(header, kMagic, 8);
  std::memcpy(header + 8, &kVersion, 4);
  std::memcpy(header + 16, &first_seq, 8);
  const iovec part{header, kHeaderBytes};
  writeAll(fd_, &part, 1, path_);
  bytes_ = kHeaderBytes;
  dirty_ = true;
  sync();
}

FrameLogWriter::~FrameLogWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void FrameLogWriter::append(uint64_t seq, std::string_view payload) {
  if (seq != next_seq_) {
    throw std::logic_error("FrameLogWriter: record " + std::to_string(seq) + " after " + std::to_string(next_seq_ - 1));
  }
  if (payload.size() > kMaxFrameLogPayload) throw IoError("a frame of " + std::to_string(payload.size()) + " bytes is too large to log");
  char head[kRecordHeaderBytes];
  const auto length = static_cast<uint32_t>(payload.size());
  std::memcpy(head, &length, 4);
  std::memcpy(head + 4, &seq, 8);
  const uint32_t head_crc = crc(head, 12);
  std::memcpy(head + 12, &head_crc, 4);
  const uint32_t body_crc = crcOf(payload);
  const iovec parts[3] = {{head, kRecordHeaderBytes},
                          {const_cast<char*>(payload.data()), payload.size()},
                          {const_cast<uint32_t*>(&body_crc), 4}};
  writeAll(fd_, parts, 3, path_);
  bytes_ += kRecordHeaderBytes + payload.size() + 4;
  ++next_seq_;
  dirty_ = true;
}

void FrameLogWriter::sync() {
  if (!dirty_) return;
  if (::fdatasync(fd_) != 0) throw IoError("cannot sync '" + path_.string() + "': " + std::strerror(errno));
  dirty_ = false;
}

FrameLogReader::FrameLogReader(std::istream& in, std::string source) : in_(in), source_(std::move(source)) {
  std::string header(kHeaderBytes, '\0');
  in_.read(header.data(), static_cast<std::streamsize>(kHeaderBytes));
  const auto got = static_cast<size_t>(in_.gcount());
  if (got < kHeaderBytes) {
    header.resize(got);
    (void)tornOrCorrupt(header, "an incomplete segment header");
    torn_reason_ = "the segment header is incomplete (" + std::to_string(got) + " bytes): no frames in it";
    return;
  }
  uint32_t version = 0;
  std::memcpy(&version, header.data() + 8, 4);
  if (header.compare(0, 8, kMagic, 8) != 0) throw FormatError(source_ + " is not a frame log (no POSEWAL1 header)");
  if (version != kVersion) {
    throw FormatError(source_ + " has frame log version " + std::to_string(version) + "; this server reads version " +
                      std::to_string(kVersion));
  }
  std::memcpy(&first_seq_, header.data() + 16, 8);
  expected_seq_ = first_seq_;
  offset_ = kHeaderBytes;
}

bool FrameLogReader::tornOrCorrupt(const std::string& have, const std::string& what) {
  // Torn: nothing but zeros from here to the end (a crash within the last write, or a file
  // system that extended the file with zeros).
  bool zeros = std::all_of(have.begin(), have.end(), [](char c) { return c == 0; });
  const bool prefix_only = in_.peek() == std::char_traits<char>::eof();
  char buf[4096];
  while (zeros && in_) {
    in_.read(buf, sizeof(buf));
    zeros = std::all_of(buf, buf + in_.gcount(), [](char c) { return c == 0; });
  }
  if (!prefix_only && !zeros) {
    throw FormatError(source_ + " is corrupt at byte " + std::to_string(offset_) + ": " + what +
                      ", and more data follows");
  }
  torn_ = true;
  return false;
}

bool FrameLogReader::next(FrameLogRecord* record) {
  if (torn_) return false;
  std::string head(kRecordHeaderBytes, '\0');
  in_.read(head.data(), static_cast<std::streamsize>(kRecordHeaderBytes));
  const auto got = static_cast<size_t>(in_.gcount());
  if (got == 0) return false;  // the clean end
  const std::string at = "record " + std::to_string(expected_seq_) + " at byte " + std::to_string(offset_);
  if (got < kRecordHeaderBytes) {
    head.resize(got);
    tornOrCorrupt(head, "an incomplete record header");
    torn_reason_ = at + ": its header is cut short (" + std::to_string(got) + " of 16 bytes)";
    return false;
  }
  uint32_t length = 0, head_crc = 0;
  uint64_t seq = 0;
  std::memcpy(&length, head.data(), 4);
  std::memcpy(&seq, head.data() + 4, 8);
  std::memcpy(&head_crc, head.data() + 12, 4);
  if (crc(head.data(), 12) != head_crc || length > kMaxFrameLogPayload) {
    tornOrCorrupt(head, "a record header fails its CRC");
    torn_reason_ = at + ": the record header fails its CRC and only zeros (or nothing) follow";
    return false;
  }
  if (seq != expected_seq_) {
    throw FormatError(source_ + " is corrupt at byte " + std::to_string(offset_) + ": record " + std::to_string(seq) +
                      " where record " + std::to_string(expected_seq_) + " belongs");
  }
  record->seq = seq;
  record->payload.clear();
  // In chunks: memory follows the bytes that are there, not the length a header claims.
  bool whole_payload = true;
  while (record->payload.size() < length) {
    const size_t chunk = std::min<size_t>(1u << 20, length - record->payload.size());
    const size_t old = record->payload.size();
    record->payload.resize(old + chunk);
    in_.read(record->payload.data() + old, static_cast<std::streamsize>(chunk));
    if (static_cast<size_t>(in_.gcount()) != chunk) {
      whole_payload = false;
      break;
    }
  }
  uint32_t body_crc = 0;
  if (whole_payload) in_.read(reinterpret_cast<char*>(&body_crc), 4);
  if (!whole_payload || in_.gcount() != 4) {
    torn_ = true;  // the stream ended inside the record: the write was cut short
    torn_reason_ = at + ": cut short (" + std::to_string(length) + " payload bytes declared)";
    return false;
  }
  if (crcOf(record->payload) != body_crc) {
    if (in_.peek() != std::char_traits<char>::eof()) {
      throw FormatError(source_ + " is corrupt at byte " + std::to_string(offset_) + ": record " +
                        std::to_string(seq) + " fails its payload CRC, and more data follows");
    }
    torn_ = true;
    torn_reason_ = at + ": the last record fails its payload CRC";
    return false;
  }
  offset_ += kRecordHeaderBytes + length + 4;
  ++expected_seq_;
  return true;
}

}  // namespace pose::service
