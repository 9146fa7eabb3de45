#pragma once
// The two places the semantic module needs heavy libraries, behind plain signatures so that
// PCL and CGAL headers stay in one translation unit each.
#include <vector>

#include "pose/core/types.hpp"
#include "pose/semantic/object_model.hpp"

namespace pose::semantic::internal {

/// PCL VoxelGrid: replaces the points by one centroid per `leaf_m` cell (order: PCL's).
void voxelGridFilter(std::vector<Vector3f>* points, double leaf_m);
/// CGAL::oriented_bounding_box of the points (a degenerate box for fewer than 4).
OrientedBox optimalOrientedBox(const std::vector<Vector3d>& points);

}  // namespace pose::semantic::internal
