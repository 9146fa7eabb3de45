#include "pose/sim/scene_solids.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"

namespace pose::sim {
namespace {

/// A primitive of some object, with the world-to-part transform for inside tests.
struct PlacedPart {
  Isometry3d T_O_W;  // world -> object
  Vector3d inv_scale;
  Isometry3d T_P_O;  // (unscaled) object -> part
  PartSpec::Shape shape;
  Vector3d half;     // half extents in the part frame
  AlignedBox3d box_W;
  bool contains(const Vector3d& q_W) const {
    const Vector3d q = T_P_O * (T_O_W * q_W).cwiseProduct(inv_scale);
    if (shape == PartSpec::Shape::kBox) return (q.cwiseAbs().array() < half.array()).all();
    return q.head<2>().norm() < half.x() && std::abs(q.z()) < half.z();
  }
};

std::vector<PlacedPart> placedParts(const SceneSpec& scene) {
  std::vector<PlacedPart> out;
  for (const ObjectSpec& o : scene.objects) {
    if (o.mesh_O) continue;
    const Isometry3d T_W_O = o.pose.isometry();
    for (const PartSpec& p : o.parts) {
      PlacedPart pp;
      pp.T_O_W = T_W_O.inverse();
      pp.inv_scale = o.scale.cwiseInverse();
      pp.T_P_O = isometryFromYawPitchRoll(p.center_O, p.yaw_rad, 0, 0).inverse();
      pp.shape = p.shape;
      pp.half = p.size_m / 2;
      ObjectSpec single = o;  // world box of this part alone
      single.parts = {p};
      // The mesh's box, widened by what the analytic shape may stick out of it (a cylinder
      // bulges up to r(1 − cos 7.5°) ≈ 0.9 % of r between the 24 facets' corners).
      const AlignedBox3f b = single.worldMesh().bounds();
      const double margin = 1e-3 + 0.01 * b.sizes().cast<double>().maxCoeff();
      pp.box_W = AlignedBox3d(b.min().cast<double>() - Vector3d::Constant(margin),
                              b.max().cast<double>() + Vector3d::Constant(margin));
      out.push_back(pp);
    }
  }
  return out;
}

/// Buckets of boxes on a 2D grid over the floor, for "which solids may contain this point".
class BoxBuckets {
 public:
  BoxBuckets(const Eigen::Vector2d& size_m, double cell_m) : cell_(cell_m) {
    nx_ = std::max(1, static_cast<int>(std::ceil(size_m.x() / cell_m)));
    ny_ = std::max(1, static_cast<int>(std::ceil(size_m.y() / cell_m)));
    buckets_.resize(static_cast<size_t>(nx_) * static_cast<size_t>(ny_));
  }
  void add(const AlignedBox3d& b, uint32_t id) {
    const auto [i0, j0] = cell(b.min().x(), b.min().y());
    const auto [i1, j1] = cell(b.max().x(), b.max().y());
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) buckets_[static_cast<size_t>(j) * static_cast<size_t>(nx_) + static_cast<size_t>(i)].push_back(id);
  }
  const std::vector<uint32_t>& at(double x, double y) const {
    const auto [i, j] = cell(x, y);
    return buckets_[static_cast<size_t>(j) * static_cast<size_t>(nx_) + static_cast<size_t>(i)];
  }

 private:
  std::pair<int, int> cell(double x, double y) const {
    return {std::clamp(static_cast<int>(std::floor(x / cell_)), 0, nx_ - 1),
            std::clamp(static_cast<int>(std::floor(y / cell_)), 0, ny_ - 1)};
  }
  double cell_;
  int nx_ = 1, ny_ = 1;
  std::vector<std::vector<uint32_t>> buckets_;
};

void addTriangles(const raycast::TriangleMesh& mesh, const std::vector<raycast::Triangle>& tris, bool two_sided,
                  std::vector<SurfaceTriangle>* out) {
  for (const raycast::Triangle& t : tris) {
    out->push_back({mesh.vertices[t[0]].cast<double>(), mesh.vertices[t[1]].cast<double>(),
                    mesh.vertices[t[2]].cast<double>(), two_sided});
  }
}

}  // namespace

struct SceneSolids::Solids {
  std::vector<PlacedPart> parts;
  std::vector<ClosedSurface> closed;
  BoxBuckets part_buckets, closed_buckets;
  Eigen::Vector2d floor_m;
  Solids(const Eigen::Vector2d& floor) : part_buckets(floor, 1.0), closed_buckets(floor, 1.0), floor_m(floor) {}
  bool inside(const Vector3d& q) const {
    // Floor and walls are closed: a point on the floor is not free space (so a face touching
    // another part that stands on the floor does not count along the crease either).
    if (q.z() <= 0.0 || q.x() <= 0.0 || q.y() <= 0.0 || q.x() >= floor_m.x() || q.y() >= floor_m.y()) return true;
    for (uint32_t k : part_buckets.at(q.x(), q.y())) {
      if (parts[k].box_W.contains(q) && parts[k].contains(q)) return true;
    }
    for (uint32_t k : closed_buckets.at(q.x(), q.y())) {
      if (closed[k].contains(q)) return true;
    }
    return false;
  }
};

