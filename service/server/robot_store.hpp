#pragma once
/// A robot's saved state in <state_dir>/robots/<robot_name>/, crash-safe:
///
///   session.json            the manifest: robot, method, frames N, the files below (the commit point)
///   map-<N>.posemap         the occupancy map after N frames
///   objects-<N>.poseobj     its object models (semantic sessions)
///   frames-<first>.wal      the frame log (frame_log.hpp): the frames accepted since
///
/// A snapshot writes and syncs its map and objects under new names, then replaces the
/// manifest atomically (rename, directory synced); only then are the older snapshot files
/// and the log segments it covers removed. A kill at any point leaves either the old
/// manifest with its files and log, or the new one: resume = the manifest's snapshot plus
/// the frames of the log after N, which is exactly the map the server had acknowledged.
/// Folders of the earlier layout (map.posemap, objects.poseobj, session.json without file
/// names) are still read.
///
/// Not thread-safe: the server serialises a robot's snapshots.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "pose/map/occupancy_map.hpp"
#include "pose/semantic/object_map.hpp"
#include "server/frame_log.hpp"

namespace pose::service {

/// A session's state at one frame count, encoded (taken under the session's lock, written
/// outside it).
struct SnapshotBytes {
  uint64_t frames = 0;
  std::string map;
  std::optional<std::string> objects;
  /// robot_name, profile, method, seed (copied into the manifest).
  nlohmann::json info = nlohmann::json::object();
};

class RobotStore {
 public:
  explicit RobotStore(std::filesystem::path dir) : dir_(std::move(dir)) {}
  const std::filesystem::path& dir() const { return dir_; }

  struct Saved {
    map::OccupancyMap map;
    std::optional<semantic::ObjectMap> objects;
    uint64_t frames = 0;
  };
  /// The manifest's snapshot; nullopt when nothing is saved. Objects are read only when
  /// `with_objects`. Throws FormatError naming the file for a corrupt or edited one (e.g.
  /// frames that are not a non-negative integer, a file name that is not the store's).
  std::optional<Saved> load(bool with_objects) const;

  /// What a replay did: the records applied, and why it stopped early ("" when it read
  /// every segment to its end).
  struct Replay {
    uint64_t applied = 0;
    uint64_t last_seq = 0;
    std::string dropped;
  };
  /// Calls apply(record) for each logged frame after `frames`, in order, while they follow
  /// on without a gap. A torn tail (or a missing stretch) ends the replay with `dropped`
  /// saying so; corruption followed by more data throws FormatError naming the file.
  Replay replay(uint64_t frames, const std::function<void(const FrameLogRecord&)>& apply) const;

  /// Writes the snapshot, commits the manifest, then removes older snapshot files and the
  /// log segments it covers (every segment when `drop_all_logs`: after a resume, or when
  /// the session closes). Throws IoError naming the file.
  void commit(const SnapshotBytes& snapshot, bool drop_all_logs = false);
  /// Removes the saved state, manifest first (a fresh OpenSession, CloseSession without
  /// save_snapshot). The vlm/ folder stays.
  void clear();

 private:
  std::filesystem::path dir_;
};

/// Writes `bytes` to `path` whole: a temporary file, fsync, rename, fsync of the folder.
/// Throws IoError naming the file.
void writeFileDurably(const std::filesystem::path& path, std::string_view bytes);

}  // namespace pose::service
