#pragma once
/// The built-in test world of the engine: a closed 12 × 8 × 3 m room with crates, a rack and
/// a pillar, plus a fixed loop trajectory for the LiDAR. Used by `pose demo`, the engine
/// tests and the microbenchmarks, so that all three measure the same scans.
#include <vector>

#include "pose/core/types.hpp"
#include "pose/raycast/mesh_scene.hpp"

namespace pose::sim {

struct DemoWorld {
  raycast::MeshScene scene;           ///< committed
  AlignedBox3d room_W;                ///< inner extent of the room (floor at z = 0)
  std::vector<Isometry3d> trajectory; ///< sensor poses T_W_S along the loop
};

/// Builds the world; `num_poses` poses evenly spaced on an elliptic loop at sensor height
/// 0.7 m, yaw along the direction of travel.
DemoWorld makeDemoWorld(int num_poses = 24);

}  // namespace pose::sim