/// Bit grids over the scene volume: blocked cells and the exterior reached by the fill.
struct SceneSolids::Grid {
  double cell = 0.05;
  Eigen::Vector3i dims = Eigen::Vector3i::Ones();
  std::vector<uint64_t> blocked, exterior;
  size_t flat(const Eigen::Vector3i& c) const {
    return (static_cast<size_t>(c.z()) * static_cast<size_t>(dims.y()) + static_cast<size_t>(c.y())) *
               static_cast<size_t>(dims.x()) +
           static_cast<size_t>(c.x());
  }
  bool inGrid(const Eigen::Vector3i& c) const { return (c.array() >= 0).all() && (c.array() < dims.array()).all(); }
  static bool get(const std::vector<uint64_t>& bits, size_t i) { return (bits[i >> 6] >> (i & 63)) & 1u; }
  static void set(std::vector<uint64_t>& bits, size_t i) { bits[i >> 6] |= uint64_t{1} << (i & 63); }
  Vector3d centre(const Eigen::Vector3i& c) const { return (c.cast<double>().array() + 0.5).matrix() * cell; }
  /// Cells whose centres lie in [lo, hi] along axis a.
  std::pair<int, int> centresIn(double lo, double hi, int a) const {
    return {std::max(0, static_cast<int>(std::ceil(lo / cell - 0.5))),
            std::min(dims[a] - 1, static_cast<int>(std::floor(hi / cell - 0.5)))};
  }
};

