#include "pose/planning/exploration.hpp"

#include <opencv2/imgproc.hpp>
#include <tsl/robin_set.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "pose/core/error.hpp"
#include "pose/raycast/ray_queries.hpp"

namespace pose::planning {

std::vector<FrontierCluster> findFrontiers(const TraversabilityGrid& grid, int min_cells) {
  const int w = grid.width(), h = grid.height();
  cv::Mat mask(h, w, CV_8U, cv::Scalar(0));
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      if (grid.state({x, y}) != CellState::kFree) continue;
      const Vector2i nb[4] = {{x + 1, y}, {x - 1, y}, {x, y + 1}, {x, y - 1}};
      for (const Vector2i& n : nb) {
        if (grid.inside(n) && grid.state(n) == CellState::kUnknown) {
          mask.at<uint8_t>(y, x) = 255;
          break;
        }
      }
    }
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<FrontierCluster> clusters(static_cast<size_t>(std::max(0, n - 1)));
  for (int y = 0; y < h; ++y) {
    const int* row = labels.ptr<int>(y);
    for (int x = 0; x < w; ++x) {
      if (row[x] > 0) clusters[static_cast<size_t>(row[x] - 1)].cells.push_back(grid.index({x, y}));
    }
  }
  std::vector<FrontierCluster> out;
  for (FrontierCluster& c : clusters) {
    if (static_cast<int>(c.cells.size()) < min_cells) continue;
    Vector2d sum = Vector2d::Zero();
    for (int i : c.cells) sum += grid.centerOf(grid.cellOfIndex(i));
    c.centroid_W = sum / static_cast<double>(c.cells.size());
    out.push_back(std::move(c));
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.cells.front() < b.cells.front(); });
  return out;
}

GainEvaluator::GainEvaluator(const GainOptions& o) : options_(o) {
  requireArgument(o.channels > 0 && o.columns > 0, "GainOptions", "channels*columns",
                  static_cast<double>(o.channels) * o.columns, "must be > 0");
  requireArgument(o.range_m > 0, "GainOptions", "range_m", o.range_m, "must be > 0");
  for (int c = 0; c < o.channels; ++c) {
    const double el = o.channels == 1 ? 0.0 : -o.half_fov_rad + 2.0 * o.half_fov_rad * c / (o.channels - 1);
    for (int a = 0; a < o.columns; ++a) {
      const double az = 2.0 * kPi * a / o.columns;
      directions_.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    }
  }
}

const std::vector<uint64_t>& GainEvaluator::unknownAt(const map::OccupancyMap& map, const TraversabilityGrid& grid,
                                                      int cell) {
  const Vector2i c = grid.cellOfIndex(cell);
  const int q = std::max(1, options_.lattice_cells);
  const int key = (c.y() / q) * ((grid.width() + q - 1) / q) + c.x() / q;
  auto it = cache_.find(key);
  if (it != cache_.end() && (!it->second.changed || now_s_ - it->second.computed_s < options_.refresh_s - 1e-9)) {
    return it->second.keys;
  }
  const int at = it != cache_.end() ? it->second.cell : cell;
  const Vector2d p = grid.centerOf(grid.cellOfIndex(at));
  raycast::UnknownCountOptions uo{.max_range_m = options_.range_m, .region_W = std::nullopt, .parallel = false};
  if (!options_.region_W.isEmpty()) uo.region_W = options_.region_W;
  ++evaluations_;
  auto keys = raycast::collectUnknownReached(map, Vector3d(p.x(), p.y(), options_.sensor_height_m), directions_, uo);
  return cache_.insert_or_assign(key, Entry{std::move(keys), now_s_, false, at}).first.value().keys;
}

void GainEvaluator::invalidateAround(const TraversabilityGrid& grid, const Vector2d& a, const Vector2d& b,
                                     double t_s) {
  now_s_ = t_s;
  const double r = options_.range_m + 1.0;
  const Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  for (auto it = cache_.begin(); it != cache_.end(); ++it) {
    const Vector2d p = grid.centerOf(grid.cellOfIndex(it->second.cell));
    const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    if ((p - (a + t * ab)).norm() < r) it.value().changed = true;
  }
}

