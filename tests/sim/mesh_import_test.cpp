// Mesh files in the scene frame: the up axis and unit each format declares, the scene file's
// `up_axis:` / `unit:` overrides, and what loading says when an object still does not fit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "pose/core/error.hpp"
#include "pose/sim/mesh_import.hpp"
#include "pose/sim/scene_spec.hpp"

#include "common/test_tmp.hpp"

namespace pose::sim {
namespace {

// An L-shaped model in the scene frame (z up, metres): a 2 x 1 x 0.5 m base and a 2 m column
// on one end, so that any wrong axis gives another box.
struct Part {
  Vector3d lo, hi;
};
const std::vector<Part> kModel = {{{0, 0, 0}, {2, 1, 0.5}}, {{1.6, 0, 0.5}, {2, 0.4, 2.5}}};

/// The 8 corners and 12 outward triangles of a part, corners mapped by `to_file`.
void partGeometry(const Part& p, const std::function<Vector3d(const Vector3d&)>& to_file, std::vector<Vector3d>* v,
                  std::vector<Eigen::Vector3i>* f) {
  const int base = static_cast<int>(v->size());
  for (int i = 0; i < 8; ++i) {
    const Vector3d c((i & 1) ? p.hi.x() : p.lo.x(), (i & 2) ? p.hi.y() : p.lo.y(), (i & 4) ? p.hi.z() : p.lo.z());
    v->push_back(to_file(c));
  }
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : faces) {
    f->emplace_back(base + q[0], base + q[1], base + q[2]);
    f->emplace_back(base + q[0], base + q[2], base + q[3]);
  }
}

using ToFile = std::function<Vector3d(const Vector3d&)>;
const ToFile kZUp = [](const Vector3d& w) { return w; };
const ToFile kYUp = [](const Vector3d& w) { return Vector3d(w.x(), w.z(), -w.y()); };   // inverse of (x, −z, y)
const ToFile kXUp = [](const Vector3d& w) { return Vector3d(w.z(), -w.x(), -w.y()); };  // inverse of (−y, −z, x)

std::string obj(const ToFile& to_file, double unit_m = 1.0) {
  std::ostringstream os;
  int base = 1;
  for (size_t k = 0; k < kModel.size(); ++k) {
    std::vector<Vector3d> v;
    std::vector<Eigen::Vector3i> f;
    partGeometry(kModel[k], to_file, &v, &f);
    os << "o part_" << k << "\n";
    for (const Vector3d& p : v) os << "v " << p.x() / unit_m << ' ' << p.y() / unit_m << ' ' << p.z() / unit_m << "\n";
    for (const Eigen::Vector3i& t : f) os << "f " << base + t[0] << ' ' << base + t[1] << ' ' << base + t[2] << "\n";
    base += 8;
  }
  return os.str();
}

std::string dae(const std::string& up, const ToFile& to_file, double unit_m) {
  std::ostringstream os;
  os << "<?xml version=\"1.0\"?>\n<COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">\n"
     << "<asset><unit meter=\"" << unit_m << "\"/><up_axis>" << up << "</up_axis></asset>\n<library_geometries>";
  for (size_t k = 0; k < kModel.size(); ++k) {
    std::vector<Vector3d> v;
    std::vector<Eigen::Vector3i> f;
    partGeometry(kModel[k], to_file, &v, &f);
    os << "<geometry id=\"g" << k << "\"><mesh><source id=\"s" << k << "\"><float_array id=\"a" << k << "\" count=\"24\">";
    for (const Vector3d& p : v) os << p.x() / unit_m << ' ' << p.y() / unit_m << ' ' << p.z() / unit_m << ' ';
    os << "</float_array><technique_common><accessor source=\"#a" << k << "\" count=\"8\" stride=\"3\">"
       << "<param name=\"X\" type=\"float\"/><param name=\"Y\" type=\"float\"/><param name=\"Z\" type=\"float\"/>"
       << "</accessor></technique_common></source><vertices id=\"v" << k << "\"><input semantic=\"POSITION\" source=\"#s"
       << k << "\"/></vertices><triangles count=\"12\"><input semantic=\"VERTEX\" source=\"#v" << k << "\" offset=\"0\"/><p>";
    for (const Eigen::Vector3i& t : f) os << t[0] << ' ' << t[1] << ' ' << t[2] << ' ';
    os << "</p></triangles></mesh></geometry>";
  }
  os << "</library_geometries><library_visual_scenes><visual_scene id=\"vs\">";
  for (size_t k = 0; k < kModel.size(); ++k) os << "<node id=\"n" << k << "\"><instance_geometry url=\"#g" << k << "\"/></node>";
  os << "</visual_scene></library_visual_scenes><scene><instance_visual_scene url=\"#vs\"/></scene></COLLADA>\n";
  return os.str();
}

std::string base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  auto byte = [&](size_t i) { return i < bytes.size() ? static_cast<uint32_t>(static_cast<uint8_t>(bytes[i])) : 0u; };
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t n = (byte(i) << 16) | (byte(i + 1) << 8) | byte(i + 2);
    const size_t left = bytes.size() - i;  // 1, 2 or >= 3 bytes in this group
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += left > 1 ? kAlphabet[(n >> 6) & 63] : '=';
    out += left > 2 ? kAlphabet[n & 63] : '=';
  }
  return out;
}

