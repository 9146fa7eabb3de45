#include "pose/sim/demo_world.hpp"

#include <cmath>

#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"

namespace pose::sim {
namespace {

Isometry3d placed(double x, double y, double z, double yaw_rad) {
  return isometryFromYawPitchRoll(Vector3d(x, y, z), yaw_rad, 0.0, 0.0);
}

}  // namespace

DemoWorld makeDemoWorld(int num_poses) {
  requireArgument(num_poses >= 1, "makeDemoWorld", "num_poses", num_poses, "must be >= 1");
  DemoWorld world;
  const Vector3d room_size(12.0, 8.0, 3.0);
  world.room_W = AlignedBox3d(Vector3d(-6.0, -4.0, 0.0), Vector3d(6.0, 4.0, 3.0));

  using raycast::makeBoxMesh;
  raycast::MeshScene& scene = world.scene;
  // Room shell: the sensor is inside, so rays hit the inner faces of one box.
  scene.addMesh(makeBoxMesh(room_size, placed(0.0, 0.0, 1.5, 0.0)), {0, 0});
  // Crates of several heights (instance ids 1..4, class 1 = crate).
  scene.addMesh(makeBoxMesh({1.2, 1.0, 1.0}, placed(-3.5, 2.2, 0.5, 0.3)), {1, 1});
  scene.addMesh(makeBoxMesh({1.0, 1.0, 2.2}, placed(3.8, -2.3, 1.1, 0.0)), {2, 1});
  scene.addMesh(makeBoxMesh({0.8, 0.8, 0.6}, placed(1.0, 2.6, 0.3, 0.7)), {3, 1});
  scene.addMesh(makeBoxMesh({1.5, 0.7, 1.4}, placed(-1.5, -2.8, 0.7, -0.2)), {4, 1});
  // A storage rack along the east wall (class 2) and a round pillar (class 3).
  scene.addMesh(makeBoxMesh({0.6, 4.0, 2.6}, placed(5.5, 1.0, 1.3, 0.0)), {5, 2});
  raycast::TriangleMesh pillar = raycast::makeCylinderMesh(0.25, 3.0, 32);
  pillar.transform(placed(0.0, 0.0, 1.5, 0.0));
  scene.addMesh(pillar, {6, 3});
  scene.commit();

  // Elliptic loop around the pillar.
  constexpr double kSensorHeightM = 0.7;
  world.trajectory.reserve(num_poses);
  for (int i = 0; i < num_poses; ++i) {
    const double a = 2.0 * kPi * i / num_poses;
    const double x = 3.0 * std::cos(a), y = 1.6 * std::sin(a);
    const double yaw = std::atan2(1.6 * std::cos(a), -3.0 * std::sin(a));
    world.trajectory.push_back(placed(x, y, kSensorHeightM, yaw));
  }
  return world;
}

}  // namespace pose::sim
