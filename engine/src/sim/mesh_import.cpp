#include "pose/sim/mesh_import.hpp"

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "pose/core/error.hpp"

namespace pose::sim {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string numberText(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// Collada's <asset> declarations, read from the file's text (Assimp applies the unit itself
/// but does not report the up axis).
struct ColladaAsset {
  std::optional<UpAxis> up_axis;
  std::optional<double> unit_m;
};

bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
bool isWordChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_'; }

/// The text of the first <tag>…</tag> in `xml`, whitespace trimmed.
std::optional<std::string> elementText(const std::string& xml, const std::string& tag) {
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  const size_t a = xml.find(open);
  if (a == std::string::npos) return std::nullopt;
  size_t b = a + open.size();
  const size_t e = xml.find(close, b);
  if (e == std::string::npos) return std::nullopt;
  size_t f = e;
  while (b < f && isSpace(xml[b])) ++b;
  while (f > b && isSpace(xml[f - 1])) --f;
  return xml.substr(b, f - b);
}

/// The value of attribute `attr` (attr="…") in the first <tag …> of `xml`.
std::optional<std::string> attributeOf(const std::string& xml, const std::string& tag, const std::string& attr) {
  const std::string open = "<" + tag;
  for (size_t a = xml.find(open); a != std::string::npos; a = xml.find(open, a + 1)) {
    const size_t name_end = a + open.size();
    if (name_end < xml.size() && isWordChar(xml[name_end])) continue;  // <unitx …>, not <unit …>
    const size_t tag_end = xml.find('>', name_end);
    if (tag_end == std::string::npos) return std::nullopt;
    for (size_t k = xml.find(attr, name_end); k != std::string::npos && k < tag_end; k = xml.find(attr, k + 1)) {
      if (isWordChar(xml[k - 1]) || (k + attr.size() < xml.size() && isWordChar(xml[k + attr.size()]))) continue;
      size_t i = k + attr.size();
      while (i < xml.size() && isSpace(xml[i])) ++i;
      if (i == xml.size() || xml[i] != '=') continue;
      ++i;
      while (i < xml.size() && isSpace(xml[i])) ++i;
      if (i == xml.size() || xml[i] != '"') continue;
      const size_t q = xml.find('"', i + 1);
      if (q == std::string::npos || q == i + 1) return std::nullopt;
      return xml.substr(i + 1, q - i - 1);
    }
    return std::nullopt;
  }
  return std::nullopt;
}

// A scan, not std::regex: libstdc++'s regex executor recurses once per matched character,
// so a hostile file with a long <up_axis> overflowed the stack (a crash, found by review).
ColladaAsset colladaAsset(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(1 << 20, '\0');  // the asset block comes first
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  const size_t end = head.find("</asset>");
  if (end != std::string::npos) head.resize(end);
  ColladaAsset a;
  if (const std::optional<std::string> up = elementText(head, "up_axis")) a.up_axis = parseUpAxis(*up);
  if (const std::optional<std::string> unit = attributeOf(head, "unit", "meter")) {
    try {
      a.unit_m = std::stod(*unit);
    } catch (const std::exception&) {
    }
  }
  return a;
}

template <typename T>
std::optional<T> metaValue(const aiScene* scene, const char* key) {
  T v{};
  if (scene->mMetaData != nullptr && scene->mMetaData->Get(key, v)) return v;
  return std::nullopt;
}

std::string formatOf(const aiScene* scene, const std::string& path) {
  const auto f = metaValue<aiString>(scene, "SourceAsset_Format");
  const std::string name = f ? lower(f->C_Str()) : "";
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  if (name.find("collada") != std::string::npos || ext == ".dae") return "Collada";
  if (name.find("gltf") != std::string::npos || ext == ".gltf" || ext == ".glb") return "glTF";
  if (name.find("fbx") != std::string::npos || ext == ".fbx") return "FBX";
  return ext.empty() ? "unknown" : ext.substr(1);
}

/// The FBX axis system: scene x = coord axis, scene y = −front axis, scene z = up axis
/// (Maya's y-up default becomes (x, −z, y), 3ds Max's z-up stays as it is).
bool fbxAxes(const aiScene* scene, Matrix3d* R, std::string* up_name) {
  const auto up = metaValue<int32_t>(scene, "UpAxis"), up_sign = metaValue<int32_t>(scene, "UpAxisSign");
  const auto front = metaValue<int32_t>(scene, "FrontAxis"), front_sign = metaValue<int32_t>(scene, "FrontAxisSign");
  const auto coord = metaValue<int32_t>(scene, "CoordAxis"), coord_sign = metaValue<int32_t>(scene, "CoordAxisSign");
  if (!up || !front || !coord) return false;
  const int u = *up, f = *front, c = *coord;
  if (u < 0 || u > 2 || f < 0 || f > 2 || c < 0 || c > 2 || u == f || u == c || f == c) return false;
  const double su = up_sign.value_or(1) < 0 ? -1 : 1, sf = front_sign.value_or(1) < 0 ? -1 : 1,
               sc = coord_sign.value_or(1) < 0 ? -1 : 1;
  R->setZero();
  (*R)(0, c) = sc;
  (*R)(1, f) = -sf;
  (*R)(2, u) = su;
  *up_name = std::string(su < 0 ? "-" : "") + "XYZ"[u] + "_UP";
  return true;
}

/// Appends every mesh instance under `node`, transformed by its accumulated node transform.
void appendNode(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, raycast::TriangleMesh* out) {
  const aiMatrix4x4 T = parent * node->mTransformation;
  for (unsigned i = 0; i < node->mNumMeshes; ++i) {
    const aiMesh* mesh = scene->mMeshes[node->mMeshes[i]];
    const auto base = static_cast<uint32_t>(out->vertices.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D p = T * mesh->mVertices[v];
      out->vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines carry no surface
      // A mirroring node transform (negative determinant) flips the winding: keep it outward.
      const bool flip = T.Determinant() < 0;
      out->triangles.emplace_back(base + face.mIndices[0], base + face.mIndices[flip ? 2 : 1],
                                  base + face.mIndices[flip ? 1 : 2]);
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) appendNode(scene, node->mChildren[c], T, out);
}

}  // namespace

std::string upAxisName(UpAxis axis) {
  switch (axis) {
    case UpAxis::kX: return "X_UP";
    case UpAxis::kY: return "Y_UP";
    case UpAxis::kZ: return "Z_UP";
  }
  return "Z_UP";
}

std::optional<UpAxis> parseUpAxis(const std::string& text) {
  const std::string t = lower(text);
  if (t == "x_up" || t == "x") return UpAxis::kX;
  if (t == "y_up" || t == "y") return UpAxis::kY;
  if (t == "z_up" || t == "z") return UpAxis::kZ;
  return std::nullopt;
}

Matrix3d upAxisToZ(UpAxis axis) {
  Matrix3d R;
  switch (axis) {
    case UpAxis::kZ: R.setIdentity(); break;
    case UpAxis::kY: R << 1, 0, 0, 0, 0, -1, 0, 1, 0; break;   // (x, y, z) → (x, −z, y)
    case UpAxis::kX: R << 0, -1, 0, 0, 0, -1, 1, 0, 0; break;  // (x, y, z) → (−y, −z, x)
  }
  return R;
}

std::string MeshFrame::describe() const {
  return up_axis + " (" + up_source + "), " + numberText(unit_m) + " m per unit (" + unit_source + ")";
}

raycast::TriangleMesh reframe(const ImportedMesh& im, UpAxis up_axis, double unit_m) {
  raycast::TriangleMesh out = im.raw;
  const Matrix3d M = upAxisToZ(up_axis) * (unit_m / im.raw_unit_m);
  for (Vector3f& v : out.vertices) v = (M * v.cast<double>()).cast<float>();
  return out;
}

ImportedMesh importMeshFile(const std::string& path, const MeshImportOptions& options) {
  if (!std::filesystem::is_regular_file(path)) throw IoError("mesh file '" + path + "' does not exist");
  if (options.unit_m && !(*options.unit_m > 0.0 && std::isfinite(*options.unit_m))) {
    throw InvalidArgument("mesh file '" + path + "': unit must be a positive number of metres per file unit (got " +
                          numberText(*options.unit_m) + ")");
  }
  Assimp::Importer importer;
  // Keep a Collada file in its own axes: the up axis is applied below, with the others'.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // No aiProcess_PreTransformVertices: it merges meshes of one material, and the vertices
  // they share would glue touching parts into one (non-manifold) surface. Each mesh keeps
  // its own vertices; the node transforms are applied below.
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw FormatError("mesh file '" + path + "' cannot be read: " + importer.GetErrorString());
  }
  ImportedMesh im;
  raycast::TriangleMesh& raw = im.raw;
  appendNode(scene, scene->mRootNode, aiMatrix4x4(), &raw);
  if (raw.triangles.empty()) throw FormatError("mesh file '" + path + "' holds no triangles");

  MeshFrame& fr = im.frame;
  fr.format = formatOf(scene, path);
  double file_unit_m = 1.0;  // the file's declared unit
  fr.up_axis = "Z_UP";
  fr.up_source = "assumed: " + fr.format + " declares no up axis";
  fr.unit_source = "assumed: " + fr.format + " declares no unit";
  if (fr.format == "Collada") {
    const ColladaAsset a = colladaAsset(path);
    const UpAxis up = a.up_axis.value_or(UpAxis::kY);
    fr.R_S_F = upAxisToZ(up);
    fr.up_axis = upAxisName(up);
    fr.up_source = a.up_axis ? "declared by the file's <up_axis>" : "Collada's default: no <up_axis>";
    file_unit_m = a.unit_m.value_or(1.0);
    im.raw_unit_m = file_unit_m;  // Assimp scales Collada by <unit meter> itself
    fr.unit_source = a.unit_m ? "declared by the file's <unit meter>" : "Collada's default: no <unit>";
  } else if (fr.format == "glTF") {
    fr.R_S_F = upAxisToZ(UpAxis::kY);
    fr.up_axis = "Y_UP";
    fr.up_source = fr.unit_source = "the glTF convention";
  } else if (fr.format == "FBX") {
    std::string up_name;
    if (fbxAxes(scene, &fr.R_S_F, &up_name)) {
      fr.up_axis = up_name;
      fr.up_source = "declared by the file's GlobalSettings";
    }
    if (const auto cm = metaValue<float>(scene, "UnitScaleFactor"); cm && *cm > 0.0f) {
      file_unit_m = static_cast<double>(*cm) / 100.0;
      fr.unit_source = "declared by the file's UnitScaleFactor";
    } else if (const auto cmd = metaValue<double>(scene, "UnitScaleFactor"); cmd && *cmd > 0.0) {
      file_unit_m = *cmd / 100.0;
      fr.unit_source = "declared by the file's UnitScaleFactor";
    }
  }
  if (options.up_axis) {
    fr.R_S_F = upAxisToZ(*options.up_axis);
    fr.up_axis = upAxisName(*options.up_axis);
    fr.up_source = "scene file override";
  }
  fr.unit_m = file_unit_m;
  if (options.unit_m) {
    fr.unit_m = *options.unit_m;
    fr.unit_source = "scene file override";
  }
  im.mesh = raw;
  const Matrix3d M = fr.R_S_F * (fr.unit_m / im.raw_unit_m);
  for (Vector3f& v : im.mesh.vertices) v = (M * v.cast<double>()).cast<float>();
  return im;
}

raycast::TriangleMesh importMesh(const std::string& path) { return importMeshFile(path).mesh; }

}  // namespace pose::sim
