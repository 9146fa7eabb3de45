#include "server/robot_store.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <regex>

#include "pose/core/error.hpp"
#include "pose/core/file_io.hpp"
#include "pose/map/map_snapshot.hpp"
#include "pose/semantic/object_snapshot.hpp"

namespace pose::service {
namespace fs = std::filesystem;
namespace {

constexpr int kManifestFormat = 2;

std::string generationName(const char* stem, uint64_t frames, const char* ext) {
  char name[64];
  std::snprintf(name, sizeof(name), "%s-%020llu.%s", stem, static_cast<unsigned long long>(frames), ext);
  return name;
}

std::string readWhole(const fs::path& path) {
  return readWholeFile(path, "saved robot state", kMaxBinaryFileBytes);
}

void syncFolder(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw IoError("cannot open the folder '" + dir.string() + "': " + std::strerror(errno));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw IoError("cannot sync the folder '" + dir.string() + "': " + std::strerror(errno));
}

/// A file name the manifest gives: one of the store's own (no folders, no other files).
std::string storeFile(const nlohmann::json& j, const char* key, const std::regex& pattern, const fs::path& manifest) {
  const auto it = j.find(key);
  if (it == j.end() || it->is_null()) return "";
  if (!it->is_string() || !std::regex_match(it->get<std::string>(), pattern)) {
    throw FormatError("'" + manifest.string() + "': " + key + " is not a file name of this store");
  }
  return it->get<std::string>();
}

}  // namespace

void writeFileDurably(const fs::path& path, std::string_view bytes) {
  const fs::path tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw IoError("cannot write '" + tmp.string() + "': " + std::strerror(errno));
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      throw IoError("cannot write '" + tmp.string() + "': " + std::strerror(e));
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) throw IoError("cannot sync '" + tmp.string() + "': " + std::strerror(errno));
  fs::rename(tmp, path);
  syncFolder(path.parent_path());
}

std::optional<RobotStore::Saved> RobotStore::load(bool with_objects) const {
  static const std::regex kMapName("map-[0-9]{20}\\.posemap");
  static const std::regex kObjectsName("objects-[0-9]{20}\\.poseobj");
  const fs::path manifest = dir_ / "session.json";
  std::string map_file = "map.posemap", objects_file = "objects.poseobj";  // the earlier layout
  uint64_t frames = 0;
  if (fs::exists(manifest)) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(readWhole(manifest));
    } catch (const nlohmann::json::exception& e) {
      throw FormatError("'" + manifest.string() + "' is not valid JSON: " + e.what());
    }
    if (!j.is_object()) throw FormatError("'" + manifest.string() + "' is not a JSON object");
    if (j.contains("frames")) {
      const nlohmann::json& f = j["frames"];
      if (!f.is_number_unsigned() || f.get<uint64_t>() > (uint64_t{1} << 53)) {
        throw FormatError("'" + manifest.string() + "': frames must be a non-negative integer (got " + f.dump() + ")");
      }
      frames = f.get<uint64_t>();
    }
    if (j.contains("map_file")) {
      map_file = storeFile(j, "map_file", kMapName, manifest);
      objects_file = storeFile(j, "objects_file", kObjectsName, manifest);
      if (map_file.empty()) throw FormatError("'" + manifest.string() + "': map_file is not set");
    }
  }
  if (!fs::exists(dir_ / map_file)) {
    if (fs::exists(manifest) && map_file != "map.posemap") {
      throw FormatError("'" + manifest.string() + "' names '" + map_file + "', which is missing");
    }
    return std::nullopt;
  }
  Saved s{map::loadSnapshot(dir_ / map_file), std::nullopt, frames};
  if (with_objects && !objects_file.empty() && fs::exists(dir_ / objects_file)) {
    s.objects.emplace(semantic::decodeObjects(readWhole(dir_ / objects_file), (dir_ / objects_file).string()));
  }
  return s;
}

RobotStore::Replay RobotStore::replay(uint64_t frames, const std::function<void(const FrameLogRecord&)>& apply) const {
  Replay r;
  r.last_seq = frames;
  for (const auto& [first, path] : listFrameLogs(dir_)) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError("cannot read '" + path.string() + "'");
    FrameLogReader reader(in, "frame log '" + path.string() + "'");
    if (reader.torn() && reader.firstSeq() == 0) {  // a segment whose header never made it
      continue;
    }
    if (reader.firstSeq() > r.last_seq + 1) {
      r.dropped = "frames " + std::to_string(r.last_seq + 1) + " to " + std::to_string(reader.firstSeq() - 1) +
                  " are missing from the log (the next segment starts at " + std::to_string(reader.firstSeq()) + ")";
      return r;
    }
    FrameLogRecord record;
    while (reader.next(&record)) {
      if (record.seq <= r.last_seq) continue;  // covered by the snapshot
      apply(record);
      r.last_seq = record.seq;
      ++r.applied;
    }
    if (reader.torn()) {
      r.dropped = "'" + path.string() + "': " + reader.tornReason();
      return r;
    }
  }
  return r;
}

void RobotStore::commit(const SnapshotBytes& s, bool drop_all_logs) {
  fs::create_directories(dir_);
  const std::string map_file = generationName("map", s.frames, "posemap");
  const std::string objects_file = s.objects ? generationName("objects", s.frames, "poseobj") : "";
  writeFileDurably(dir_ / map_file, s.map);
  if (s.objects) writeFileDurably(dir_ / objects_file, *s.objects);
  nlohmann::json j = s.info;
  j["format"] = kManifestFormat;
  j["frames"] = s.frames;
  j["map_file"] = map_file;
  if (s.objects) j["objects_file"] = objects_file;
  j["saved_unix_ms"] = std::chrono::duration_cast<std::chrono::milliseconds>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count();
  writeFileDurably(dir_ / "session.json", j.dump(2) + "\n");  // the commit point
  // Committed: what it replaces can go.
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    const std::string name = e.path().filename().string();
    const bool old_map = (name.rfind("map-", 0) == 0 && name != map_file) || name == "map.posemap";
    const bool old_objects = (name.rfind("objects-", 0) == 0 && name != objects_file) || name == "objects.poseobj";
    if (old_map || old_objects) fs::remove(e.path(), ec);
  }
  for (const auto& [first, path] : listFrameLogs(dir_)) {
    if (drop_all_logs || first <= s.frames) fs::remove(path, ec);
  }
}

void RobotStore::clear() {
  std::error_code ec;
  fs::remove(dir_ / "session.json", ec);  // first: without it nothing below is resumed
  for (const auto& e : fs::directory_iterator(dir_, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("map", 0) == 0 || name.rfind("objects", 0) == 0 || name.rfind("frames-", 0) == 0) {
      fs::remove(e.path(), ec);
    }
  }
}

}  // namespace pose::service
