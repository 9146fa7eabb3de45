// readWholeFile: every engine reader's way into memory, bounded.
#include "pose/core/file_io.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "common/test_tmp.hpp"
#include "pose/core/error.hpp"
#include "pose/map/map_snapshot.hpp"
#include "pose/planning/tsp/tsplib.hpp"
#include "pose/sim/scene_spec.hpp"

namespace pose {
namespace {

std::string errorOf(const std::filesystem::path& p, uint64_t max_bytes) {
  try {
    (void)readWholeFile(p, "test file", max_bytes);
  } catch (const IoError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ReadWholeFile, ReadsARegularFileWhole) {
  const std::filesystem::path p = test::freshTmpDir("file_io") / "bytes.bin";
  std::string bytes = "line\n";
  bytes += std::string(1, '\0') + "after a NUL";
  std::ofstream(p, std::ios::binary) << bytes;
  EXPECT_EQ(readWholeFile(p, "test file", 1024), bytes);
  EXPECT_EQ(readWholeFile(p, "test file", bytes.size()), bytes);  // the bound is inclusive
}

TEST(ReadWholeFile, DevicesFoldersMissingAndOversizedFilesAreNamed) {
  const std::filesystem::path dir = test::freshTmpDir("file_io_bad");
  // /dev/zero never ends: it took all the memory of `pose tsp /dev/zero` and `--tour /dev/zero`.
  EXPECT_EQ(errorOf("/dev/zero", 1024), "test file '/dev/zero' is not a regular file");
  EXPECT_EQ(errorOf(dir, 1024), "test file '" + dir.string() + "' is not a regular file");
  EXPECT_EQ(errorOf(dir / "missing", 1024), "cannot open test file '" + (dir / "missing").string() + "'");
  std::ofstream(dir / "big.txt") << std::string(2000, 'x');
  EXPECT_EQ(errorOf(dir / "big.txt", 1999),
            "test file '" + (dir / "big.txt").string() + "' is 2000 bytes (at most 1999)");
  // The readers say what they were reading.
  EXPECT_THROW(planning::readTsplib("/dev/zero"), IoError);
  EXPECT_THROW(sim::loadSceneFile("/dev/zero"), IoError);
  EXPECT_THROW(map::loadSnapshot("/dev/zero"), IoError);
}

}  // namespace
}  // namespace pose
