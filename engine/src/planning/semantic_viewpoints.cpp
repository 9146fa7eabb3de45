#include "pose/planning/semantic_viewpoints.hpp"

#include "pose/planning/viewpoint_pruner.hpp"

#include <algorithm>
#include <cmath>

#include "pose/raycast/ray_queries.hpp"

namespace pose::planning {

std::vector<SemanticCandidate> sectorCandidates(uint32_t object_id, const Vector3d& c, const SemanticViewpointOptions& o) {
  std::vector<SemanticCandidate> out;
  for (int s = 0; s < o.num_sectors; ++s) {
    const double a = (s + 0.5) * 2.0 * kPi / o.num_sectors;
    const Vector2d dir(std::cos(a), std::sin(a));
    for (double d : o.standoffs_m) {
      SemanticCandidate v;
      v.object_id = object_id;
      v.id = static_cast<int>(out.size()) + 1;
      v.sector = s;
      v.standoff_m = d;
      v.position_W = c.head<2>() + d * dir;
      v.yaw_rad = std::atan2(-dir.y(), -dir.x());  // facing the centroid
      out.push_back(v);
    }
  }
  return out;
}

bool voxelUnoccluded(const map::OccupancyMap& map, const Vector3d& from, const map::VoxelKey& key) {
  const Vector3d d = map.centerOf(key) - from;
  const raycast::RayCastResult hit = raycast::castRay(map, from, d, d.norm() + 0.5 * map.resolution());
  return hit.outcome != raycast::RayCastResult::Outcome::kOccupied || (hit.key - key).cwiseAbs().maxCoeff() <= 1;
}

double visibilityScore(const map::OccupancyMap& map, const semantic::ObjectModel& object, const Vector3d& cam,
                       const SemanticViewpointOptions& o) {
  return visibilityScore(map, object.voxels(), cam, o);
}

double visibilityScore(const map::OccupancyMap& map, const std::vector<map::VoxelKey>& voxels, const Vector3d& cam,
                       const SemanticViewpointOptions& o, const Vector3d* band_axis, double half_fov) {
  if (voxels.empty()) return 0.0;
  const double sin_fov = std::sin(half_fov);
  const size_t stride = std::max<size_t>(1, (voxels.size() + o.max_voxels_scored - 1) / o.max_voxels_scored);
  const double px_per_rad = o.panorama_width_px / (2.0 * kPi);
  const double res = map.resolution();
  double area = 0.0;
  size_t used = 0;
  for (size_t k = 0; k < voxels.size(); k += stride) {
    ++used;
    const Vector3d p = map.centerOf(voxels[k]);
    const Vector3d d = p - cam;
    const double r = d.norm();
    if (r < res || r > o.ray_range_m) continue;
    if (band_axis != nullptr && std::abs(d.dot(*band_axis)) > sin_fov * r) continue;  // outside the band
    if (!voxelUnoccluded(map, cam, voxels[k])) continue;  // something else, or the object's near side, is in the way
    const double side = res / r * px_per_rad;
    area += side * side;
  }
  return used == 0 ? 0.0 : area * static_cast<double>(voxels.size()) / static_cast<double>(used);
}

namespace {

Vector3d cameraAt(const SemanticCandidate& v, const SemanticViewpointOptions& o) {
  return {v.position_W.x() + o.camera_forward_m * std::cos(v.yaw_rad),
          v.position_W.y() + o.camera_forward_m * std::sin(v.yaw_rad), o.camera_height_m};
}

/// Every sector × standoff candidate with its S(v), no other check.
std::vector<SemanticCandidate> scoredCandidates(const map::OccupancyMap& map, const semantic::ObjectModel& object,
                                                const SemanticViewpointOptions& o) {
  const std::vector<map::VoxelKey> voxels = object.voxels();
  std::vector<SemanticCandidate> out = sectorCandidates(object.id(), object.centroid(), o);
  const AlignedBox3d box = object.box();
  for (SemanticCandidate& v : out) {
    v.score_px2 = visibilityScore(map, voxels, cameraAt(v, o), o);
    v.object_box_W = box;
  }
  return out;
}

/// The per-cycle checks: inside, unblocked, reachable, footprint clear, S >= S_min.
std::vector<SemanticCandidate> checked(std::vector<SemanticCandidate> scored, const TraversabilityGrid& grid,
                                       const DistanceField& from_robot, const SemanticViewpointOptions& o) {
  std::vector<SemanticCandidate> out;
  for (SemanticCandidate& v : scored) {
    if (v.score_px2 < o.min_score_px2) continue;
    const Vector2i c = grid.cellOf(v.position_W);
    if (!grid.inside(c)) continue;
    v.cell = grid.index(c);
    if (grid.blocked(v.cell) || !from_robot.reached(v.cell)) continue;
    if (!grid.footprintClear(v.position_W, v.yaw_rad, o.footprint_length_m, o.footprint_width_m,
                             o.footprint_margin_m)) {
      continue;
    }
    v.path_length_m = from_robot.lengthTo(v.cell);
    out.push_back(v);
  }
  return out;
}

}  // namespace

std::vector<SemanticCandidate> objectCandidates(const map::OccupancyMap& map, const TraversabilityGrid& grid,
                                                const DistanceField& from_robot, const semantic::ObjectModel& object,
                                                const SemanticViewpointOptions& o) {
  if (object.voxelCount() < o.min_object_voxels) return {};
  return checked(scoredCandidates(map, object, o), grid, from_robot, o);
}

std::vector<SemanticCandidate> CandidateCache::candidates(const map::OccupancyMap& map, const TraversabilityGrid& grid,
                                                          const DistanceField& from_robot,
                                                          const semantic::ObjectModel& object,
                                                          const SemanticViewpointOptions& o, double t_s) {
  if (object.voxelCount() < o.min_object_voxels) return {};
  auto it = std::find_if(entries_.begin(), entries_.end(), [&](const auto& e) { return e.first == object.id(); });
  if (it == entries_.end()) {
    entries_.emplace_back(object.id(), Entry{});
    it = entries_.end() - 1;
  }
  Entry& e = it->second;
  const bool grown = static_cast<double>(object.voxelCount()) > (1.0 + regrow_fraction) * static_cast<double>(e.voxels);
  if (e.scored.empty() || grown || t_s - e.t_s >= max_age_s) {
    e.scored = scoredCandidates(map, object, o);
    e.voxels = object.voxelCount();
    e.t_s = t_s;
    ++scorings_;
  }
  return checked(e.scored, grid, from_robot, o);
}

std::vector<SemanticCandidate> bestPerSector(const std::vector<SemanticCandidate>& candidates, const SectorBook& book) {
  std::vector<SemanticCandidate> out;
  for (const SemanticCandidate& v : candidates) {
    if (book.retired(v.object_id, v.sector)) continue;
    auto it = std::find_if(out.begin(), out.end(),
                           [&](const auto& w) { return w.object_id == v.object_id && w.sector == v.sector; });
    if (it == out.end()) {
      out.push_back(v);
    } else if (v.score_px2 > it->score_px2) {
      *it = v;
    }
  }
  return out;
}

std::vector<SemanticCandidate> keptCandidates(const std::vector<SemanticCandidate>& candidates,
                                              const std::vector<int>& kept, const SectorBook& book) {
  std::vector<SemanticCandidate> out;
  for (const SemanticCandidate& v : candidates) {
    if (book.retired(v.object_id, v.sector)) continue;
    if (std::find(kept.begin(), kept.end(), v.id) != kept.end()) out.push_back(v);
  }
  return out;
}

}  // namespace pose::planning
