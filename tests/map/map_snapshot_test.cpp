#include "pose/map/map_snapshot.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>

#include "pose/core/error.hpp"

namespace pose::map {
namespace {

std::filesystem::path tempDir() {
  const char* env = std::getenv("POSE_TEST_TMP");
  std::filesystem::path dir = env ? env : std::filesystem::temp_directory_path() / "pose_test";
  dir /= "snapshot";
  std::filesystem::create_directories(dir);
  return dir;
}

std::vector<char> readBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const std::filesystem::path& p, const std::vector<char>& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

OccupancyMap randomMap() {
  OccupancyMapOptions o;
  o.resolution_m = 0.05;
  o.prob_hit = 0.8;
  OccupancyMap map(o);
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> coord(-60, 60);
  std::bernoulli_distribution hit(0.4);
  for (int i = 0; i < 5000; ++i) map.update({coord(rng), coord(rng), coord(rng)}, hit(rng));
  return map;
}

std::string errorOf(const std::filesystem::path& p) {
  try {
    (void)loadSnapshot(p);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

TEST(MapSnapshotTest, RoundTripRestoresEveryVoxelAndOptions) {
  const OccupancyMap map = randomMap();
  const auto path = tempDir() / "roundtrip.posemap";
  saveSnapshot(map, path);
  const OccupancyMap loaded = loadSnapshot(path);
  EXPECT_EQ(loaded.resolution(), map.resolution());
  EXPECT_EQ(loaded.options().prob_hit, map.options().prob_hit);
  ASSERT_EQ(loaded.numBlocks(), map.numBlocks());
  for (const BlockIndex& b : map.sortedBlockIndices()) {
    const OccupancyBlock* lb = loaded.findBlock(b);
    ASSERT_NE(lb, nullptr);
    ASSERT_EQ(lb->log_odds(), map.findBlock(b)->log_odds());
  }
  // Same map, same bytes.
  const auto again = tempDir() / "roundtrip2.posemap";
  saveSnapshot(loaded, again);
  EXPECT_EQ(readBytes(path), readBytes(again));
}

TEST(MapSnapshotTest, RefusesForeignTruncatedCorruptAndNewerFiles) {
  const auto dir = tempDir();
  saveSnapshot(randomMap(), dir / "good.posemap");
  const std::vector<char> good = readBytes(dir / "good.posemap");

  writeBytes(dir / "foreign.posemap", std::vector<char>{'P', 'L', 'Y', '\n', 'x', 'y'});
  EXPECT_NE(errorOf(dir / "foreign.posemap").find("bad magic"), std::string::npos);

  for (size_t cut : {size_t{10}, size_t{60}, good.size() / 2, good.size() - 1}) {
    writeBytes(dir / "truncated.posemap", std::vector<char>(good.begin(), good.begin() + cut));
    const std::string e = errorOf(dir / "truncated.posemap");
    EXPECT_NE(e.find("truncated"), std::string::npos) << "cut at " << cut << ": " << e;
    EXPECT_NE(e.find("truncated.posemap"), std::string::npos) << e;
  }

  std::vector<char> corrupt = good;
  corrupt[good.size() / 2] ^= 0x5a;
  writeBytes(dir / "corrupt.posemap", corrupt);
  EXPECT_NE(errorOf(dir / "corrupt.posemap").find("checksum"), std::string::npos);

  std::vector<char> newer = good;
  newer[8] = 99;  // version field follows the 8-byte magic
  writeBytes(dir / "newer.posemap", newer);
  EXPECT_NE(errorOf(dir / "newer.posemap").find("version 99"), std::string::npos);

  EXPECT_THROW((void)loadSnapshot(dir / "does_not_exist.posemap"), IoError);
}

}  // namespace
}  // namespace pose::map
