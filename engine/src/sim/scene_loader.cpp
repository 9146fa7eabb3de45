// Scene files (scenes/*.yaml): parsing and validation. yaml-cpp is used only here.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "pose/core/error.hpp"
#include "pose/core/file_io.hpp"
#include "pose/sim/mesh_import.hpp"
#include "pose/sim/scene_spec.hpp"

#ifndef POSE_SOURCE_SCENES_DIR
#define POSE_SOURCE_SCENES_DIR "scenes"
#endif

namespace pose::sim {
namespace {

/// Throws FormatError "<source>: <context>: <what>" (with the YAML line when known).
class Context {
 public:
  Context(std::string source, std::string where) : source_(std::move(source)), where_(std::move(where)) {}
  Context sub(const std::string& where) const { return Context(source_, where_ + ": " + where); }
  [[noreturn]] void fail(const std::string& what, const YAML::Node& node = YAML::Node()) const {
    std::string line;
    if (node.IsDefined() && node.Mark().line >= 0) line = ":" + std::to_string(node.Mark().line + 1);
    throw FormatError(source_ + line + ": " + where_ + ": " + what);
  }
  const std::string& source() const { return source_; }

 private:
  std::string source_, where_;
};

void allowOnly(const YAML::Node& map, const std::set<std::string>& keys, const Context& ctx) {
  if (!map.IsMap()) ctx.fail("expected a mapping", map);
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    if (!keys.count(key)) ctx.fail("unknown key '" + key + "'", kv.first);
  }
}

double number(const YAML::Node& node, const std::string& field, const Context& ctx) {
  if (!node.IsDefined()) ctx.fail("missing '" + field + "'");
  try {
    const double v = node.as<double>();
    if (std::isfinite(v)) return v;
  } catch (const YAML::Exception&) {
  }
  ctx.fail("'" + field + "' must be a finite number", node);
}

double positive(const YAML::Node& node, const std::string& field, const Context& ctx) {
  const double v = number(node, field, ctx);
  if (v <= 0.0) ctx.fail("'" + field + "' must be > 0 (got " + std::to_string(v) + ")", node);
  return v;
}

Vector3d vec3(const YAML::Node& node, const std::string& field, const Context& ctx, bool must_be_positive) {
  if (!node.IsSequence() || node.size() != 3) ctx.fail("'" + field + "' must be a list of 3 numbers", node);
  Vector3d v;
  for (int i = 0; i < 3; ++i) {
    v[i] = must_be_positive ? positive(node[i], field, ctx) : number(node[i], field, ctx);
  }
  return v;
}

PlanarPose planarPose(const YAML::Node& node, const Context& ctx) {
  allowOnly(node, {"x", "y", "z", "yaw_deg"}, ctx);
  PlanarPose p;
  p.x_m = number(node["x"], "x", ctx);
  p.y_m = number(node["y"], "y", ctx);
  if (node["z"]) p.z_m = number(node["z"], "z", ctx);
  if (node["yaw_deg"]) p.yaw_rad = number(node["yaw_deg"], "yaw_deg", ctx) * kDegToRad;
  return p;
}

/// A primitive given by `box: [sx, sy, sz]` or `cylinder: {radius, height}` in `node`.
/// Object-level primitives stand on the object's base; parts are placed by `at`.
bool primitive(const YAML::Node& node, const Context& ctx, PartSpec* part) {
  if (node["box"] && node["cylinder"]) ctx.fail("give either 'box' or 'cylinder', not both", node);
  if (node["box"]) {
    part->shape = PartSpec::Shape::kBox;
    part->size_m = vec3(node["box"], "box", ctx, true);
  } else if (node["cylinder"]) {
    const YAML::Node c = node["cylinder"];
    allowOnly(c, {"radius", "height"}, ctx);
    const double r = positive(c["radius"], "radius", ctx), h = positive(c["height"], "height", ctx);
    part->shape = PartSpec::Shape::kCylinder;
    part->size_m = Vector3d(2 * r, 2 * r, h);
  } else {
    return false;
  }
  part->center_O = Vector3d(0, 0, part->size_m.z() / 2);
  return true;
}

std::vector<PartSpec> parts(const YAML::Node& list, const Context& ctx) {
  if (!list.IsSequence() || list.size() == 0) ctx.fail("'parts' must be a non-empty list", list);
  std::vector<PartSpec> out;
  for (size_t i = 0; i < list.size(); ++i) {
    const YAML::Node p = list[i];
    std::string name = "part #";
    name = p["name"] ? p["name"].as<std::string>() : name.append(std::to_string(i + 1));
    const Context pc = ctx.sub("part '" + name + "'");
    allowOnly(p, {"name", "box", "cylinder", "at", "yaw_deg"}, pc);
    PartSpec part;
    part.name = name;
    if (!primitive(p, pc, &part)) pc.fail("needs 'box' or 'cylinder'", p);
    if (!p["at"]) pc.fail("missing 'at' (part centre in the object frame)", p);
    part.center_O = vec3(p["at"], "at", pc, false);
    if (p["yaw_deg"]) part.yaw_rad = number(p["yaw_deg"], "yaw_deg", pc) * kDegToRad;
    out.push_back(part);
  }
  return out;
}

struct Template {
  std::string semantic_class;
  std::vector<PartSpec> parts;
};

/// What the loader keeps of each mesh import while it checks the bounds (for suggestions).
using Imports = std::map<size_t, ImportedMesh>;  // by the object's index in the file

ObjectSpec object(const YAML::Node& node, size_t index, const std::map<std::string, Template>& templates,
                  const std::string& base_dir, const Context& file_ctx, Imports* imports) {
  std::string name = "object #";  // appended, not "#" + s: GCC 12 -Wrestrict false positive
  name = node["name"] ? node["name"].as<std::string>() : name.append(std::to_string(index + 1));
  const Context ctx = file_ctx.sub("object '" + name + "'");
  allowOnly(node,
            {"name", "id", "class", "target", "pose", "scale", "template", "parts", "box", "cylinder", "mesh",
             "up_axis", "unit", "repeat"},
            ctx);
  if ((node["up_axis"] || node["unit"]) && !node["mesh"]) ctx.fail("'up_axis' and 'unit' apply to a 'mesh' only", node);
  ObjectSpec o;
  o.name = name;
  if (!node["id"]) ctx.fail("missing 'id' (instance id, > 0)", node);
  const double id = number(node["id"], "id", ctx);
  if (id < 1 || id != std::floor(id) || id > 1e9) ctx.fail("'id' must be an integer > 0", node["id"]);
  o.instance_id = static_cast<uint32_t>(id);
  if (node["target"]) o.target = node["target"].as<bool>();
  if (!node["pose"]) ctx.fail("missing 'pose'", node);
  o.pose = planarPose(node["pose"], ctx.sub("pose"));
  if (node["scale"]) {
    o.scale = node["scale"].IsSequence() ? vec3(node["scale"], "scale", ctx, true)
                                         : Vector3d::Constant(positive(node["scale"], "scale", ctx));
  }
  const int sources = (node["template"] ? 1 : 0) + (node["parts"] ? 1 : 0) + (node["mesh"] ? 1 : 0) +
                      ((node["box"] || node["cylinder"]) ? 1 : 0);
  if (sources != 1) ctx.fail("give exactly one of 'template', 'parts', 'box'/'cylinder', 'mesh'", node);
  if (node["template"]) {
    const std::string t = node["template"].as<std::string>();
    const auto it = templates.find(t);
    if (it == templates.end()) ctx.fail("unknown template '" + t + "'", node["template"]);
    o.parts = it->second.parts;
    o.semantic_class = it->second.semantic_class;
  } else if (node["parts"]) {
    o.parts = parts(node["parts"], ctx);
  } else if (node["mesh"]) {
    std::filesystem::path p = node["mesh"].as<std::string>();
    if (p.is_relative()) p = std::filesystem::path(base_dir) / p;
    o.mesh_path = p.lexically_normal().string();
    if (!std::filesystem::is_regular_file(o.mesh_path)) ctx.fail("mesh file '" + o.mesh_path + "' does not exist", node["mesh"]);
    MeshImportOptions mo;
    if (node["up_axis"]) {
      mo.up_axis = parseUpAxis(node["up_axis"].as<std::string>());
      if (!mo.up_axis) ctx.fail("'up_axis' must be X_UP, Y_UP or Z_UP", node["up_axis"]);
    }
    if (node["unit"]) mo.unit_m = positive(node["unit"], "unit", ctx);
    try {
      ImportedMesh im = importMeshFile(o.mesh_path, mo);
      o.mesh_frame = im.frame.describe();
      o.mesh_O = std::make_shared<const raycast::TriangleMesh>(std::move(im.mesh));
      if (imports != nullptr) imports->emplace(index, std::move(im));
    } catch (const Error& e) {
      ctx.fail(e.what(), node["mesh"]);
    }
  } else {
    PartSpec part;
    part.name = name;
    primitive(node, ctx, &part);
    o.parts = {part};
  }
  if (node["class"]) o.semantic_class = node["class"].as<std::string>();
  if (o.semantic_class.empty()) ctx.fail("missing 'class'", node);
  return o;
}

constexpr double kToleranceM = 1e-3;

bool fits(const AlignedBox3f& box, const AlignedBox3d& bounds) {
  return !((box.min().cast<double>().array() < bounds.min().array() - kToleranceM).any() ||
           (box.max().cast<double>().array() > bounds.max().array() + kToleranceM).any());
}

/// "; it would fit with `up_axis: Z_UP` on the object" — the smallest overrides under which
/// the object would lie inside the bounds: another up axis alone, else another common unit
/// alone, else both; or a hint when none does.
std::string suggestion(const ObjectSpec& o, const ImportedMesh& im, const AlignedBox3d& bounds) {
  const std::vector<double> units = {1.0, 0.1, 0.01, 0.001, 0.0254};
  std::vector<std::string> groups[3];  // up only, unit only, both
  for (const UpAxis up : {UpAxis::kZ, UpAxis::kY, UpAxis::kX}) {
    std::vector<double> tried = {im.frame.unit_m};
    for (const double u : units)
      if (u != im.frame.unit_m) tried.push_back(u);
    for (const double unit : tried) {
      const bool same_up = upAxisName(up) == im.frame.up_axis, same_unit = unit == im.frame.unit_m;
      if (same_up && same_unit) continue;
      ObjectSpec trial = o;
      trial.mesh_O = std::make_shared<const raycast::TriangleMesh>(reframe(im, up, unit));
      if (!fits(trial.worldMesh().bounds(), bounds)) continue;
      std::ostringstream os;
      os << '`';
      if (!same_up) os << "up_axis: " << upAxisName(up);
      if (!same_up && !same_unit) os << ", ";
      if (!same_unit) os << "unit: " << unit;
      os << '`';
      groups[same_unit ? 0 : (same_up ? 1 : 2)].push_back(os.str());
    }
  }
  for (const auto& g : groups) {
    if (g.empty()) continue;
    std::string out = "; it would fit with ";
    for (size_t i = 0; i < g.size() && i < 2; ++i) out += (i ? " or " : "") + g[i];
    return out + " on the object";
  }
  return "; no other up axis or unit makes it fit: check its pose, its scale and the mesh's origin";
}

}  // namespace

