#pragma once
// Small synthetic worlds with known geometry for tests.
#include "pose/core/rotation.hpp"
#include "pose/raycast/mesh_scene.hpp"

namespace pose::test {

/// Closed empty room with inner extent [-sx/2, sx/2] × [-sy/2, sy/2] × [0, sz], committed.
inline raycast::MeshScene makeBoxRoom(double sx, double sy, double sz) {
  raycast::MeshScene scene;
  scene.addMesh(raycast::makeBoxMesh(Vector3d(sx, sy, sz),
                                     isometryFromYawPitchRoll(Vector3d(0, 0, sz / 2), 0, 0, 0)),
                {0, 0});
  scene.commit();
  return scene;
}

}  // namespace pose::test
