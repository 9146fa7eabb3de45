// A robot's saved state as a resume reads it from disk (server/robot_store.hpp): the
// manifest session.json (frame count, file names) and the snapshot it names. The input is
// split at the first NUL: the manifest's text, then the map file's bytes.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "fuzz_support.hpp"
#include "server/robot_store.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("pose_fuzz_robot_store_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string input = pose::fuzz::bytes(data, size);
  const size_t split = std::min(input.find('\0'), input.size());
  std::ofstream(dir / "session.json", std::ios::binary) << input.substr(0, split);
  const std::string map = split < input.size() ? input.substr(split + 1) : std::string();
  std::ofstream(dir / "map-00000000000000000003.posemap", std::ios::binary) << map;
  std::ofstream(dir / "map.posemap", std::ios::binary) << map;
  pose::fuzz::expectTypedErrors([&] {
    const auto saved = pose::service::RobotStore(dir).load(true);
    if (saved && saved->frames > (uint64_t{1} << 53)) std::abort();  // frame counts are validated
  });
  return 0;
}
