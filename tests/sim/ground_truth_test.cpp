// Ground truth from the geometry (DESIGN.md §6): S_o* of primitives and meshes, the exterior
// flood fill, the observable part S_o* \ S_o,res and C_o max.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"
#include "pose/map/occupancy_map.hpp"
#include "pose/methods/profile.hpp"
#include "pose/sim/ground_truth.hpp"
#include "pose/sim/scene_solids.hpp"

#include "common/test_tmp.hpp"

namespace pose::sim {
namespace {

using VoxelAxes = std::map<std::tuple<int, int, int>, uint8_t>;

VoxelAxes asMap(const TargetTruth& t) {
  VoxelAxes m;
  for (const SurfaceVoxel& v : t.voxels) m[{v.key.x(), v.key.y(), v.key.z()}] = v.normal_axes;
  return m;
}

GroundTruthOptions surfaceOnly() {
  GroundTruthOptions o;
  o.observability = false;
  return o;
}

// ---------------------------------------------------------------------------------------
// The definition before meshes counted (kept here as the slow reference): samples on the
// target's faces whose outward offset is above the floor and inside no primitive of any
// object; mesh objects hide nothing. `closed_floor`: an offset exactly on the floor (z = 0)
// is hidden too (the new definition's floor; the old one counted it).
struct OldPart {
  AlignedBox3d box_W;
  Isometry3d T_O_W, T_P_O;
  Vector3d inv_scale, half;
  PartSpec::Shape shape;
  bool contains(const Vector3d& q_W) const {
    const Vector3d q = T_P_O * (T_O_W * q_W).cwiseProduct(inv_scale);
    if (shape == PartSpec::Shape::kBox) return (q.cwiseAbs().array() < half.array()).all();
    return q.head<2>().norm() < half.x() && std::abs(q.z()) < half.z();
  }
};

VoxelAxes oldSurfaceVoxels(const SimWorld& world, size_t object_index, bool closed_floor = false) {
  std::vector<OldPart> parts;
  for (const ObjectSpec& o : world.spec.objects) {
    for (const PartSpec& p : o.parts) {
      ObjectSpec single = o;
      single.parts = {p};
      const AlignedBox3f b = single.worldMesh().bounds();
      parts.push_back({AlignedBox3d(b.min().cast<double>(), b.max().cast<double>()), o.pose.isometry().inverse(),
                       isometryFromYawPitchRoll(p.center_O, p.yaw_rad, 0, 0).inverse(), o.scale.cwiseInverse(),
                       p.size_m / 2, p.shape});
    }
  }
  const map::OccupancyMap keys(map::OccupancyMapOptions{.resolution_m = 0.1});
  const raycast::TriangleMesh& mesh = world.object_meshes_W[object_index];
  const AlignedBox3f mb = mesh.bounds();  // the parts near the target, as the old code took them
  const AlignedBox3d near(mb.min().cast<double>() - Vector3d::Constant(0.1), mb.max().cast<double>() + Vector3d::Constant(0.1));
  std::vector<OldPart> nearby;
  for (const OldPart& part : parts)
    if (part.box_W.intersects(near)) nearby.push_back(part);
  VoxelAxes out;
  const double res = 0.1, spacing = res / 3.0;
  for (const raycast::Triangle& t : mesh.triangles) {
    const Vector3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                   c = mesh.vertices[t[2]].cast<double>();
    Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-12) continue;
    n.normalize();
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    const int m = std::max(1, static_cast<int>(std::ceil(std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()}) / spacing)));
    for (int i = 0; i <= m; ++i)
      for (int j = 0; i + j <= m; ++j) {
        const Vector3d p = a + (b - a) * (double(i) / m) + (c - a) * (double(j) / m);
        const Vector3d q = p + n * (0.25 * res);
        if (q.z() < 0.0 || (closed_floor && q.z() == 0.0)) continue;
        bool hidden = false;
        for (const OldPart& part : nearby) hidden = hidden || part.contains(q);
        if (hidden) continue;
        const map::VoxelKey k = keys.keyOf(p);
        out[{k.x(), k.y(), k.z()}] |= static_cast<uint8_t>(1u << axis);
      }
  }
  return out;
}

