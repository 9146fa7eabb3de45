// Closed mesh components: splitting a mesh into them and the strict point-inside test.
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "pose/core/error.hpp"
#include "pose/sim/scene_solids.hpp"

namespace pose::sim {
namespace {

using Vec2 = Eigen::Vector2d;

/// Twice the signed area of (u, v, q) with the edge's endpoints taken in a canonical order, so
/// that two triangles sharing an edge evaluate it bit for bit the same (negated).
double edgeFunction(const Vec2& u, const Vec2& v, const Vec2& q) {
  const bool swap = v.x() < u.x() || (v.x() == u.x() && v.y() < u.y());
  const Vec2& a = swap ? v : u;
  const Vec2& b = swap ? u : v;
  const double e = (b.x() - a.x()) * (q.y() - a.y()) - (b.y() - a.y()) * (q.x() - a.x());
  return swap ? -e : e;
}

/// The directed edge u→v of a counter-clockwise triangle owns the points on it when it runs
/// up (or left on a horizontal edge): of two triangles sharing an edge exactly one owns it.
bool ownsEdge(const Vec2& u, const Vec2& v) {
  const Vec2 d = v - u;
  return d.y() > 0.0 || (d.y() == 0.0 && d.x() < 0.0);
}

/// q inside the projected triangle (p0, p1, p2), counter-clockwise, points on an edge
/// belonging to the owner of that edge only.
bool coversPoint(const Vec2& p0, const Vec2& p1, const Vec2& p2, const Vec2& q) {
  const Vec2* p[3] = {&p0, &p1, &p2};
  for (int k = 0; k < 3; ++k) {
    const Vec2& u = *p[k];
    const Vec2& v = *p[(k + 1) % 3];
    const double e = edgeFunction(u, v, q);
    if (e < 0.0 || (e == 0.0 && !ownsEdge(u, v))) return false;
  }
  return true;
}

double pointTriangleDistance(const Vector3d& p, const Vector3d& a, const Vector3d& b, const Vector3d& c) {
  // Ericson, Real-Time Collision Detection, 5.1.5 (closest point on a triangle).
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  }
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

constexpr double kOnSurfaceM = 1e-7;

uint64_t edgeKey(uint32_t a, uint32_t b) {
  return (static_cast<uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
}

/// Makes the winding of a closed component consistent (breadth-first over shared edges) and
/// outward (positive enclosed volume), piece by piece where pieces meet only at vertices.
void orientOutward(const std::vector<Vector3f>& v, std::vector<raycast::Triangle>* tris) {
  std::map<uint64_t, std::vector<size_t>> by_edge;
  for (size_t t = 0; t < tris->size(); ++t) {
    for (int k = 0; k < 3; ++k) by_edge[edgeKey((*tris)[t][k], (*tris)[t][(k + 1) % 3])].push_back(t);
  }
  auto hasDirected = [&](const raycast::Triangle& t, uint32_t a, uint32_t b) {
    for (int k = 0; k < 3; ++k)
      if (t[k] == a && t[(k + 1) % 3] == b) return true;
    return false;
  };
  std::vector<uint8_t> done(tris->size(), 0);
  for (size_t seed = 0; seed < tris->size(); ++seed) {
    if (done[seed]) continue;
    std::vector<size_t> piece = {seed};
    done[seed] = 1;
    for (size_t head = 0; head < piece.size(); ++head) {
      const size_t t = piece[head];
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = (*tris)[t][k], b = (*tris)[t][(k + 1) % 3];
        for (size_t n : by_edge[edgeKey(a, b)]) {
          if (done[n]) continue;
          // A consistent neighbour runs the shared edge the other way (b→a).
          if (hasDirected((*tris)[n], a, b)) std::swap((*tris)[n][1], (*tris)[n][2]);
          done[n] = 1;
          piece.push_back(n);
        }
      }
    }
    double volume = 0.0;
    for (size_t t : piece) {
      const raycast::Triangle& tr = (*tris)[t];
      volume += v[tr[0]].cast<double>().dot(v[tr[1]].cast<double>().cross(v[tr[2]].cast<double>()));
    }
    if (volume < 0.0) {
      for (size_t t : piece) std::swap((*tris)[t][1], (*tris)[t][2]);
    }
  }
}

}  // namespace

/// Uniform grid of triangle boxes: the candidates near a point and in a vertical column.
struct ClosedSurface::Index {
  std::vector<Vector3d> va, vb, vc;  // per triangle, world frame
  std::vector<raycast::Triangle> tris;
  AlignedBox3d box;
  double cell = 0.25;
  Eigen::Vector3i dims = Eigen::Vector3i::Ones();
  std::vector<std::vector<uint32_t>> cells;
  Eigen::Vector3i cellOf(const Vector3d& p) const {
    Eigen::Vector3i out;
    for (int i = 0; i < 3; ++i) {
      out[i] = std::clamp(static_cast<int>(std::floor((p[i] - box.min()[i]) / cell)), 0, dims[i] - 1);
    }
    return out;
  }
  size_t flat(const Eigen::Vector3i& k) const {
    return (static_cast<size_t>(k.z()) * static_cast<size_t>(dims.y()) + static_cast<size_t>(k.y())) *
               static_cast<size_t>(dims.x()) +
           static_cast<size_t>(k.x());
  }
  /// Triangles whose box (inflated by 1e-6 m) overlaps the column of cells over (x, y).
  void column(double x, double y, std::vector<uint32_t>* out) const {
    out->clear();
    const Eigen::Vector3i c0 = cellOf(Vector3d(x, y, box.min().z()));
    for (int k = 0; k < dims.z(); ++k) {
      for (uint32_t t : cells[flat(Eigen::Vector3i(c0.x(), c0.y(), k))]) out->push_back(t);
    }
    std::sort(out->begin(), out->end());
    out->erase(std::unique(out->begin(), out->end()), out->end());
  }
  /// Twice the projected area sign and the z of the plane over q, if the projected triangle
  /// covers q under the ownership rule.
  bool crossingAt(uint32_t t, const Vec2& q, double* z) const {
    Vec2 p0 = va[t].head<2>(), p1 = vb[t].head<2>(), p2 = vc[t].head<2>();
    Vector3d A = va[t], B = vb[t], C = vc[t];
    const double area = edgeFunction(p0, p1, p2);
    if (area == 0.0) return false;  // vertical: the line cannot cross it
    if (area < 0.0) {
      std::swap(p1, p2);
      std::swap(B, C);
    }
    if (!coversPoint(p0, p1, p2, q)) return false;
    // Barycentric interpolation of z over the projected triangle.
    const double w0 = edgeFunction(p1, p2, q), w1 = edgeFunction(p2, p0, q), w2 = edgeFunction(p0, p1, q);
    const double s = w0 + w1 + w2;
    *z = (w0 * A.z() + w1 * B.z() + w2 * C.z()) / s;
    return true;
  }
};

ClosedSurface::ClosedSurface(const std::vector<Vector3f>& vertices_W, std::vector<raycast::Triangle> triangles)
    : index_(std::make_unique<Index>()) {
  requireArgument(!triangles.empty(), "ClosedSurface", "triangles", 0, "must not be empty");
  orientOutward(vertices_W, &triangles);
  Index& ix = *index_;
  ix.tris = std::move(triangles);
  box_.setEmpty();
  for (const raycast::Triangle& t : ix.tris) {
    ix.va.push_back(vertices_W[t[0]].cast<double>());
    ix.vb.push_back(vertices_W[t[1]].cast<double>());
    ix.vc.push_back(vertices_W[t[2]].cast<double>());
    box_.extend(ix.va.back());
    box_.extend(ix.vb.back());
    box_.extend(ix.vc.back());
  }
  ix.box = box_;
  const Vector3d size = box_.sizes();
  // About 8 triangles per cell on average, cells no smaller than 5 cm.
  const double target_cells = std::max(1.0, static_cast<double>(ix.tris.size()) / 8.0);
  const double vol = std::max(1e-9, size.x() * size.y() * std::max(size.z(), 1e-3));
  ix.cell = std::max(0.05, std::cbrt(vol / target_cells));
  for (int i = 0; i < 3; ++i) ix.dims[i] = std::max(1, static_cast<int>(std::ceil(size[i] / ix.cell)));
  ix.cells.resize(static_cast<size_t>(ix.dims.x()) * static_cast<size_t>(ix.dims.y()) * static_cast<size_t>(ix.dims.z()));
  for (uint32_t t = 0; t < ix.tris.size(); ++t) {
    AlignedBox3d tb(ix.va[t]);
    tb.extend(ix.vb[t]);
    tb.extend(ix.vc[t]);
    const Eigen::Vector3i lo = ix.cellOf(tb.min() - Vector3d::Constant(1e-6));
    const Eigen::Vector3i hi = ix.cellOf(tb.max() + Vector3d::Constant(1e-6));
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) ix.cells[ix.flat({x, y, z})].push_back(t);
  }
}

