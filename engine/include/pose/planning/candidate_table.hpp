#pragma once
/// The semantic candidate table (POSE Sec. IV-C, the session figure (c)): what a VLM
/// session is told about each candidate of one object.
#include <cstdint>
#include <vector>

#include "pose/planning/path_search.hpp"
#include "pose/planning/posture.hpp"
#include "pose/planning/semantic_viewpoints.hpp"

namespace pose::planning {

/// One row of the candidate table a VLM session reads (POSE Sec. IV-C, the session figure):
/// where the candidate is, how high each pitch's band reaches at the object, its visibility
/// scores, and whether its sector is still open.
struct CandidateRow {
  uint32_t object_id = 0;
  int id = 0;  ///< SemanticCandidate::id
  int sector = 0;
  double standoff_m = 0.0;
  /// Per pitch of Θ (PostureGridOptions order): the height (m) where the band's upper edge
  /// meets the vertical through the object centroid, R(ψ, θ, 0), clipped to the object's
  /// box (a nose-up pitch, θ < 0, reaches higher).
  std::vector<double> reach_height_m;
  double score_px2 = 0.0;         ///< S(v), the planar visibility score
  double tilted_score_px2 = 0.0;  ///< S(v) over the voxels inside the band of the adopted posture
  double pitch_rad = 0.0, roll_rad = 0.0;  ///< the adopted posture (level if none)
  /// Eq. (4)'s gains, in unknown voxels of the inflated box: G* of the adopted posture and
  /// G0 of the level one (both 0 when the candidate carries no posture grid).
  size_t posture_gain = 0, level_gain = 0;
  bool sector_open = true;
  Vector2d position_W = Vector2d::Zero();  ///< where the robot stands (the map crop's dot)
  /// Path cost from the robot (weighted metres, as the tour's travel); < 0: not known.
  double travel_m = -1.0;
  /// Not printed in the prompt: the unknown voxels the adopted posture reaches
  /// (PostureGains::reach_keys) that lie next to the object's mapped voxels (26-
  /// neighbourhood) — the unobserved surface a visit may reveal; what the geometric
  /// verdicts weigh. Empty when the candidate carries no posture grid or the grid kept no
  /// reach sets.
  std::vector<uint64_t> reach_keys;
};

/// Rows for one object's candidates, each with the posture it carries from the planning
/// cycle (SemanticCandidate::posture; none: level); the tilted score is S(v) over the voxels
/// inside that posture's LiDAR band (visibilityScore with a band). With `from_robot`, each
/// row's travel_m is its path cost from the robot.
std::vector<CandidateRow> candidateTable(const map::OccupancyMap& map, const semantic::ObjectModel& object,
                                         const std::vector<SemanticCandidate>& candidates, const SectorBook& book,
                                         const PostureGridOptions& grid, const SemanticViewpointOptions& view,
                                         double sensor_height_m, const DistanceField* from_robot = nullptr);


}  // namespace pose::planning