TEST(GroundTruth, PrimitiveScenesKeepTheOldSurfaceButForFloorCreases) {
  // Built from primitives only, the four paper scenes have no touching wall, no sealed
  // cavity and no mesh: the flood-fill definition gives the old S_o* voxel for voxel and
  // normal axis for normal axis — except where the old one counted a face that touches
  // another part which stands on the floor, through the samples on the crease itself (their
  // offset lay exactly on the floor plane). That happens in factory_b only: 18 voxels of
  // machine_1 and machine_2 whose faces touch another of their parts.
  const std::map<std::string, size_t> creases = {{"factory_a", 0}, {"factory_b", 18}, {"machine_shop", 0}, {"warehouse", 0}};
  for (const auto& [name, expected_creases] : creases) {
    SCOPED_TRACE(name);
    const SimWorld world = buildWorld(loadBuiltinScene(name));
    const GroundTruth truth = buildSurfaceTruth(world, methods::builtinProfile(world.spec.profile).spot, surfaceOnly());
    size_t t = 0, only_old = 0;
    for (size_t i = 0; i < world.spec.objects.size(); ++i) {
      if (!world.spec.objects[i].target) continue;
      ASSERT_LT(t, truth.targets.size());
      const VoxelAxes got = asMap(truth.targets[t]);
      EXPECT_EQ(got, oldSurfaceVoxels(world, i, /*closed_floor=*/true)) << world.spec.objects[i].name;
      for (const auto& [k, axes] : oldSurfaceVoxels(world, i)) {
        if (got.count(k) && got.at(k) == axes) continue;
        EXPECT_EQ(std::get<2>(k), 0) << "a difference away from the floor";
        ++only_old;
      }
      ++t;
    }
    EXPECT_EQ(only_old, expected_creases);
    EXPECT_EQ(truth.stats.samples_enclosed, 0u);
  }
}

// ---------------------------------------------------------------------------------------
// Touching stacked boxes: A on the floor against the west wall, B on A, C beside A. Every
// face coordinate not on the floor or the wall is an odd multiple of 5 cm, so each face and
// each edge of a touching patch cuts voxels through their middle: the analytic S_o* (voxels
// meeting an exposed face, with the face's normal axis) is unambiguous.
struct Box {
  Vector3d lo, hi;
};
const std::vector<Box> kStack = {{{0.0, 2.05, 0.0}, {1.25, 2.85, 0.65}},
                                 {{0.15, 2.15, 0.65}, {0.95, 2.75, 1.15}},
                                 {{1.25, 2.25, 0.0}, {2.05, 2.95, 0.85}}};

/// Voxels meeting the exposed part of the boxes' faces: sampled on a 1 cm lattice offset by
/// 5 mm (never on a voxel or patch boundary), a sample exposed unless it lies on the floor,
/// the wall, or a face of another box lying against this one.
VoxelAxes analyticExterior(const std::vector<Box>& boxes) {
  VoxelAxes out;
  const map::OccupancyMap keys(map::OccupancyMapOptions{.resolution_m = 0.1});
  for (size_t b = 0; b < boxes.size(); ++b) {
    for (int axis = 0; axis < 3; ++axis) {
      for (int side = 0; side < 2; ++side) {
        const double plane = side ? boxes[b].hi[axis] : boxes[b].lo[axis];
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        for (double su = boxes[b].lo[u] + 0.005; su < boxes[b].hi[u]; su += 0.01) {
          for (double sv = boxes[b].lo[v] + 0.005; sv < boxes[b].hi[v]; sv += 0.01) {
            Vector3d p;
            p[axis] = plane;
            p[u] = su;
            p[v] = sv;
            if ((axis == 2 && side == 0 && plane == 0.0) || (axis == 0 && side == 0 && plane == 0.0)) continue;
            bool touching = false;
            for (size_t o = 0; o < boxes.size() && !touching; ++o) {
              if (o == b) continue;
              const double other = side ? boxes[o].lo[axis] : boxes[o].hi[axis];
              touching = std::abs(other - plane) < 1e-9 && p[u] > boxes[o].lo[u] && p[u] < boxes[o].hi[u] &&
                         p[v] > boxes[o].lo[v] && p[v] < boxes[o].hi[v];
            }
            if (touching) continue;
            const map::VoxelKey k = keys.keyOf(p);
            out[{k.x(), k.y(), k.z()}] |= static_cast<uint8_t>(1u << axis);
          }
        }
      }
    }
  }
  return out;
}

/// The 12 triangles of a box, outward counter-clockwise (makeBoxMesh's layout).
raycast::TriangleMesh boxMesh(const Box& b) {
  return raycast::makeBoxMesh(b.hi - b.lo, isometryFromYawPitchRoll((b.lo + b.hi) / 2, 0, 0, 0));
}

