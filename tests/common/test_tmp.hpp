#pragma once
// A fresh scratch folder per test under POSE_TEST_TMP (set by ctest; /tmp otherwise).
#include <cstdlib>
#include <filesystem>
#include <string>

namespace pose::test {

inline std::filesystem::path freshTmpDir(const std::string& name) {
  const char* base = std::getenv("POSE_TEST_TMP");
  const std::filesystem::path d = std::filesystem::path(base ? base : "/tmp") / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace pose::test
