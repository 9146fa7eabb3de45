#include "pose/planning/candidate_table.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "pose/core/rotation.hpp"

namespace pose::planning {

std::vector<CandidateRow> candidateTable(const map::OccupancyMap& map, const semantic::ObjectModel& object,
                                         const std::vector<SemanticCandidate>& candidates, const SectorBook& book,
                                         const PostureGridOptions& grid, const SemanticViewpointOptions& view,
                                         double sensor_height_m, const DistanceField* from_robot) {
  const std::vector<map::VoxelKey> voxels = object.voxels();
  // Where the object's unobserved surface can be: the voxels next to its mapped ones (26-
  // neighbourhood). A reached unknown voxel there is surface a visit may reveal; one
  // farther out is air around the object, exploration's business, not inspection's.
  std::unordered_set<uint64_t, map::PackedBlockHash> band;
  bool any_reach = false;
  for (const SemanticCandidate& v : candidates) any_reach = any_reach || (v.posture && !v.posture->reach_keys.empty());
  if (any_reach) {
    band.reserve(voxels.size() * 9);
    for (const map::VoxelKey& k : voxels)
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) band.insert(map::packVoxelKey(k + map::VoxelKey(dx, dy, dz)));
  }
  const Vector3d c = object.centroid();
  const AlignedBox3d box = object.box();
  std::vector<CandidateRow> rows;
  for (const SemanticCandidate& v : candidates) {
    CandidateRow row;
    row.object_id = v.object_id;
    row.id = v.id;
    row.sector = v.sector;
    row.standoff_m = v.standoff_m;
    row.score_px2 = v.score_px2;
    row.sector_open = !book.retired(v.object_id, v.sector);
    row.position_W = v.position_W;
    if (from_robot != nullptr && v.cell >= 0 && from_robot->reached(v.cell)) row.travel_m = from_robot->cost(v.cell);
    // The band's upper edge in the vertical plane towards the object: elevation half_fov − θ
    // (the body faces the object; θ < 0 raises the front).
    const double r = (c.head<2>() - v.position_W).norm();
    for (double pitch : grid.pitches_rad) {
      const double el = std::min(grid.half_fov_rad - pitch, 89.0 * kDegToRad);
      row.reach_height_m.push_back(std::clamp(sensor_height_m + r * std::tan(el), box.min().z(), box.max().z()));
    }
    if (v.posture) {
      const PostureGains& g = *v.posture;
      row.level_gain = g.level_gain;
      row.posture_gain = g.best >= 0 && static_cast<size_t>(g.best) < g.gains.size() && g.adopt
                             ? g.gains[static_cast<size_t>(g.best)]
                             : g.level_gain;
      for (uint64_t k : g.reach_keys) {
        if (band.count(k) != 0) row.reach_keys.push_back(k);  // stays ascending
      }
      if (g.adopt) {
        row.pitch_rad = g.pitch_rad;
        row.roll_rad = g.roll_rad;
      }
    }
    const Vector3d cam(v.position_W.x() + view.camera_forward_m * std::cos(v.yaw_rad),
                       v.position_W.y() + view.camera_forward_m * std::sin(v.yaw_rad), view.camera_height_m);
    const Vector3d n = rotationYawPitchRoll(v.yaw_rad, row.pitch_rad, row.roll_rad) * Vector3d::UnitZ();
    row.tilted_score_px2 = visibilityScore(map, voxels, cam, view, &n, grid.half_fov_rad);
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace pose::planning