Isometry3d PlanarPose::isometry() const {
  Isometry3d T = Isometry3d::Identity();
  T.translation() = Vector3d(x_m, y_m, z_m);
  T.linear() = Eigen::AngleAxisd(yaw_rad, Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

const ObjectSpec* SceneSpec::find(uint32_t instance_id) const {
  for (const ObjectSpec& o : objects)
    if (o.instance_id == instance_id) return &o;
  return nullptr;
}

namespace {

SceneSpec parseSceneRoot(const YAML::Node& root, const std::string& source, const std::string& base_dir) {
  const Context ctx(source, "scene");
  allowOnly(root, {"name", "profile", "size", "height", "wall_thickness", "starts", "templates", "objects"}, ctx);
  SceneSpec scene;
  scene.source = source;
  if (!root["name"]) ctx.fail("missing 'name'");
  scene.name = root["name"].as<std::string>();
  if (root["profile"]) scene.profile = root["profile"].as<std::string>();
  if (scene.profile != "sim" && scene.profile != "real") ctx.fail("'profile' must be sim or real", root["profile"]);
  const YAML::Node size = root["size"];
  if (!size.IsSequence() || size.size() != 2) ctx.fail("'size' must be [sx, sy] in metres", size);
  scene.size_m = Eigen::Vector2d(positive(size[0], "size", ctx), positive(size[1], "size", ctx));
  scene.height_m = positive(root["height"], "height", ctx);
  // A building, not a planet: the maps and grids over the scene scale with its volume.
  if (scene.size_m.maxCoeff() > kMaxSceneSideM) {
    ctx.fail("'size' must be at most " + std::to_string(static_cast<int>(kMaxSceneSideM)) + " m a side (got " +
                 std::to_string(scene.size_m.maxCoeff()) + ")",
             size);
  }
  if (scene.height_m > kMaxSceneHeightM) {
    ctx.fail("'height' must be at most " + std::to_string(static_cast<int>(kMaxSceneHeightM)) + " m (got " +
                 std::to_string(scene.height_m) + ")",
             root["height"]);
  }
  if (root["wall_thickness"]) scene.wall_thickness_m = positive(root["wall_thickness"], "wall_thickness", ctx);

  if (!root["starts"] || !root["starts"].IsSequence() || root["starts"].size() == 0) {
    ctx.fail("'starts' must list at least one start pose");
  }
  for (const auto& s : root["starts"]) scene.starts.push_back(planarPose(s, ctx.sub("start")));

  std::map<std::string, Template> templates;
  if (root["templates"]) {
    for (const auto& kv : root["templates"]) {
      const std::string tname = kv.first.as<std::string>();
      const Context tc = ctx.sub("template '" + tname + "'");
      allowOnly(kv.second, {"class", "parts"}, tc);
      if (!kv.second["class"]) tc.fail("missing 'class'");
      templates[tname] = Template{kv.second["class"].as<std::string>(), parts(kv.second["parts"], tc)};
    }
  }
  if (!root["objects"] || !root["objects"].IsSequence()) ctx.fail("'objects' must be a list");
  std::map<uint32_t, std::string> ids;
  const AlignedBox3d bounds = scene.bounds();
  std::vector<ObjectSpec> expanded;
  std::vector<size_t> source_index;  // the YAML object each expanded one comes from
  Imports imports;
  for (size_t i = 0; i < root["objects"].size(); ++i) {
    const YAML::Node node = root["objects"][i];
    ObjectSpec o = object(node, i, templates, base_dir, ctx, &imports);
    // `repeat: {count: N, step: [dx, dy]}` places N copies with ids id, id+1, ... and names
    // name_1 .. name_N (racks in a row, pillars on a grid).
    if (const YAML::Node rep = node["repeat"]) {
      const Context rc = ctx.sub("object '" + o.name + "': repeat");
      allowOnly(rep, {"count", "step"}, rc);
      const double count = positive(rep["count"], "count", rc);
      if (count != std::floor(count) || count > 10000) rc.fail("'count' must be an integer in [1, 10000]", rep);
      if (!rep["step"].IsSequence() || rep["step"].size() != 2) rc.fail("'step' must be [dx, dy] in metres", rep);
      const double dx = number(rep["step"][0], "step", rc), dy = number(rep["step"][1], "step", rc);
      for (int k = 0; k < static_cast<int>(count); ++k) {
        ObjectSpec copy = o;
        copy.name = o.name + "_" + std::to_string(k + 1);
        copy.instance_id = o.instance_id + static_cast<uint32_t>(k);
        copy.pose.x_m += k * dx;
        copy.pose.y_m += k * dy;
        expanded.push_back(std::move(copy));
        source_index.push_back(i);
      }
    } else {
      source_index.push_back(i);
      expanded.push_back(std::move(o));
    }
  }
  for (size_t e = 0; e < expanded.size(); ++e) {
    ObjectSpec& o = expanded[e];
    const Context oc = ctx.sub("object '" + o.name + "'");
    if (const auto [it, fresh] = ids.emplace(o.instance_id, o.name); !fresh) {
      oc.fail("instance id " + std::to_string(o.instance_id) + " is already used by '" + it->second + "'");
    }
    const AlignedBox3f box = o.worldMesh().bounds();
    if (!fits(box, bounds)) {
      std::ostringstream os;
      os << "lies outside the scene bounds [0, " << scene.size_m.x() << "] x [0, " << scene.size_m.y()
         << "] x [0, " << scene.height_m << "] m (its box spans " << box.min().transpose() << " .. "
         << box.max().transpose() << ")";
      if (const auto it = imports.find(source_index[e]); it != imports.end()) {
        os << "; mesh imported as " << it->second.frame.describe() << ", then scaled by " << o.scale.transpose();
        os << suggestion(o, it->second, bounds);
      }
      oc.fail(os.str());
    }
    scene.objects.push_back(std::move(o));
  }
  for (const PlanarPose& s : scene.starts) {
    if (!bounds.contains(Vector3d(s.x_m, s.y_m, bounds.min().z()))) {
      ctx.fail("start (" + std::to_string(s.x_m) + ", " + std::to_string(s.y_m) + ") lies outside the floor");
    }
  }
  return scene;
}

}  // namespace

SceneSpec parseScene(const std::string& yaml_text, const std::string& source, const std::string& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw FormatError(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  try {
    return parseSceneRoot(root, source, base_dir);
  } catch (const YAML::Exception& e) {
    // A value of the wrong kind where a read did not check it (a map for a name, a list for
    // a flag): named with its line, never a yaml-cpp exception.
    throw FormatError(source + ":" + std::to_string(e.mark.line + 1) + ": bad value: " + e.msg);
  }
}

SceneSpec loadSceneFile(const std::string& path) {
  return parseScene(readWholeFile(path, "scene file", kMaxTextFileBytes), path,
                    std::filesystem::path(path).parent_path().string());
}

std::string builtinScenesDir() {
  if (const char* env = std::getenv("POSE_SCENES_DIR"); env != nullptr && *env) return env;
  return POSE_SOURCE_SCENES_DIR;
}

std::vector<std::string> builtinSceneNames() { return {"warehouse", "factory_a", "factory_b", "machine_shop", "depot"}; }

SceneSpec loadBuiltinScene(const std::string& name) {
  const std::vector<std::string> names = builtinSceneNames();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InvalidArgument("unknown scene '" + name + "' (built-in: " + list + ")");
  }
  return loadSceneFile(builtinScenesDir() + "/" + name + ".yaml");
}

}  // namespace pose::sim