/// One OBJ object per box, world coordinates (z up).
std::string objText(const std::vector<Box>& boxes) {
  std::ostringstream os;
  size_t base = 1;
  for (size_t b = 0; b < boxes.size(); ++b) {
    const raycast::TriangleMesh m = boxMesh(boxes[b]);
    os << "o box_" << b << "\n";
    for (const Vector3f& v : m.vertices) os << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << "\n";
    for (const raycast::Triangle& t : m.triangles) os << "f " << base + t[0] << ' ' << base + t[1] << ' ' << base + t[2] << "\n";
    base += m.vertices.size();
  }
  return os.str();
}

/// A Collada file with one geometry per box; `up` says how the coordinates are written
/// ("Z_UP": as they are; "Y_UP": (x, z, −y)), `unit` how many metres one unit is.
std::string daeText(const std::vector<Box>& boxes, const std::string& up, double unit_m) {
  std::ostringstream os;
  os << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
     << "<COLLADA xmlns=\"http://www.collada.org/2005/11/COLLADASchema\" version=\"1.4.1\">\n"
     << "<asset><unit name=\"u\" meter=\"" << unit_m << "\"/><up_axis>" << up << "</up_axis></asset>\n"
     << "<library_geometries>\n";
  for (size_t b = 0; b < boxes.size(); ++b) {
    const raycast::TriangleMesh m = boxMesh(boxes[b]);
    os << "<geometry id=\"g" << b << "\"><mesh><source id=\"p" << b << "\"><float_array id=\"a" << b << "\" count=\""
       << 3 * m.vertices.size() << "\">";
    for (const Vector3f& v : m.vertices) {
      const Vector3d w = v.cast<double>() / unit_m;
      if (up == "Y_UP") os << w.x() << ' ' << w.z() << ' ' << -w.y() << ' ';
      else os << w.x() << ' ' << w.y() << ' ' << w.z() << ' ';
    }
    os << "</float_array><technique_common><accessor source=\"#a" << b << "\" count=\"" << m.vertices.size()
       << "\" stride=\"3\"><param name=\"X\" type=\"float\"/><param name=\"Y\" type=\"float\"/><param name=\"Z\" "
          "type=\"float\"/></accessor></technique_common></source><vertices id=\"v"
       << b << "\"><input semantic=\"POSITION\" source=\"#p" << b << "\"/></vertices><triangles count=\""
       << m.triangles.size() << "\"><input semantic=\"VERTEX\" source=\"#v" << b << "\" offset=\"0\"/><p>";
    for (const raycast::Triangle& t : m.triangles) os << t[0] << ' ' << t[1] << ' ' << t[2] << ' ';
    os << "</p></triangles></mesh></geometry>\n";
  }
  os << "</library_geometries><library_visual_scenes><visual_scene id=\"s\">";
  for (size_t b = 0; b < boxes.size(); ++b) os << "<node id=\"n" << b << "\"><instance_geometry url=\"#g" << b << "\"/></node>";
  os << "</visual_scene></library_visual_scenes><scene><instance_visual_scene url=\"#s\"/></scene></COLLADA>\n";
  return os.str();
}

constexpr const char* kHall = "name: hall\nsize: [10, 10]\nheight: 4\nstarts: [{x: 6, y: 6}]\nobjects:\n";

SimWorld meshStackWorld(const std::filesystem::path& dir, const std::string& file, const std::string& text,
                        const std::string& extra = "") {
  std::ofstream(dir / file) << text;
  return buildWorld(parseScene(std::string(kHall) + "  - {name: stack, id: 1, class: goods, target: true, mesh: " + file +
                                   ", pose: {x: 0, y: 0}" + extra + "}\n",
                               (dir / "stack.yaml").string(), dir.string()));
}

