#include "pose/raycast/mesh_scene.hpp"

#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <string>

#include "pose/core/error.hpp"

namespace pose::raycast {
namespace {

const char* errorName(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE: return "none";
    case RTC_ERROR_UNKNOWN: return "unknown";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "?";
}

}  // namespace

struct MeshScene::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<GeometryLabel> labels;
  AlignedBox3f bounds;
  bool committed = false;
  bool has_spheres = false;

  explicit Impl(const MeshSceneOptions& options) {
    device = rtcNewDevice(options.embree_config.empty() ? nullptr : options.embree_config.c_str());
    if (device == nullptr) {
      throw Error("Embree: cannot create a device with configuration \"" + options.embree_config +
                  "\": " + errorName(rtcGetDeviceError(nullptr)));
    }
    scene = rtcNewScene(device);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    check("rtcNewScene");
  }
  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
  void check(const char* call) const {
    const RTCError e = rtcGetDeviceError(device);
    if (e != RTC_ERROR_NONE) throw Error(std::string("Embree: ") + call + " failed: " + errorName(e));
  }
  uint32_t attach(RTCGeometry geometry, const GeometryLabel& label) {
    rtcCommitGeometry(geometry);
    const unsigned id = rtcAttachGeometry(scene, geometry);
    rtcReleaseGeometry(geometry);
    check("rtcAttachGeometry");
    if (id != labels.size()) throw Error("Embree: unexpected geometry id");
    labels.push_back(label);
    committed = false;
    return id;
  }
  /// The hit of a ray with unit direction `dir` that Embree reports at distance t on
  /// geometry `geom_id` with geometric normal Ng (any length): one finishing step for the
  /// single-ray and the packet paths, so both give the same bits.
  MeshHit finishHit(const Vector3f& dir, float t, unsigned geom_id, const Vector3f& Ng) const {
    MeshHit hit;
    hit.distance_m = t;
    hit.geometry_id = geom_id;
    Vector3f n = Ng;
    n.normalize();
    if (n.dot(dir) > 0.0f) n = -n;
    hit.normal_W = n;
    const GeometryLabel& label = labels[geom_id];
    hit.instance_id = label.instance_id;
    hit.semantic_class = label.semantic_class;
    return hit;
  }
};

MeshScene::MeshScene() : MeshScene(MeshSceneOptions{}) {}
MeshScene::MeshScene(const MeshSceneOptions& options) : impl_(std::make_unique<Impl>(options)) {}
MeshScene::~MeshScene() = default;
MeshScene::MeshScene(MeshScene&&) noexcept = default;
MeshScene& MeshScene::operator=(MeshScene&&) noexcept = default;

uint32_t MeshScene::addMesh(const TriangleMesh& mesh_W, const GeometryLabel& label) {
  if (mesh_W.vertices.empty() || mesh_W.triangles.empty()) {
    throw InvalidArgument("MeshScene::addMesh: mesh of instance " +
                          std::to_string(label.instance_id) + " has no triangles");
  }
  for (const Vector3f& v : mesh_W.vertices) {
    if (!v.allFinite()) {
      throw InvalidArgument("MeshScene::addMesh: mesh of instance " +
                            std::to_string(label.instance_id) + " has a non-finite vertex");
    }
  }
  const auto n_vertices = static_cast<uint32_t>(mesh_W.vertices.size());
  for (const Triangle& t : mesh_W.triangles) {
    if ((t.array() >= n_vertices).any()) {
      throw InvalidArgument("MeshScene::addMesh: mesh of instance " +
                            std::to_string(label.instance_id) +
                            " has a triangle index beyond its " + std::to_string(n_vertices) +
                            " vertices");
    }
  }
  RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), n_vertices));
  auto* ib = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t),
      mesh_W.triangles.size()));
  impl_->check("rtcSetNewGeometryBuffer");
  for (size_t i = 0; i < mesh_W.vertices.size(); ++i) {
    std::memcpy(vb + 3 * i, mesh_W.vertices[i].data(), 3 * sizeof(float));
    impl_->bounds.extend(mesh_W.vertices[i]);
  }
  for (size_t i = 0; i < mesh_W.triangles.size(); ++i) {
    std::memcpy(ib + 3 * i, mesh_W.triangles[i].data(), 3 * sizeof(uint32_t));
  }
  return impl_->attach(g, label);
}

uint32_t MeshScene::addSpheres(std::span<const Vector4f> centers_radii_W,
                               const GeometryLabel& label) {
  if (centers_radii_W.empty()) {
    throw InvalidArgument("MeshScene::addSpheres: no spheres for instance " +
                          std::to_string(label.instance_id));
  }
  for (const Vector4f& s : centers_radii_W) {
    if (!s.allFinite() || s.w() <= 0.0f) {
      throw InvalidArgument("MeshScene::addSpheres: sphere of instance " +
                            std::to_string(label.instance_id) +
                            " has a non-finite centre or a radius <= 0");
    }
  }
  RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(
      g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), centers_radii_W.size()));
  impl_->check("rtcSetNewGeometryBuffer");
  for (size_t i = 0; i < centers_radii_W.size(); ++i) {
    const Vector4f& s = centers_radii_W[i];
    std::memcpy(vb + 4 * i, s.data(), 4 * sizeof(float));
    impl_->bounds.extend(Vector3f(s.head<3>().array() - s.w()));
    impl_->bounds.extend(Vector3f(s.head<3>().array() + s.w()));
  }
  impl_->has_spheres = true;
  return impl_->attach(g, label);
}

