#include "pose/planning/traversability.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "pose/core/error.hpp"

namespace pose::planning {
namespace {

/// Key range [lo, hi] of voxels whose centres lie in [a, b) along one axis.
void keyRange(double a, double b, double res, int* lo, int* hi) {
  *lo = static_cast<int>(std::ceil(a / res - 0.5));
  *hi = static_cast<int>(std::ceil(b / res - 0.5)) - 1;
}

}  // namespace

TraversabilityGrid::TraversabilityGrid(const TraversabilityOptions& o) : options_(o) {
  requireArgument(!o.bounds_W.isEmpty() && o.bounds_W.volume() > 0, "TraversabilityOptions", "bounds_W area",
                  o.bounds_W.isEmpty() ? 0.0 : o.bounds_W.volume(), "must be > 0");
  requireArgument(o.cell_m > 0 && std::isfinite(o.cell_m), "TraversabilityOptions", "cell_m", o.cell_m, "must be > 0");
  requireArgument(o.band_max_z_m > o.band_min_z_m, "TraversabilityOptions", "band_max_z_m", o.band_max_z_m,
                  "must exceed band_min_z_m");
  requireArgument(o.inflation_m >= 0 && o.comfort_m >= o.inflation_m, "TraversabilityOptions", "comfort_m",
                  o.comfort_m, "must be >= inflation_m >= 0");
  requireArgument(o.unknown_cost >= 1.0, "TraversabilityOptions", "unknown_cost", o.unknown_cost, "must be >= 1");
  const Vector2d size = o.bounds_W.sizes();
  width_ = std::max(1, static_cast<int>(std::ceil(size.x() / o.cell_m - 1e-9)));
  height_ = std::max(1, static_cast<int>(std::ceil(size.y() / o.cell_m - 1e-9)));
  state_.assign(static_cast<size_t>(width_) * height_, static_cast<uint8_t>(CellState::kUnknown));
  clearance_.assign(state_.size(), 0.0f);
  step_cost_.assign(state_.size(), 0.0);
  blocked_.assign(state_.size(), 0);
  refreshCosts();
  cost_decrease_version_ = 0;
}

Vector2i TraversabilityGrid::cellOf(const Vector2d& p) const {
  const Vector2d q = (p - options_.bounds_W.min()) / options_.cell_m;
  return {static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y()))};
}

Vector2d TraversabilityGrid::centerOf(const Vector2i& c) const {
  return options_.bounds_W.min() + (c.cast<double>().array() + 0.5).matrix() * options_.cell_m;
}

void TraversabilityGrid::recomputeCell(const map::OccupancyMap& map, map::OccupancyMap::ConstAccessor& acc, int cx,
                                       int cy) {
  const double res = map.resolution();
  const Vector2d lo = options_.bounds_W.min() + Vector2d(cx, cy) * options_.cell_m;
  int kx0, kx1, ky0, ky1, kz0, kz1;
  keyRange(lo.x(), lo.x() + options_.cell_m, res, &kx0, &kx1);
  keyRange(lo.y(), lo.y() + options_.cell_m, res, &ky0, &ky1);
  kz0 = static_cast<int>(std::ceil(options_.band_min_z_m / res - 0.5));
  kz1 = static_cast<int>(std::floor(options_.band_max_z_m / res - 0.5));
  bool any_free = false, any_occ = false;
  for (int kz = kz0; kz <= kz1 && !any_occ; ++kz) {
    for (int ky = ky0; ky <= ky1 && !any_occ; ++ky) {
      for (int kx = kx0; kx <= kx1; ++kx) {
        const map::VoxelState s = acc.state(map::VoxelKey(kx, ky, kz));
        if (s == map::VoxelState::kOccupied) {
          any_occ = true;
          break;
        }
        any_free |= s == map::VoxelState::kFree;
      }
    }
  }
  const auto s = static_cast<uint8_t>(any_occ ? CellState::kObstacle : any_free ? CellState::kFree : CellState::kUnknown);
  uint8_t& cur = state_[static_cast<size_t>(index({cx, cy}))];
  if (cur != s) {
    // Only a change into or out of Obstacle moves the clearance field.
    if (cur == static_cast<uint8_t>(CellState::kObstacle) || s == static_cast<uint8_t>(CellState::kObstacle)) {
      clearance_dirty_ = true;
    }
    cur = s;
    ++last_changed_;
    changed_cells_.push_back(index({cx, cy}));
  }
}

void TraversabilityGrid::update(const map::OccupancyMap& map, std::span<const uint64_t> touched_blocks) {
  last_changed_ = 0;
  const double res = map.resolution();
  const int kz0 = static_cast<int>(std::ceil(options_.band_min_z_m / res - 0.5));
  const int kz1 = static_cast<int>(std::floor(options_.band_max_z_m / res - 0.5));
  std::vector<int> cells;
  for (uint64_t packed : touched_blocks) {
    const map::BlockIndex b = map::unpackBlock(packed);
    const int z_lo = b.z() * map::kBlockSize, z_hi = z_lo + map::kBlockSize - 1;
    if (z_hi < kz0 || z_lo > kz1) continue;
    // World extent of the block's voxel centres, then the cells holding them.
    const Vector2d p0((b.x() * map::kBlockSize + 0.5) * res, (b.y() * map::kBlockSize + 0.5) * res);
    const Vector2d p1 = p0 + Vector2d::Constant((map::kBlockSize - 1) * res);
    const Vector2i c0 = cellOf(p0).cwiseMax(Vector2i(0, 0));
    const Vector2i c1 = cellOf(p1).cwiseMin(Vector2i(width_ - 1, height_ - 1));
    for (int cy = c0.y(); cy <= c1.y(); ++cy) {
      for (int cx = c0.x(); cx <= c1.x(); ++cx) cells.push_back(index({cx, cy}));
    }
  }
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  map::OccupancyMap::ConstAccessor acc(map);
  for (int i : cells) {
    const Vector2i c = cellOfIndex(i);
    recomputeCell(map, acc, c.x(), c.y());
  }
  if (last_changed_ > 0) ++version_;
  refreshCosts();
}