namespace {

/// Up to `count` cells of the cluster, spread along it, each moved to the clearest reachable
/// cell within one metre.
std::vector<int> sampleCluster(const TraversabilityGrid& grid, const DistanceField& field, const FrontierCluster& c,
                               int count, double min_clearance) {
  std::vector<int> out;
  const int radius = std::max(1, static_cast<int>(std::lround(1.0 / grid.options().cell_m)));
  const size_t n = c.cells.size();
  const size_t picks = std::min(n, static_cast<size_t>(count));
  for (size_t k = 0; k < picks; ++k) {
    const Vector2i base = grid.cellOfIndex(c.cells[(2 * k + 1) * n / (2 * picks)]);
    int best = -1;
    double best_score = -1.0;
    for (int dy = -radius; dy <= radius; ++dy) {
      for (int dx = -radius; dx <= radius; ++dx) {
        if (dx * dx + dy * dy > radius * radius) continue;
        const Vector2i q(base.x() + dx, base.y() + dy);
        if (!grid.inside(q)) continue;
        const int i = grid.index(q);
        if (grid.state(i) != CellState::kFree || !field.reached(i)) continue;
        const double cl = grid.clearance(i);
        if (cl < min_clearance) continue;
        // Prefer close to the frontier, then clear of obstacles.
        const double score = std::min(cl, 1.5) - 0.5 * std::sqrt(static_cast<double>(dx * dx + dy * dy)) *
                                                     grid.options().cell_m;
        if (score > best_score) {
          best_score = score;
          best = i;
        }
      }
    }
    if (best >= 0 && std::find(out.begin(), out.end(), best) == out.end()) out.push_back(best);
  }
  return out;
}

}  // namespace

std::vector<ExplorationViewpoint> selectExplorationViewpoints(const map::OccupancyMap& map,
                                                              const TraversabilityGrid& grid,
                                                              const DistanceField& from_robot,
                                                              const std::vector<FrontierCluster>& clusters,
                                                              GainEvaluator& gains, const ExplorationOptions& o) {
  // The nearest clusters by path cost.
  std::vector<std::pair<double, int>> by_cost;
  for (size_t k = 0; k < clusters.size(); ++k) {
    double best = kUnreachable;
    for (int i : clusters[k].cells) best = std::min(best, from_robot.cost(i));
    if (best < kUnreachable) by_cost.emplace_back(best, static_cast<int>(k));
  }
  std::sort(by_cost.begin(), by_cost.end());
  if (static_cast<int>(by_cost.size()) > o.max_clusters) by_cost.resize(static_cast<size_t>(o.max_clusters));

  std::vector<ExplorationViewpoint> candidates;
  for (const auto& [cost, k] : by_cost) {
    for (int cell : sampleCluster(grid, from_robot, clusters[static_cast<size_t>(k)], o.samples_per_cluster,
                                  o.min_clearance_m)) {
      ExplorationViewpoint v;
      v.cell = cell;
      v.cluster = k;
      v.position_W = grid.centerOf(grid.cellOfIndex(cell));
      v.gain = gains.gainAt(map, grid, cell);
      if (v.gain < o.min_gain) continue;
      // Eq. (9): discounted gains of spatially separated path nodes over the travel time.
      const std::vector<int> path = from_robot.cellsTo(cell);
      v.path_length_m = pathLength(grid, path);
      std::vector<int> nodes;
      double along = 0.0, next = o.node_spacing_m;
      for (size_t j = 1; j + 1 < path.size(); ++j) {
        along += (grid.centerOf(grid.cellOfIndex(path[j])) - grid.centerOf(grid.cellOfIndex(path[j - 1]))).norm();
        if (along >= next) {
          nodes.push_back(path[j]);
          next += o.node_spacing_m;
        }
      }
      nodes.push_back(cell);
      const auto K = static_cast<int>(nodes.size());
      double sum = 0.0;
      for (int j = 1; j <= K; ++j) {
        const int node = nodes[static_cast<size_t>(j - 1)];
        const double g = node == cell ? v.gain : gains.gainAt(map, grid, node);
        sum += std::pow(o.gamma, K - j) * g;
      }
      v.reward = sum / (std::max(v.path_length_m, 1.0) / o.speed_mps);
      candidates.push_back(v);
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const auto& a, const auto& b) { return a.reward > b.reward; });

  std::vector<ExplorationViewpoint> kept;
  tsl::robin_set<uint64_t, map::PackedBlockHash> covered;  // identity std::hash would collide on z
  for (ExplorationViewpoint& v : candidates) {
    if (static_cast<int>(kept.size()) >= o.max_viewpoints) break;
    const std::vector<uint64_t>& keys = gains.unknownAt(map, grid, v.cell);
    size_t fresh = 0;
    for (uint64_t key : keys) fresh += covered.count(key) == 0;
    if (static_cast<double>(fresh) < o.min_new_fraction * static_cast<double>(keys.size()) ||
        static_cast<double>(fresh) < o.min_gain) {
      continue;
    }
    v.new_gain = static_cast<double>(fresh);
    covered.insert(keys.begin(), keys.end());
    kept.push_back(v);
  }
  return kept;
}

}  // namespace pose::planning
