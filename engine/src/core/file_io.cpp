#include "pose/core/file_io.hpp"

#include <fstream>
#include <system_error>

#include "pose/core/error.hpp"

namespace pose {

std::string readWholeFile(const std::filesystem::path& path, const std::string& what, uint64_t max_bytes) {
  const std::string named = what + " '" + path.string() + "'";
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw IoError("cannot open " + named);
  if (!std::filesystem::is_regular_file(status)) throw IoError(named + " is not a regular file");
  const uintmax_t size = std::filesystem::file_size(path, ec);
  if (ec) throw IoError("cannot open " + named + ": " + ec.message());
  if (size > max_bytes) {
    throw IoError(named + " is " + std::to_string(size) + " bytes (at most " + std::to_string(max_bytes) + ")");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open " + named);
  std::string bytes(static_cast<size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  bytes.resize(static_cast<size_t>(in.gcount()));  // a file that shrank meanwhile
  if (in.bad()) throw IoError("cannot read " + named);
  return bytes;
}

}  // namespace pose