SceneSolids::SceneSolids(const SimWorld& world, const std::vector<Vector3d>& seeds_W, const SceneSolidsOptions& options)
    : world_(&world), solids_(std::make_unique<Solids>(world.spec.size_m)), grid_(std::make_unique<Grid>()) {
  requireArgument(options.cell_m > 0.0, "SceneSolidsOptions", "cell_m", options.cell_m, "must be > 0");
  const SceneSpec& spec = world.spec;
  Solids& s = *solids_;
  s.parts = placedParts(spec);
  for (uint32_t k = 0; k < s.parts.size(); ++k) s.part_buckets.add(s.parts[k].box_W, k);
  surfaces_.resize(spec.objects.size());
  std::vector<std::vector<SurfaceTriangle>> open_surfaces;  // rasterised into the grid below
  for (size_t i = 0; i < spec.objects.size(); ++i) {
    const raycast::TriangleMesh& mesh = world.object_meshes_W[i];
    if (!spec.objects[i].mesh_O) {
      addTriangles(mesh, mesh.triangles, false, &surfaces_[i]);
      continue;
    }
    MeshComponents comps = splitComponents(mesh);
    for (auto& tris : comps.closed) {
      s.closed.emplace_back(mesh.vertices, std::move(tris));
      addTriangles(mesh, s.closed.back().triangles(), false, &surfaces_[i]);
      s.closed_buckets.add(s.closed.back().box(), static_cast<uint32_t>(s.closed.size() - 1));
      ++closed_count_;
    }
    for (const auto& tris : comps.open) {
      addTriangles(mesh, tris, true, &surfaces_[i]);
      ++open_count_;
    }
  }

  Grid& g = *grid_;
  g.cell = options.cell_m;
  const Vector3d extent(spec.size_m.x(), spec.size_m.y(), spec.height_m);
  // Sized before anything is allocated (or cast to int): two bit grids over the volume.
  const Vector3d cells = (extent / g.cell).array().ceil().max(1.0).matrix();
  if (!(cells.prod() <= static_cast<double>(kMaxFloodCells))) {
    std::ostringstream why;
    why << "ground truth: the exterior flood fill needs " << cells.prod() << " cells of " << g.cell << " m over the "
        << extent.x() << " x " << extent.y() << " x " << extent.z() << " m scene (at most 2^33: 2 GiB of bit grids); "
        << "coarsen ground_truth.flood_cell_m or split the scene";
    throw InvalidArgument(why.str());
  }
  for (int a = 0; a < 3; ++a) g.dims[a] = static_cast<int>(cells[a]);
  const size_t n = static_cast<size_t>(g.dims.x()) * static_cast<size_t>(g.dims.y()) * static_cast<size_t>(g.dims.z());
  g.blocked.assign((n + 63) / 64, 0);
  g.exterior.assign((n + 63) / 64, 0);
  // Primitives: cells whose centre is inside.
  for (const PlacedPart& p : s.parts) {
    const auto [x0, x1] = g.centresIn(p.box_W.min().x(), p.box_W.max().x(), 0);
    const auto [y0, y1] = g.centresIn(p.box_W.min().y(), p.box_W.max().y(), 1);
    const auto [z0, z1] = g.centresIn(p.box_W.min().z(), p.box_W.max().z(), 2);
    for (int z = z0; z <= z1; ++z)
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          if (p.contains(g.centre({x, y, z}))) Grid::set(g.blocked, g.flat({x, y, z}));
        }
  }
  // Closed components: per column, the cells between pairs of crossings.
  for (const ClosedSurface& c : s.closed) {
    const auto [x0, x1] = g.centresIn(c.box().min().x(), c.box().max().x(), 0);
    const auto [y0, y1] = g.centresIn(c.box().min().y(), c.box().max().y(), 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Vector3d col = g.centre({x, y, 0});
        const std::vector<double> zs = c.crossings(col.x(), col.y());
        for (size_t k = 0; k + 1 < zs.size(); k += 2) {
          const auto [z0, z1] = g.centresIn(zs[k], zs[k + 1], 2);
          for (int z = z0; z <= z1; ++z) Grid::set(g.blocked, g.flat({x, y, z}));
        }
      }
  }
  // Open components: every cell a triangle passes through (samples at a third of a cell).
  const double spacing = g.cell / 3.0;
  for (const auto& tris : surfaces_) {
    for (const SurfaceTriangle& t : tris) {
      if (!t.two_sided) continue;
      const double longest = std::max({(t.b_W - t.a_W).norm(), (t.c_W - t.b_W).norm(), (t.a_W - t.c_W).norm()});
      const int m = std::max(1, static_cast<int>(std::ceil(longest / spacing)));
      for (int i = 0; i <= m; ++i)
        for (int j = 0; i + j <= m; ++j) {
          const Vector3d p = t.a_W + (t.b_W - t.a_W) * (static_cast<double>(i) / m) +
                             (t.c_W - t.a_W) * (static_cast<double>(j) / m);
          const Eigen::Vector3i c = (p / g.cell).array().floor().cast<int>();
          if (g.inGrid(c)) Grid::set(g.blocked, g.flat(c));
        }
    }
  }
  for (size_t w = 0; w < g.blocked.size(); ++w) blocked_cells_ += static_cast<size_t>(__builtin_popcountll(g.blocked[w]));
  // Flood fill, breadth first by layers, from the seeds' cells.
  std::vector<Eigen::Vector3i> frontier, next;
  for (const Vector3d& p : seeds_W) {
    const Eigen::Vector3i c = (p / g.cell).array().floor().cast<int>();
    if (!g.inGrid(c) || Grid::get(g.blocked, g.flat(c)) || Grid::get(g.exterior, g.flat(c))) continue;
    Grid::set(g.exterior, g.flat(c));
    frontier.push_back(c);
  }
  const Eigen::Vector3i steps[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  while (!frontier.empty()) {
    exterior_cells_ += frontier.size();
    next.clear();
    for (const Eigen::Vector3i& c : frontier) {
      for (const Eigen::Vector3i& d : steps) {
        const Eigen::Vector3i m = c + d;
        if (!g.inGrid(m)) continue;
        const size_t f = g.flat(m);
        if (Grid::get(g.blocked, f) || Grid::get(g.exterior, f)) continue;
        Grid::set(g.exterior, f);
        next.push_back(m);
      }
    }
    frontier.swap(next);
  }
}

SceneSolids::~SceneSolids() = default;

bool SceneSolids::insideSolid(const Vector3d& p_W) const { return solids_->inside(p_W); }

bool SceneSolids::blocked(const Eigen::Vector3i& c) const { return Grid::get(grid_->blocked, grid_->flat(c)); }
bool SceneSolids::isExterior(const Eigen::Vector3i& c) const { return Grid::get(grid_->exterior, grid_->flat(c)); }

Exterior SceneSolids::exterior(const Vector3d& q_W) const {
  const Grid& g = *grid_;
  if (q_W.z() >= world_->spec.height_m) return Exterior::kExterior;  // above the walls: open
  // The eight cell centres around q.
  const Eigen::Vector3i base = (q_W / g.cell - Vector3d::Constant(0.5)).array().floor().cast<int>();
  bool usable = false;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3i c = base + Eigen::Vector3i(k & 1, (k >> 1) & 1, (k >> 2) & 1);
    if (!g.inGrid(c) || blocked(c)) continue;
    const Vector3d to = g.centre(c) - q_W;
    const double d = to.norm();
    if (d > 1e-9) {
      const raycast::MeshHit hit =
          world_->scene.castRay(q_W.cast<float>(), to.cast<float>(), static_cast<float>(d));
      if (hit.hit()) continue;  // the centre lies behind geometry
    }
    if (isExterior(c)) return Exterior::kExterior;
    usable = true;
  }
  return usable ? Exterior::kEnclosed : Exterior::kUnresolved;
}

const std::vector<SurfaceTriangle>& SceneSolids::surface(size_t object_index) const {
  return surfaces_.at(object_index);
}

}  // namespace pose::sim
