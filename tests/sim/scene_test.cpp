#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "pose/core/error.hpp"
#include "pose/sensors/omni_camera.hpp"
#include "pose/sim/scene_solids.hpp"
#include "pose/sim/scene_spec.hpp"
#include "pose/sim/sim_world.hpp"
#include "pose/sim/spot.hpp"
#include "pose/methods/profile.hpp"

namespace pose::sim {
namespace {

std::string tmpDir() {
  const char* env = std::getenv("POSE_TEST_TMP");
  const std::string dir = std::string(env ? env : "/tmp") + "/scene_test";
  std::filesystem::create_directories(dir);
  return dir;
}

struct Expected {
  std::string name;
  double sx, sy;
  size_t targets;
  double target_height_m;  ///< "about" this tall (the tallest, for the machine shop)
};

TEST(BuiltinScenes, LoadWithThePapersSizesAndTargets) {
  const std::vector<Expected> expected = {{"warehouse", 39, 57, 7, 3.9},
                                          {"factory_a", 30, 30, 5, 4.0},
                                          {"factory_b", 36, 25, 4, 4.0},
                                          {"machine_shop", 11.7, 18, 5, 2.5}};
  for (const Expected& e : expected) {
    SCOPED_TRACE(e.name);
    const SceneSpec s = loadBuiltinScene(e.name);
    EXPECT_EQ(s.name, e.name);
    EXPECT_DOUBLE_EQ(s.size_m.x(), e.sx);
    EXPECT_DOUBLE_EQ(s.size_m.y(), e.sy);
    size_t targets = 0;
    double tallest = 0.0;
    for (const ObjectSpec& o : s.objects) {
      if (!o.target) continue;
      ++targets;
      tallest = std::max(tallest, o.topHeight());
      if (e.name != "machine_shop") {  // "all about 4.0 m" / "about 3.9 m": within 10 %
        EXPECT_NEAR(o.topHeight(), e.target_height_m, 0.1 * e.target_height_m) << o.name;
      }
    }
    EXPECT_EQ(targets, e.targets);
    EXPECT_NEAR(tallest, e.target_height_m, 0.1 * e.target_height_m);
  }
  EXPECT_EQ(loadBuiltinScene("machine_shop").profile, "real");
  EXPECT_DOUBLE_EQ(loadBuiltinScene("machine_shop").height_m, 3.0);
}

TEST(BuiltinScenes, TargetTopsLieAboveTheLevelSensorBandAtEveryStandoff) {
  // The paper's premise (Sec. V-A): from every candidate viewpoint — N_s = 8 sectors on rays
  // from the object centroid at the standoffs D of the scene's profile — the top face of every
  // target lies above the level LiDAR's upper beam (+22.5°). (Not in the depot, whose 1–2 m
  // targets are there to test the opposite.)
  for (const std::string name : {"warehouse", "factory_a", "factory_b", "machine_shop"}) {
    const SceneSpec s = loadBuiltinScene(name);
    const SpotParams spot = methods::builtinProfile(s.profile).spot;
    const std::vector<double> standoffs =
        s.profile == "real" ? std::vector<double>{1.2, 1.8, 2.4} : std::vector<double>{3.0, 4.0, 5.0};
    const double sensor_z = spot.body_height_m + spot.lidar_offset_B.z();
    const double band_top = 22.5 * kDegToRad;
    for (const ObjectSpec& o : s.objects) {
      if (!o.target) continue;
      const raycast::TriangleMesh mesh = o.worldMesh();
      const AlignedBox3f box = mesh.bounds();
      const Eigen::Vector2d centroid = box.center().head<2>().cast<double>();
      for (int sector = 0; sector < 8; ++sector) {
        const double a = 2 * kPi * (sector + 0.5) / 8;
        for (double d : standoffs) {
          const Eigen::Vector2d v = centroid + d * Eigen::Vector2d(std::cos(a), std::sin(a));
          for (const Vector3f& p : mesh.vertices) {
            if (p.z() < box.max().z() - 0.05f) continue;  // top face only
            const double horizontal = (p.head<2>().cast<double>() - v).norm();
            const double elevation = std::atan2(p.z() - sensor_z, horizontal);
            EXPECT_GT(elevation, band_top) << name << " " << o.name << " sector " << sector << " d " << d;
          }
        }
      }
    }
  }
}

TEST(BuiltinScenes, TheDepotIsBuiltFromClosedMeshesWithGoodsTouchingAndLowTargets) {
  const SceneSpec s = loadBuiltinScene("depot");
  const SimWorld w = buildWorld(s);
  size_t targets = 0;
  std::map<std::string, AlignedBox3f> boxes;
  for (size_t i = 0; i < s.objects.size(); ++i) {
    const ObjectSpec& o = s.objects[i];
    boxes[o.name] = w.object_meshes_W[i].bounds();
    if (o.semantic_class == "pillar" || o.semantic_class == "workbench") continue;
    SCOPED_TRACE(o.name);
    ASSERT_TRUE(o.mesh_O != nullptr);  // shelves and pallets come from the mesh files
    const MeshComponents c = splitComponents(w.object_meshes_W[i]);
    EXPECT_TRUE(c.open.empty());
    EXPECT_GT(c.closed.size(), 4u);
    if (!o.target) continue;
    ++targets;
    EXPECT_GE(o.topHeight(), 1.0);
    EXPECT_LE(o.topHeight(), 2.0);
  }
  EXPECT_EQ(targets, 6u);
  for (const ObjectSpec& o : s.objects) {
    if (o.name == "stack_pair_mid") {
      EXPECT_NE(o.mesh_frame.find("Y_UP (the glTF convention)"), std::string::npos) << o.mesh_frame;
    }
    if (o.name == "stack_wall") {
      EXPECT_NE(o.mesh_frame.find("Z_UP (assumed"), std::string::npos) << o.mesh_frame;
    }
  }
  constexpr float kTouchM = 2e-3f;
  EXPECT_NEAR(boxes["stack_wall"].min().y(), 0.0f, kTouchM);                                    // the south wall
  EXPECT_NEAR(boxes["stack_corner"].max().x(), 24.0f, kTouchM);                                 // the east wall
  EXPECT_NEAR(boxes["stack_corner"].min().y(), 0.0f, kTouchM);                                  // and the south one
  EXPECT_NEAR(boxes["stack_pair_low"].max().x(), boxes["stack_pair_mid"].min().x(), kTouchM);   // each other
  EXPECT_NEAR(boxes["stack_row_end"].min().x(), boxes["shelf_c"].max().x(), kTouchM);           // a shelf's end
  EXPECT_NEAR(boxes["shelf_a"].max().y(), 16.0f, kTouchM);                                      // the north wall
  // Shelf aisles of 1.6 m, between the rows' boxes.
  EXPECT_NEAR(boxes["shelf_a"].min().y() - boxes["shelf_b"].max().y(), 1.6f, 0.01f);
  EXPECT_NEAR(boxes["shelf_b"].min().y() - boxes["shelf_c"].max().y(), 1.6f, 0.01f);
}

TEST(BuiltinScenes, BuildIntoARayCastableWorldWithLabels) {
  const SimWorld w = buildWorld(loadBuiltinScene("factory_a"));
  const ObjectSpec* forklift = nullptr;
  for (const ObjectSpec& o : w.spec.objects)
    if (o.name == "forklift_1") forklift = &o;
  ASSERT_NE(forklift, nullptr);
  // A ray from 4 m away at chassis height towards the forklift hits it.
  const Vector3f target(static_cast<float>(forklift->pose.x_m), static_cast<float>(forklift->pose.y_m), 0.5f);
  const Vector3f origin = target + Vector3f(-4.0f, 0.0f, 0.0f);
  const raycast::MeshHit hit = w.scene.castRay(origin, target - origin, 10.0f);
  ASSERT_TRUE(hit.hit());
  EXPECT_EQ(hit.instance_id, forklift->instance_id);
  EXPECT_EQ(w.class_names[hit.semantic_class], "forklift");
  // The perimeter wall is background.
  const raycast::MeshHit wall = w.scene.castRay(Vector3f(1, 1, 1), Vector3f(-1, 0, 0), 5.0f);
  ASSERT_TRUE(wall.hit());
  EXPECT_EQ(wall.instance_id, 0u);
  EXPECT_NEAR(wall.distance_m, 1.0f, 1e-4f);
}

TEST(BuiltinScenes, EverySceneBuildsAndRendersFromItsStart) {
  for (const std::string& name : builtinSceneNames()) {
    SCOPED_TRACE(name);
    const SimWorld w = buildWorld(loadBuiltinScene(name));
    const SpotParams spot = methods::builtinProfile(w.spec.profile).spot;
    const PlanarPose& s0 = w.spec.starts.front();
    EXPECT_FALSE(footprintCollides(w.scene, spot, s0.x_m, s0.y_m, s0.yaw_rad));
    const robot::BodyState st{s0.x_m, s0.y_m, s0.yaw_rad, 0, 0};
    const sensors::Panorama pano(256, 128);
    const sensors::CameraFrame f = pano.render(w.scene, sim::cameraPose(st, spot));
    int objects = 0;
    for (int v = 0; v < f.instance.rows; ++v)
      for (int u = 0; u < f.instance.cols; ++u) objects += f.instance.at<int32_t>(v, u) != 0;
    EXPECT_GT(objects, 100) << "the start view shows no objects";
  }
}

std::string message(const std::string& yaml) {
  try {
    parseScene(yaml, "bad.yaml", tmpDir());
  } catch (const FormatError& e) {
    return e.what();
  }
  return "no error";
}

constexpr const char* kHeader = "name: t\nsize: [10, 10]\nheight: 4\nstarts: [{x: 1, y: 1}]\n";

TEST(SceneFiles, BadScenesNameTheFileAndTheObject) {
  const std::string dup = std::string(kHeader) +
                          "objects:\n  - {name: a, id: 3, class: c, box: [1, 1, 1], pose: {x: 5, y: 5}}\n"
                          "  - {name: b, id: 3, class: c, box: [1, 1, 1], pose: {x: 2, y: 2}}\n";
  EXPECT_NE(message(dup).find("bad.yaml"), std::string::npos);
  EXPECT_NE(message(dup).find("object 'b': instance id 3 is already used by 'a'"), std::string::npos);
  const std::string outside = std::string(kHeader) +
                              "objects:\n  - {name: far, id: 1, class: c, box: [1, 1, 1], pose: {x: 9.8, y: 5}}\n";
  EXPECT_NE(message(outside).find("object 'far': lies outside the scene bounds"), std::string::npos);
  const std::string missing = std::string(kHeader) +
                              "objects:\n  - {name: m, id: 1, class: c, mesh: nowhere.obj, pose: {x: 5, y: 5}}\n";
  EXPECT_NE(message(missing).find("object 'm': mesh file"), std::string::npos);
  EXPECT_NE(message(missing).find("does not exist"), std::string::npos);
  const std::string unknown_key = std::string(kHeader) +
                                  "objects:\n  - {name: k, id: 1, class: c, box: [1, 1, 1], colour: red, pose: {x: 5, y: 5}}\n";
  EXPECT_NE(message(unknown_key).find("object 'k': unknown key 'colour'"), std::string::npos);
  const std::string no_template = std::string(kHeader) +
                                  "objects:\n  - {name: t1, id: 1, template: ghost, pose: {x: 5, y: 5}}\n";
  EXPECT_NE(message(no_template).find("unknown template 'ghost'"), std::string::npos);
  EXPECT_NE(message("name: x\nsize: [10]\n").find("'size' must be [sx, sy]"), std::string::npos);
  EXPECT_NE(message("name: [unclosed\n").find("not valid YAML"), std::string::npos);
  EXPECT_THROW(loadSceneFile("/nonexistent/scene.yaml"), IoError);
  EXPECT_THROW(loadBuiltinScene("atlantis"), InvalidArgument);
}

// 100 km a side, or 100 km high, passed the loader and then took the machine's memory in
// the ground truth (bad_alloc under a 6 GB ulimit).
TEST(SceneFiles, AScenePastABuildingsSizeIsRefused) {
  const std::string wide = "name: w\nsize: [100000, 10]\nheight: 4\nstarts: [{x: 1, y: 1}]\n";
  EXPECT_NE(message(wide).find("'size' must be at most 1000 m a side"), std::string::npos) << message(wide);
  const std::string tall = "name: t\nsize: [20, 20]\nheight: 100000\nstarts: [{x: 1, y: 1}]\n";
  EXPECT_NE(message(tall).find("'height' must be at most 100 m"), std::string::npos) << message(tall);
}

TEST(SceneFiles, AValueOfTheWrongKindIsAFormatErrorWithItsLine) {
  // Fuzz finding (scene_yaml harness): a map where a name is read, or a list where a flag
  // is, escaped as yaml-cpp's own exception instead of a FormatError.
  const std::string map_name = "name: {a: 1}\nsize: [10, 10]\nheight: 4\nstarts: [{x: 1, y: 1}]\n";
  EXPECT_NE(message(map_name).find("bad.yaml:1: bad value"), std::string::npos) << message(map_name);
  const std::string list_flag = std::string(kHeader) +
                                "objects:\n  - {name: f, id: 1, class: c, box: [1, 1, 1], target: [1, 2], pose: {x: 5, y: 5}}\n";
  EXPECT_NE(message(list_flag).find("bad.yaml:"), std::string::npos) << message(list_flag);
  EXPECT_NE(message(list_flag).find("bad value"), std::string::npos) << message(list_flag);
}

TEST(SceneFiles, MeshObjectsAreImportedScaledAndPlaced) {
  const std::string obj = tmpDir() + "/unit_box.obj";
  std::ofstream(obj) << "v -0.5 -0.5 0\nv 0.5 -0.5 0\nv 0.5 0.5 0\nv -0.5 0.5 0\n"
                        "v -0.5 -0.5 1\nv 0.5 -0.5 1\nv 0.5 0.5 1\nv -0.5 0.5 1\n"
                        "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n"
                        "f 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n";
  const SceneSpec s = parseScene(std::string(kHeader) +
                                     "objects:\n  - {name: cube, id: 9, class: machine, target: true, mesh: unit_box.obj,"
                                     " scale: [2, 1, 3], pose: {x: 5, y: 4, yaw_deg: 90}}\n",
                                 "mesh.yaml", tmpDir());
  ASSERT_EQ(s.objects.size(), 1u);
  const AlignedBox3f b = s.objects[0].worldMesh().bounds();
  EXPECT_NEAR(b.max().z(), 3.0f, 1e-5f);
  EXPECT_NEAR(b.max().x() - b.min().x(), 1.0f, 1e-5f);  // yawed 90°: x extent is the unit side
  EXPECT_NEAR(b.max().y() - b.min().y(), 2.0f, 1e-5f);
}

TEST(SceneFiles, RepeatPlacesNumberedCopies) {
  const SceneSpec s = parseScene(std::string(kHeader) +
                                     "objects:\n  - {name: p, id: 10, class: pillar, cylinder: {radius: 0.2, height: 4},"
                                     " pose: {x: 2, y: 2}, repeat: {count: 3, step: [2.5, 1]}}\n",
                                 "rep.yaml", tmpDir());
  ASSERT_EQ(s.objects.size(), 3u);
  EXPECT_EQ(s.objects[2].name, "p_3");
  EXPECT_EQ(s.objects[2].instance_id, 12u);
  EXPECT_DOUBLE_EQ(s.objects[2].pose.x_m, 7.0);
  EXPECT_DOUBLE_EQ(s.objects[2].pose.y_m, 4.0);
}

}  // namespace
}  // namespace pose::sim