TEST(GroundTruth, TouchingStackedBoxesCountOnlyTheirExteriorSurface) {
  const std::filesystem::path dir = test::freshTmpDir("gt_stack");
  const VoxelAxes expected = analyticExterior(kStack);
  ASSERT_GT(expected.size(), 300u);
  const SpotParams spot;
  struct Variant {
    std::string name;
    SimWorld world;
  };
  std::vector<Variant> variants;
  variants.push_back({"obj, z up", meshStackWorld(dir, "stack.obj", objText(kStack))});
  variants.push_back({"collada Z_UP in cm", meshStackWorld(dir, "stack_z.dae", daeText(kStack, "Z_UP", 0.01))});
  variants.push_back({"collada Y_UP", meshStackWorld(dir, "stack_y.dae", daeText(kStack, "Y_UP", 1.0))});
  // The old way: the same boxes as primitive parts of one object.
  std::string parts = std::string(kHall) + "  - name: stack\n    id: 1\n    class: goods\n    target: true\n"
                      "    pose: {x: 0, y: 0}\n    parts:\n";
  for (const Box& b : kStack) {
    const Vector3d c = (b.lo + b.hi) / 2, s = b.hi - b.lo;
    std::ostringstream os;
    os << "      - {box: [" << s.x() << ", " << s.y() << ", " << s.z() << "], at: [" << c.x() << ", " << c.y() << ", "
       << c.z() << "]}\n";
    parts += os.str();
  }
  variants.push_back({"primitives", buildWorld(parseScene(parts, "parts.yaml", dir.string()))});
  for (const Variant& v : variants) {
    SCOPED_TRACE(v.name);
    const GroundTruth truth = buildSurfaceTruth(v.world, spot, surfaceOnly());
    ASSERT_EQ(truth.targets.size(), 1u);
    const VoxelAxes got = asMap(truth.targets[0]);
    EXPECT_EQ(got, expected);
    if (v.name == "primitives") {
      // The old definition counted the face against the wall and the crease along the floor.
      const VoxelAxes old = oldSurfaceVoxels(v.world, 0);
      size_t only_old = 0;
      for (const auto& [k, axes] : old) only_old += !expected.count(k) || expected.at(k) != axes;
      EXPECT_GT(only_old, 0u);
      for (const auto& [k, axes] : expected) EXPECT_EQ(old.count(k), 1u);
    } else {
      EXPECT_EQ(truth.stats.closed_components, 3u);
    }
  }
}

TEST(GroundTruth, FacesInsideASealedOpenShellDoNotCount) {
  // A crate modelled as five open faces (no bottom) over a small box: the box's faces border
  // free space that the flood fill never reaches; the crate's outer side counts, its inner
  // side does not.
  const std::filesystem::path dir = test::freshTmpDir("gt_shell");
  std::ofstream(dir / "shell.obj") << "v 4 4 0\nv 6 4 0\nv 6 6 0\nv 4 6 0\nv 4 4 1.5\nv 6 4 1.5\nv 6 6 1.5\nv 4 6 1.5\n"
                                      "f 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\n"
                                      "f 4 1 5\nf 4 5 8\n";
  const SimWorld world = buildWorld(parseScene(
      std::string(kHall) +
          "  - {name: crate, id: 1, class: crate, target: true, mesh: shell.obj, pose: {x: 0, y: 0}}\n"
          "  - {name: inner, id: 2, class: machine, target: true, box: [0.6, 0.6, 0.6], pose: {x: 5, y: 5}}\n",
      (dir / "shell.yaml").string(), dir.string()));
  const GroundTruth truth = buildSurfaceTruth(world, SpotParams{}, surfaceOnly());
  ASSERT_EQ(truth.targets.size(), 2u);
  EXPECT_EQ(truth.stats.open_components, 1u);
  EXPECT_TRUE(truth.targets[1].voxels.empty()) << truth.targets[1].voxels.size() << " voxels of the sealed box";
  EXPECT_GT(truth.stats.samples_enclosed, 0u);
  // The crate: 2 x 2 top and four 2 x 1.5 sides, seen from outside only.
  const VoxelAxes crate = asMap(truth.targets[0]);
  for (const auto& [k, axes] : crate) {
    const Vector3d c = (Eigen::Vector3i(std::get<0>(k), std::get<1>(k), std::get<2>(k)).cast<double>().array() + 0.5).matrix() * 0.1;
    EXPECT_TRUE(c.x() < 4.1 || c.x() > 5.9 || c.y() < 4.1 || c.y() > 5.9 || c.z() > 1.4)
        << "voxel inside the crate at " << c.transpose();
  }
  EXPECT_GT(crate.size(), 1000u);
}