/// glTF 2.0 (y up by convention) with one mesh per part, the buffer as a data URI.
std::string gltf() {
  std::string blob;
  std::ostringstream meshes, accessors, views;
  for (size_t k = 0; k < kModel.size(); ++k) {
    std::vector<Vector3d> v;
    std::vector<Eigen::Vector3i> f;
    partGeometry(kModel[k], kYUp, &v, &f);
    const size_t pos = blob.size();
    Vector3d lo = Vector3d::Constant(1e9), hi = Vector3d::Constant(-1e9);
    for (const Vector3d& p : v) {
      for (int a = 0; a < 3; ++a) {
        const float x = static_cast<float>(p[a]);
        blob.append(reinterpret_cast<const char*>(&x), 4);
      }
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const size_t idx = blob.size();
    for (const Eigen::Vector3i& t : f)
      for (int a = 0; a < 3; ++a) {
        const uint16_t i = static_cast<uint16_t>(t[a]);
        blob.append(reinterpret_cast<const char*>(&i), 2);
      }
    views << (k ? "," : "") << "{\"buffer\":0,\"byteOffset\":" << pos << ",\"byteLength\":96},{\"buffer\":0,\"byteOffset\":"
          << idx << ",\"byteLength\":72}";
    accessors << (k ? "," : "") << "{\"bufferView\":" << 2 * k << ",\"componentType\":5126,\"count\":8,\"type\":\"VEC3\","
              << "\"min\":[" << lo.x() << ',' << lo.y() << ',' << lo.z() << "],\"max\":[" << hi.x() << ',' << hi.y() << ','
              << hi.z() << "]},{\"bufferView\":" << 2 * k + 1 << ",\"componentType\":5123,\"count\":36,\"type\":\"SCALAR\"}";
    meshes << (k ? "," : "") << "{\"primitives\":[{\"attributes\":{\"POSITION\":" << 2 * k << "},\"indices\":" << 2 * k + 1
           << "}]}";
  }
  std::ostringstream os;
  os << "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0,1]}],\"nodes\":[{\"mesh\":0},{\"mesh\":1}],"
     << "\"meshes\":[" << meshes.str() << "],\"accessors\":[" << accessors.str() << "],\"bufferViews\":[" << views.str()
     << "],\"buffers\":[{\"byteLength\":" << blob.size() << ",\"uri\":\"data:application/octet-stream;base64,"
     << base64(blob) << "\"}]}\n";
  return os.str();
}

/// ASCII FBX 7.4 with Maya's axis system (y up, z front, x right) in centimetres.
std::string fbx() {
  std::ostringstream os;
  os << "; FBX 7.4.0 project file\nFBXHeaderExtension:  {\n FBXHeaderVersion: 1003\n FBXVersion: 7400\n}\n"
     << "GlobalSettings:  {\n Version: 1000\n Properties70:  {\n"
     << "  P: \"UpAxis\", \"int\", \"Integer\", \"\",1\n  P: \"UpAxisSign\", \"int\", \"Integer\", \"\",1\n"
     << "  P: \"FrontAxis\", \"int\", \"Integer\", \"\",2\n  P: \"FrontAxisSign\", \"int\", \"Integer\", \"\",1\n"
     << "  P: \"CoordAxis\", \"int\", \"Integer\", \"\",0\n  P: \"CoordAxisSign\", \"int\", \"Integer\", \"\",1\n"
     << "  P: \"UnitScaleFactor\", \"double\", \"Number\", \"\",1\n }\n}\nObjects:  {\n";
  for (size_t k = 0; k < kModel.size(); ++k) {
    std::vector<Vector3d> v;
    std::vector<Eigen::Vector3i> f;
    partGeometry(kModel[k], kYUp, &v, &f);
    os << " Geometry: " << 1000 + k << ", \"Geometry::g" << k << "\", \"Mesh\" {\n  Vertices: *24 {\n   a: ";
    for (size_t i = 0; i < v.size(); ++i) os << (i ? "," : "") << 100 * v[i].x() << ',' << 100 * v[i].y() << ',' << 100 * v[i].z();
    os << "\n  }\n  PolygonVertexIndex: *36 {\n   a: ";
    for (size_t i = 0; i < f.size(); ++i) os << (i ? "," : "") << f[i][0] << ',' << f[i][1] << ',' << -f[i][2] - 1;
    os << "\n  }\n  GeometryVersion: 124\n }\n Model: " << 2000 + k << ", \"Model::m" << k << "\", \"Mesh\" {\n  Version: 232\n }\n";
  }
  os << "}\nConnections:  {\n";
  for (size_t k = 0; k < kModel.size(); ++k) os << " C: \"OO\"," << 2000 + k << ",0\n C: \"OO\"," << 1000 + k << ',' << 2000 + k << "\n";
  os << "}\n";
  return os.str();
}

constexpr const char* kHall = "name: hall\nsize: [10, 10]\nheight: 4\nstarts: [{x: 1, y: 1}]\nobjects:\n";

SceneSpec sceneWith(const std::filesystem::path& dir, const std::string& file, const std::string& extra = "",
                    const std::string& pose = "{x: 5, y: 5, yaw_deg: 30}") {
  return parseScene(std::string(kHall) + "  - {name: model, id: 1, class: machine, mesh: " + file + ", pose: " + pose +
                        extra + "}\n",
                    (dir / "scene.yaml").string(), dir.string());
}

std::string loadError(const std::filesystem::path& dir, const std::string& file, const std::string& extra = "") {
  try {
    sceneWith(dir, file, extra, "{x: 3, y: 1.5}");
  } catch (const FormatError& e) {
    return e.what();
  }
  return "loaded";
}

TEST(MeshImport, TheSameModelInEveryUpAxisAndUnitLoadsToTheSameWorldBox) {
  const std::filesystem::path dir = test::freshTmpDir("mesh_axes");
  std::ofstream(dir / "z.obj") << obj(kZUp);
  std::ofstream(dir / "y.obj") << obj(kYUp);
  std::ofstream(dir / "mm.obj") << obj(kZUp, 0.001);
  std::ofstream(dir / "z_cm.dae") << dae("Z_UP", kZUp, 0.01);
  std::ofstream(dir / "y.dae") << dae("Y_UP", kYUp, 1.0);
  std::ofstream(dir / "x_in.dae") << dae("X_UP", kXUp, 0.0254);
  std::ofstream(dir / "y.gltf") << gltf();
  std::ofstream(dir / "y_cm.fbx") << fbx();
  const AlignedBox3f reference = sceneWith(dir, "z.obj").objects[0].worldMesh().bounds();
  EXPECT_NEAR(reference.max().z(), 2.5f, 1e-5f);
  const std::vector<std::pair<std::string, std::string>> variants = {
      {"y.obj", ", up_axis: Y_UP"}, {"mm.obj", ", unit: 0.001"}, {"z_cm.dae", ""}, {"y.dae", ""},
      {"x_in.dae", ""},           {"y.gltf", ""},               {"y_cm.fbx", ""}};
  for (const auto& [file, extra] : variants) {
    SCOPED_TRACE(file);
    const SceneSpec s = sceneWith(dir, file, extra);
    const AlignedBox3f b = s.objects[0].worldMesh().bounds();
    EXPECT_TRUE(b.min().isApprox(reference.min(), 1e-4f)) << b.min().transpose() << " vs " << reference.min().transpose();
    EXPECT_TRUE(b.max().isApprox(reference.max(), 1e-4f)) << b.max().transpose() << " vs " << reference.max().transpose();
  }
  const ImportedMesh fbx_import = importMeshFile((dir / "y_cm.fbx").string());
  EXPECT_EQ(fbx_import.frame.up_axis, "Y_UP");
  EXPECT_DOUBLE_EQ(fbx_import.frame.unit_m, 0.01);
  EXPECT_EQ(importMeshFile((dir / "z_cm.dae").string()).frame.describe(),
            "Z_UP (declared by the file's <up_axis>), 0.01 m per unit (declared by the file's <unit meter>)");
  EXPECT_EQ(importMeshFile((dir / "y.gltf").string()).frame.up_axis, "Y_UP");
  // Each of the file's meshes keeps its own vertices: two closed parts, not one glued surface.
  EXPECT_EQ(importMeshFile((dir / "y.gltf").string()).mesh.vertices.size(), 16u);
}

TEST(MeshImport, AHostileColladaAssetBlockIsReadWithoutRecursion) {
  // A 900 kB <up_axis> once overflowed the stack in std::regex (one frame per character).
  const std::filesystem::path dir = test::freshTmpDir("mesh_hostile_asset");
  std::ofstream(dir / "long_up.dae") << dae(std::string(900000, 'a'), kYUp, 1.0);
  const ImportedMesh long_up = importMeshFile((dir / "long_up.dae").string());
  EXPECT_EQ(long_up.frame.describe(), "Y_UP (Collada's default: no <up_axis>), 1 m per unit (declared by the file's <unit meter>)");
  // Spaces around the axis are trimmed; a unit inside another tag is not the unit.
  std::string spaced = dae("Z_UP", kZUp, 1.0);
  spaced.replace(spaced.find("<up_axis>Z_UP"), 13, "<up_axis>\n  Z_UP  ");
  spaced.replace(spaced.find("<unit meter=\"1\"/>"), 16, "<unitx meter=\"0.5\"/><unit name=\"m\" meter = \"1\"/>");
  std::ofstream(dir / "spaced.dae") << spaced;
  EXPECT_EQ(importMeshFile((dir / "spaced.dae").string()).frame.describe(),
            "Z_UP (declared by the file's <up_axis>), 1 m per unit (declared by the file's <unit meter>)");
}

TEST(MeshImport, AModelThatDoesNotFitSaysWhatWasAppliedAndWhichOverrideFits) {
  const std::filesystem::path dir = test::freshTmpDir("mesh_misfit");
  // Authored z up but declared Y_UP: it lies on its side, reaching 2.5 m towards -y, through
  // the wall 1.5 m away.
  std::ofstream(dir / "z_as_y.dae") << dae("Y_UP", kZUp, 1.0);
  const std::string side = loadError(dir, "z_as_y.dae");
  EXPECT_NE(side.find("object 'model': lies outside the scene bounds"), std::string::npos) << side;
  EXPECT_NE(side.find("mesh imported as Y_UP (declared by the file's <up_axis>), 1 m per unit"), std::string::npos) << side;
  EXPECT_NE(side.find("it would fit with `up_axis: Z_UP`"), std::string::npos) << side;
  EXPECT_EQ(loadError(dir, "z_as_y.dae", ", up_axis: Z_UP"), "loaded");
  // Millimetres taken for metres: 2000 m long.
  std::ofstream(dir / "mm.obj") << obj(kZUp, 0.001);
  const std::string big = loadError(dir, "mm.obj");
  EXPECT_NE(big.find("Z_UP (assumed: obj declares no up axis), 1 m per unit (assumed: obj declares no unit)"),
            std::string::npos) << big;
  EXPECT_NE(big.find("`unit: 0.001`"), std::string::npos) << big;
  // Bad overrides name the key.
  EXPECT_NE(loadError(dir, "mm.obj", ", up_axis: W_UP").find("'up_axis' must be X_UP, Y_UP or Z_UP"), std::string::npos);
  EXPECT_NE(loadError(dir, "mm.obj", ", unit: -1").find("'unit' must be > 0"), std::string::npos);
  const std::string on_box = [&] {
    try {
      parseScene(std::string(kHall) + "  - {name: b, id: 1, class: c, box: [1, 1, 1], up_axis: Y_UP, pose: {x: 5, y: 5}}\n",
                 "b.yaml", dir.string());
    } catch (const FormatError& e) {
      return std::string(e.what());
    }
    return std::string("loaded");
  }();
  EXPECT_NE(on_box.find("'up_axis' and 'unit' apply to a 'mesh' only"), std::string::npos) << on_box;
}

}  // namespace
}  // namespace pose::sim