ClosedSurface::~ClosedSurface() = default;
ClosedSurface::ClosedSurface(ClosedSurface&&) noexcept = default;
ClosedSurface& ClosedSurface::operator=(ClosedSurface&&) noexcept = default;

const std::vector<raycast::Triangle>& ClosedSurface::triangles() const { return index_->tris; }

bool ClosedSurface::contains(const Vector3d& p) const {
  if (!box_.contains(p)) return false;
  const Index& ix = *index_;
  for (uint32_t t : ix.cells[ix.flat(ix.cellOf(p))]) {
    if (pointTriangleDistance(p, ix.va[t], ix.vb[t], ix.vc[t]) < kOnSurfaceM) return false;
  }
  std::vector<uint32_t> col;
  ix.column(p.x(), p.y(), &col);
  const Vec2 q = p.head<2>();
  int above = 0;
  for (uint32_t t : col) {
    double z = 0.0;
    if (ix.crossingAt(t, q, &z) && z > p.z()) ++above;
  }
  return (above & 1) != 0;
}

std::vector<double> ClosedSurface::crossings(double x_m, double y_m) const {
  std::vector<double> zs;
  if (x_m < box_.min().x() || x_m > box_.max().x() || y_m < box_.min().y() || y_m > box_.max().y()) return zs;
  const Index& ix = *index_;
  std::vector<uint32_t> col;
  ix.column(x_m, y_m, &col);
  const Vec2 q(x_m, y_m);
  for (uint32_t t : col) {
    double z = 0.0;
    if (ix.crossingAt(t, q, &z)) zs.push_back(z);
  }
  std::sort(zs.begin(), zs.end());
  return zs;
}

MeshComponents splitComponents(const raycast::TriangleMesh& mesh) {
  // Union-find over vertices joined by triangles.
  std::vector<uint32_t> parent(mesh.vertices.size());
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const raycast::Triangle& t : mesh.triangles) {
    const uint32_t r0 = find(t[0]);
    parent[find(t[1])] = r0;
    parent[find(t[2])] = r0;
  }
  std::map<uint32_t, std::vector<raycast::Triangle>> groups;
  for (const raycast::Triangle& t : mesh.triangles) {
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;  // degenerate: no surface
    groups[find(t[0])].push_back(t);
  }
  MeshComponents out;
  for (auto& [root, tris] : groups) {
    std::map<uint64_t, int> uses;
    for (const raycast::Triangle& t : tris) {
      for (int k = 0; k < 3; ++k) ++uses[edgeKey(t[k], t[(k + 1) % 3])];
    }
    const bool closed = std::all_of(uses.begin(), uses.end(), [](const auto& kv) { return kv.second == 2; });
    (closed ? out.closed : out.open).push_back(std::move(tris));
  }
  return out;
}

}  // namespace pose::sim
