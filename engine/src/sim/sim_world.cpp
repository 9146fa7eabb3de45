#include "pose/sim/sim_world.hpp"

#include <algorithm>
#include <set>

#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"

namespace pose::sim {

raycast::TriangleMesh ObjectSpec::worldMesh() const {
  raycast::TriangleMesh out;
  if (mesh_O) {
    out = *mesh_O;
    for (Vector3f& v : out.vertices) v = v.cwiseProduct(scale.cast<float>());
  } else {
    for (const PartSpec& p : parts) {
      const Vector3d size = p.size_m.cwiseProduct(scale);
      const Isometry3d T_O_P =
          isometryFromYawPitchRoll(p.center_O.cwiseProduct(scale), p.yaw_rad, 0.0, 0.0);
      if (p.shape == PartSpec::Shape::kBox) {
        out.append(raycast::makeBoxMesh(size, T_O_P));
      } else {
        raycast::TriangleMesh cyl = raycast::makeCylinderMesh(size.x() / 2, size.z(), 24);
        cyl.transform(T_O_P);
        out.append(cyl);
      }
    }
  }
  out.transform(pose.isometry());
  return out;
}

double ObjectSpec::topHeight() const { return worldMesh().bounds().max().z(); }

uint16_t SimWorld::classId(const std::string& name) const {
  const auto it = std::find(class_names.begin(), class_names.end(), name);
  if (it == class_names.end()) throw InvalidArgument("scene '" + spec.name + "' has no class '" + name + "'");
  return static_cast<uint16_t>(it - class_names.begin());
}

SimWorld buildWorld(SceneSpec spec) {
  SimWorld world;
  world.spec = std::move(spec);
  const SceneSpec& sp = world.spec;
  std::set<std::string> classes;
  for (const ObjectSpec& o : sp.objects) classes.insert(o.semantic_class);
  world.class_names = {"background"};
  world.class_names.insert(world.class_names.end(), classes.begin(), classes.end());

  const double sx = sp.size_m.x(), sy = sp.size_m.y(), h = sp.height_m, t = sp.wall_thickness_m;
  auto place = [](double x, double y, double z) { return isometryFromYawPitchRoll(Vector3d(x, y, z), 0, 0, 0); };
  // Floor slab below z = 0 and four walls outside the floor, all background.
  world.scene.addMesh(raycast::makeBoxMesh({sx + 2 * t, sy + 2 * t, 0.1}, place(sx / 2, sy / 2, -0.05)), {0, 0});
  world.scene.addMesh(raycast::makeBoxMesh({t, sy + 2 * t, h}, place(-t / 2, sy / 2, h / 2)), {0, 0});
  world.scene.addMesh(raycast::makeBoxMesh({t, sy + 2 * t, h}, place(sx + t / 2, sy / 2, h / 2)), {0, 0});
  world.scene.addMesh(raycast::makeBoxMesh({sx, t, h}, place(sx / 2, -t / 2, h / 2)), {0, 0});
  world.scene.addMesh(raycast::makeBoxMesh({sx, t, h}, place(sx / 2, sy + t / 2, h / 2)), {0, 0});
  for (const ObjectSpec& o : sp.objects) {
    world.object_meshes_W.push_back(o.worldMesh());
    world.scene.addMesh(world.object_meshes_W.back(), {o.instance_id, world.classId(o.semantic_class)});
  }
  world.scene.commit();
  return world;
}

}  // namespace pose::sim