TEST(GroundTruth, AFloodGridPastItsCellBoundIsRefusedBeforeItIsAllocated) {
  // The largest scene a file may describe, in the finest cells the profile allows: 6.4e12
  // cells (800 GB of bit grids) asked for at once before this check.
  const SimWorld big = buildWorld(parseScene(
      "name: big\nsize: [1000, 1000]\nheight: 100\nstarts: [{x: 1, y: 1}]\nobjects: []\n", "big.yaml", "."));
  try {
    SceneSolids solids(big, {}, SceneSolidsOptions{.cell_m = 0.025});
    FAIL() << "no error";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("coarsen ground_truth.flood_cell_m"), std::string::npos) << e.what();
  }
}

TEST(GroundTruth, TheBoundIsOneForALoneBoxInAnOpenHall) {
  // A box lower than the LiDAR (0.70 m): every face but the one on the floor can be seen.
  const SimWorld low = buildWorld(parseScene(
      std::string(kHall) + "  - {name: box, id: 1, class: machine, target: true, box: [1.2, 0.8, 0.55], pose: {x: 5, y: 5}}\n",
      "lone.yaml", "."));
  const GroundTruth truth = buildSurfaceTruth(low, SpotParams{}, GroundTruthOptions{});
  ASSERT_EQ(truth.targets.size(), 1u);
  EXPECT_GT(truth.targets[0].voxels.size(), 200u);
  EXPECT_EQ(truth.targets[0].observable_voxels, truth.targets[0].voxels.size());
  EXPECT_DOUBLE_EQ(truth.coMax(), 1.0);
  // A box taller than the LiDAR: no posture lifts the sensor above its top face, so exactly
  // the top's voxels that no side face shares (no hit beside them confirms them) are residual.
  // (Its faces cut voxels through the middle: a return on a face lying on a voxel boundary may
  // land on either side, and the bound rightly counts the top voxel beyond it as reachable.)
  const SimWorld tall = buildWorld(parseScene(
      std::string(kHall) + "  - {name: box, id: 1, class: machine, target: true, box: [1.2, 0.8, 1.55], pose: {x: 5.05, y: 5.05}}\n",
      "tall.yaml", "."));
  const GroundTruth t2 = buildSurfaceTruth(tall, SpotParams{}, GroundTruthOptions{});
  ASSERT_EQ(t2.targets.size(), 1u);
  const TargetTruth& t = t2.targets[0];
  size_t top_only = 0;
  for (size_t i = 0; i < t.voxels.size(); ++i) {
    const bool top_interior = t.voxels[i].normal_axes == 4u && t.voxels[i].key.z() == 15;
    top_only += top_interior;
    EXPECT_EQ(t.observable[i] != 0, !top_interior) << t.voxels[i].key.transpose();
  }
  EXPECT_GT(top_only, 40u);
  EXPECT_NEAR(t2.coMax(), 1.0 - static_cast<double>(top_only) / static_cast<double>(t.voxels.size()), 1e-12);
}

TEST(GroundTruth, AVoxelThatNoPostureCanReachIsResidual) {
  // A 0.25 m-high block under a 3 x 3 m table top whose underside is 5 cm above it: through
  // that slot no LiDAR at 0.70 m within 8 m can look down on the block's top face (it would
  // have to stand 8.4 m beyond the table's edge). Its sides stay observable; its top does not.
  const SimWorld world = buildWorld(parseScene(
      std::string(kHall) +
          "  - {name: block, id: 1, class: machine, target: true, box: [0.9, 0.9, 0.25], pose: {x: 5, y: 5}}\n"
          "  - {name: top, id: 2, class: table, box: [3.0, 3.0, 0.05], pose: {x: 5, y: 5, z: 0.3}}\n",
      "table.yaml", "."));
  const GroundTruth truth = buildSurfaceTruth(world, SpotParams{}, GroundTruthOptions{});
  ASSERT_EQ(truth.targets.size(), 1u);
  const TargetTruth& t = truth.targets[0];
  size_t top_res = 0, top = 0;
  for (size_t i = 0; i < t.voxels.size(); ++i) {
    if (t.voxels[i].key.z() != 2 || !(t.voxels[i].normal_axes & 4u)) continue;  // the top face at 0.25 m
    ++top;
    top_res += !t.observable[i];
  }
  EXPECT_GT(top, 50u);
  EXPECT_GT(top_res, top / 2) << "most of the top under the table is out of every sensor's reach";
  EXPECT_LT(t.observable_voxels, t.voxels.size());
  EXPECT_GT(t.observable_voxels, 0u);
}

}  // namespace
}  // namespace pose::sim