void MeshScene::commit() {
  rtcCommitScene(impl_->scene);
  impl_->check("rtcCommitScene");
  impl_->committed = true;
}

bool MeshScene::committed() const { return impl_->committed; }

MeshHit MeshScene::castRay(const Vector3f& origin_W, const Vector3f& direction_W,
                           float max_range_m) const {
  if (!impl_->committed) throw Error("MeshScene::castRay: scene not committed");
  const Vector3f dir = direction_W.normalized();
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = origin_W.x();
  rh.ray.org_y = origin_W.y();
  rh.ray.org_z = origin_W.z();
  rh.ray.dir_x = dir.x();
  rh.ray.dir_y = dir.y();
  rh.ray.dir_z = dir.z();
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = max_range_m;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.flags = 0;
  rh.ray.time = 0.0f;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(impl_->scene, &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return MeshHit{};
  return impl_->finishHit(dir, rh.ray.tfar, rh.hit.geomID, Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z));
}

void MeshScene::castRayPackets(const Vector3f& origin_W, std::span<const Vector3f> directions_W,
                               float max_range_m, std::span<MeshHit> hits_out,
                               PacketTraversal traversal) const {
  if (!impl_->committed) throw Error("MeshScene::castRayPackets: scene not committed");
  if (hits_out.size() != directions_W.size()) {
    throw InvalidArgument("MeshScene::castRayPackets: hits_out has " + std::to_string(hits_out.size()) +
                          " slots for " + std::to_string(directions_W.size()) + " rays");
  }
  if (impl_->has_spheres) {
    for (size_t i = 0; i < directions_W.size(); ++i) hits_out[i] = castRay(origin_W, directions_W[i], max_range_m);
    return;
  }
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  if (traversal == PacketTraversal::kCoherent) context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  alignas(64) RTCRayHit16 rh;
  alignas(64) int valid[kPacketSize];
  std::array<Vector3f, kPacketSize> dirs;
  for (size_t first = 0; first < directions_W.size(); first += kPacketSize) {
    const size_t n = std::min<size_t>(kPacketSize, directions_W.size() - first);
    for (size_t k = 0; k < kPacketSize; ++k) {
      // Lanes past the end repeat the packet's first ray, inactive.
      dirs[k] = directions_W[first + (k < n ? k : 0)].normalized();
      valid[k] = k < n ? -1 : 0;
      rh.ray.org_x[k] = origin_W.x();
      rh.ray.org_y[k] = origin_W.y();
      rh.ray.org_z[k] = origin_W.z();
      rh.ray.dir_x[k] = dirs[k].x();
      rh.ray.dir_y[k] = dirs[k].y();
      rh.ray.dir_z[k] = dirs[k].z();
      rh.ray.tnear[k] = 0.0f;
      rh.ray.tfar[k] = max_range_m;
      rh.ray.mask[k] = 0xFFFFFFFFu;
      rh.ray.flags[k] = 0;
      rh.ray.time[k] = 0.0f;
      rh.ray.id[k] = static_cast<unsigned>(k);
      rh.hit.geomID[k] = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0][k] = RTC_INVALID_GEOMETRY_ID;
    }
    rtcIntersect16(valid, impl_->scene, &context, &rh);
    for (size_t k = 0; k < n; ++k) {
      hits_out[first + k] = rh.hit.geomID[k] == RTC_INVALID_GEOMETRY_ID
                                ? MeshHit{}
                                : impl_->finishHit(dirs[k], rh.ray.tfar[k], rh.hit.geomID[k],
                                                   Vector3f(rh.hit.Ng_x[k], rh.hit.Ng_y[k], rh.hit.Ng_z[k]));
    }
  }
}

void MeshScene::castRays(const Vector3f& origin_W, std::span<const Vector3f> directions_W,
                         float max_range_m, std::span<MeshHit> hits_out) const {
  if (hits_out.size() != directions_W.size()) {
    throw InvalidArgument("MeshScene::castRays: hits_out has " + std::to_string(hits_out.size()) +
                          " slots for " + std::to_string(directions_W.size()) + " rays");
  }
  tbb::parallel_for(tbb::blocked_range<size_t>(0, directions_W.size(), 512),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t i = r.begin(); i != r.end(); ++i) {
                        hits_out[i] = castRay(origin_W, directions_W[i], max_range_m);
                      }
                    });
}

size_t MeshScene::numGeometries() const { return impl_->labels.size(); }

const GeometryLabel& MeshScene::label(uint32_t geometry_id) const {
  if (geometry_id >= impl_->labels.size()) {
    throw OutOfRange("MeshScene::label: geometry id " + std::to_string(geometry_id) +
                     " does not exist (" + std::to_string(impl_->labels.size()) + " geometries)");
  }
  return impl_->labels[geometry_id];
}

AlignedBox3f MeshScene::bounds() const { return impl_->bounds; }

}  // namespace pose::raycast
