#include "pose/planning/path_search.hpp"

#include <algorithm>
#include <cmath>
#include <queue>

namespace pose::planning {
namespace {

constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
constexpr double kSqrt2 = 1.4142135623730951;
/// Cost factor for leaving a blocked start region (see DistanceField).
constexpr double kEscapeCost = 10.0;

struct QueueEntry {
  double key;
  int cell;
  bool operator>(const QueueEntry& o) const { return key > o.key || (key == o.key && cell > o.cell); }
};
using MinQueue = std::priority_queue<QueueEntry, std::vector<QueueEntry>, std::greater<>>;

/// Cost of moving from cell `from` into neighbour `to` (k-th direction), or infinity.
double moveCost(const TraversabilityGrid& g, int from, int to, int k) {
  const double len = (k < 4 ? 1.0 : kSqrt2) * g.options().cell_m;
  const double f = g.stepCost(to);
  if (f < kUnreachable) return len * f;
  return g.blocked(from) ? len * kEscapeCost : kUnreachable;
}

/// Calls fn(neighbour, move cost) for every finite move out of `cell` into a neighbour
/// that skip(neighbour) does not rule out (checked first: it saves the cost lookup).
template <typename Skip, typename Fn>
void forEachMove(const TraversabilityGrid& g, int cell, Skip&& skip, Fn&& fn) {
  const Vector2i c = g.cellOfIndex(cell);
  for (int k = 0; k < 8; ++k) {
    const Vector2i nb(c.x() + kDx[k], c.y() + kDy[k]);
    if (!g.inside(nb)) continue;
    const int v = g.index(nb);
    if (skip(v)) continue;
    const double w = moveCost(g, cell, v, k);
    if (w != kUnreachable) fn(v, w);
  }
}

}  // namespace

DistanceField::DistanceField(const TraversabilityGrid& grid, int source, std::span<const int> targets)
    : grid_(&grid), source_(source) {
  const int n = grid.numCells();
  cost_.assign(static_cast<size_t>(n), kUnreachable);
  parent_.assign(static_cast<size_t>(n), -1);
  std::vector<uint8_t> done(static_cast<size_t>(n), 0);
  std::vector<uint8_t> wanted;
  size_t remaining = 0;
  if (!targets.empty()) {
    wanted.assign(static_cast<size_t>(n), 0);
    for (int t : targets) {
      if (t >= 0 && t < n && !wanted[static_cast<size_t>(t)]) {
        wanted[static_cast<size_t>(t)] = 1;
        ++remaining;
      }
    }
  }
  MinQueue q;
  cost_[static_cast<size_t>(source)] = 0.0;
  q.push({0.0, source});
  while (!q.empty()) {
    const QueueEntry e = q.top();
    q.pop();
    const auto u = static_cast<size_t>(e.cell);
    if (done[u]) continue;
    done[u] = 1;
    ++settled_;
    if (!wanted.empty() && wanted[u] && --remaining == 0) break;
    const auto settled = [&](int v) { return done[static_cast<size_t>(v)] != 0; };
    forEachMove(grid, e.cell, settled, [&](int v, double w) {
      const auto vi = static_cast<size_t>(v);
      if (e.key + w >= cost_[vi]) return;
      cost_[vi] = e.key + w;
      parent_[vi] = e.cell;
      q.push({cost_[vi], v});
    });
  }
  // Costs of cells reached but not settled (early stop) are upper bounds: drop them so that
  // cost() is exact wherever it is finite.
  if (!wanted.empty()) {
    for (size_t i = 0; i < cost_.size(); ++i) {
      if (!done[i]) cost_[i] = kUnreachable;
    }
  }
}

double pathCost(const TraversabilityGrid& grid, std::span<const int> cells) {
  double cost = 0.0;
  for (size_t k = 1; k < cells.size(); ++k) {
    const Vector2i a = grid.cellOfIndex(cells[k - 1]), b = grid.cellOfIndex(cells[k]);
    const Vector2i d = b - a;
    int dir = -1;
    for (int m = 0; m < 8; ++m) {
      if (kDx[m] == d.x() && kDy[m] == d.y()) dir = m;
    }
    if (dir < 0) return kUnreachable;
    const double w = moveCost(grid, cells[k - 1], cells[k], dir);
    if (w == kUnreachable) return kUnreachable;
    cost = cost + w;  // Dijkstra's e.key + w, in path order
  }
  return cost;
}

std::vector<int> DistanceField::cellsTo(int i) const {
  std::vector<int> cells;
  if (!reached(i)) return cells;
  for (int c = i; c != -1; c = parent_[static_cast<size_t>(c)]) cells.push_back(c);
  std::reverse(cells.begin(), cells.end());
  return cells;
}

double DistanceField::lengthTo(int i) const {
  const std::vector<int> cells = cellsTo(i);
  return pathLength(*grid_, cells);
}

std::vector<int> findPath(const TraversabilityGrid& grid, int from, int to) {
  const int n = grid.numCells();
  if (from < 0 || to < 0 || from >= n || to >= n) return {};
  if (grid.blocked(to)) return {};
  const Vector2i goal = grid.cellOfIndex(to);
  const double cell = grid.options().cell_m;
  auto heuristic = [&](int i) {  // octile distance
    const Vector2i d = (grid.cellOfIndex(i) - goal).cwiseAbs();
    const int lo = std::min(d.x(), d.y()), hi = std::max(d.x(), d.y());
    return cell * ((hi - lo) + kSqrt2 * lo);
  };
  std::vector<double> g(static_cast<size_t>(n), kUnreachable);
  std::vector<int> parent(static_cast<size_t>(n), -1);
  std::vector<uint8_t> closed(static_cast<size_t>(n), 0);
  MinQueue q;
  g[static_cast<size_t>(from)] = 0.0;
  q.push({heuristic(from), from});
  while (!q.empty()) {
    const QueueEntry e = q.top();
    q.pop();
    const auto u = static_cast<size_t>(e.cell);
    if (closed[u]) continue;
    closed[u] = 1;
    if (e.cell == to) break;
    const auto is_closed = [&](int v) { return closed[static_cast<size_t>(v)] != 0; };
    forEachMove(grid, e.cell, is_closed, [&](int v, double w) {
      const auto vi = static_cast<size_t>(v);
      if (g[u] + w >= g[vi]) return;
      g[vi] = g[u] + w;
      parent[vi] = e.cell;
      q.push({g[vi] + heuristic(v), v});
    });
  }
  if (!closed[static_cast<size_t>(to)]) return {};
  std::vector<int> cells;
  for (int c = to; c != -1; c = parent[static_cast<size_t>(c)]) cells.push_back(c);
  std::reverse(cells.begin(), cells.end());
  return cells;
}

double pathLength(const TraversabilityGrid& grid, std::span<const int> cells) {
  double len = 0.0;
  for (size_t k = 1; k < cells.size(); ++k) {
    len += (grid.centerOf(grid.cellOfIndex(cells[k])) - grid.centerOf(grid.cellOfIndex(cells[k - 1]))).norm();
  }
  return len;
}

std::vector<Vector2d> simplifyPath(const TraversabilityGrid& grid, std::span<const int> cells) {
  std::vector<Vector2d> out;
  if (cells.empty()) return out;
  auto at = [&](size_t k) { return grid.centerOf(grid.cellOfIndex(cells[k])); };
  size_t anchor = 0;
  out.push_back(at(0));
  while (anchor + 1 < cells.size()) {
    // Farthest cell still visible from the anchor (a blocked start region is left cell by cell).
    size_t best = anchor + 1;
    if (!grid.blocked(cells[anchor])) {
      for (size_t k = cells.size() - 1; k > anchor + 1; --k) {
        if (grid.segmentClear(at(anchor), at(k))) {
          best = k;
          break;
        }
      }
    }
    out.push_back(at(best));
    anchor = best;
  }
  return out;
}

}  // namespace pose::planning