void TraversabilityGrid::rebuild(const map::OccupancyMap& map) {
  last_changed_ = 0;
  map::OccupancyMap::ConstAccessor acc(map);
  for (int cy = 0; cy < height_; ++cy) {
    for (int cx = 0; cx < width_; ++cx) recomputeCell(map, acc, cx, cy);
  }
  if (last_changed_ > 0) ++version_;
  refreshCosts();
}

void TraversabilityGrid::refreshClearance() {
  if (!clearance_dirty_) return;
  // distanceTransform measures to the nearest zero pixel: obstacles are the zeros, and so is
  // a one-cell frame around the grid (the walls beyond the bounds are obstacles too).
  cv::Mat free_mask(height_ + 2, width_ + 2, CV_8U, cv::Scalar(0));
  for (int y = 0; y < height_; ++y) {
    uint8_t* row = free_mask.ptr<uint8_t>(y + 1) + 1;
    for (int x = 0; x < width_; ++x) {
      row[x] = state_[static_cast<size_t>(y * width_ + x)] == static_cast<uint8_t>(CellState::kObstacle) ? 0 : 255;
    }
  }
  cv::Mat dist;
  cv::distanceTransform(free_mask, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  const auto scale = static_cast<float>(options_.cell_m);
  for (int y = 0; y < height_; ++y) {
    const float* row = dist.ptr<float>(y + 1) + 1;
    for (int x = 0; x < width_; ++x) clearance_[static_cast<size_t>(y * width_ + x)] = row[x] * scale;
  }
  clearance_dirty_ = false;
}

double TraversabilityGrid::clearance(int i) const { return clearance_[static_cast<size_t>(i)]; }

void TraversabilityGrid::refreshCosts() {
  bool cheaper = false;
  if (clearance_dirty_) {
    refreshClearance();
    for (int i = 0; i < numCells(); ++i) cheaper |= refreshCellCost(i);
  } else {
    for (int i : changed_cells_) cheaper |= refreshCellCost(i);
  }
  changed_cells_.clear();
  if (cheaper) ++cost_decrease_version_;
}

bool TraversabilityGrid::refreshCellCost(int i) {
  const auto u = static_cast<size_t>(i);
  // Clearance runs between cell centres; an obstacle's surface may lie half a cell nearer.
  const bool blocked = clearance_[u] < options_.inflation_m + 0.5 * options_.cell_m - 1e-9 ||
                       state_[u] == static_cast<uint8_t>(CellState::kObstacle);
  double f = std::numeric_limits<double>::infinity();
  if (!blocked) {
    f = state(i) == CellState::kUnknown ? options_.unknown_cost : 1.0;
    const double c = clearance_[u];
    if (c < options_.comfort_m && options_.comfort_m > options_.inflation_m) {
      const double x = std::clamp((options_.comfort_m - c) / (options_.comfort_m - options_.inflation_m), 0.0, 1.0);
      f += options_.proximity_cost * x;
    }
  }
  const bool cheaper = f < step_cost_[u];
  blocked_[u] = blocked ? 1 : 0;
  step_cost_[u] = f;
  return cheaper;
}

bool TraversabilityGrid::segmentClear(const Vector2d& a, const Vector2d& b) const {
  const double len = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::ceil(len / (0.5 * options_.cell_m))));
  for (int k = 0; k <= n; ++k) {
    const Vector2i c = cellOf(a + (b - a) * (static_cast<double>(k) / n));
    if (!inside(c) || blocked(c)) return false;
  }
  return true;
}

bool TraversabilityGrid::footprintClear(const Vector2d& p, double yaw, double length_m, double width_m,
                                        double margin_m) const {
  const double hl = 0.5 * length_m + margin_m, hw = 0.5 * width_m + margin_m;
  const Vector2d ex(std::cos(yaw), std::sin(yaw)), ey(-std::sin(yaw), std::cos(yaw));
  const double step = 0.5 * options_.cell_m;
  for (double u = -hl; u <= hl + 1e-9; u += step) {
    for (double v = -hw; v <= hw + 1e-9; v += step) {
      const Vector2i c = cellOf(p + u * ex + v * ey);
      if (!inside(c) || state(c) == CellState::kObstacle) return false;
    }
  }
  return true;
}

size_t TraversabilityGrid::count(CellState s) const {
  return static_cast<size_t>(std::count(state_.begin(), state_.end(), static_cast<uint8_t>(s)));
}

}  // namespace pose::planning
