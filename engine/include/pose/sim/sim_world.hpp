#pragma once
/// A loaded scene turned into a ray-castable world: floor slab, perimeter walls and every
/// object as an Embree geometry labelled with its instance id and semantic class.
#include <map>
#include <string>
#include <vector>

#include "pose/raycast/mesh_scene.hpp"
#include "pose/sim/scene_spec.hpp"

namespace pose::sim {

struct SimWorld {
  SceneSpec spec;
  raycast::MeshScene scene;                          ///< committed
  std::vector<raycast::TriangleMesh> object_meshes_W;  ///< parallel to spec.objects
  std::vector<std::string> class_names;              ///< class id k is class_names[k]; 0 = background
  uint16_t classId(const std::string& name) const;
};

/// Builds the world (floor and walls are background: instance 0, class 0).
SimWorld buildWorld(SceneSpec spec);

}  // namespace pose::sim
