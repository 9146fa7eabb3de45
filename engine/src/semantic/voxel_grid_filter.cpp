// PCL is used here only (voxel-grid filtering of the objects' dense clouds).
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>

#include "internal/geometry_kernels.hpp"

namespace pose::semantic::internal {

void voxelGridFilter(std::vector<Vector3f>* points, double leaf_m) {
  if (points->empty()) return;
  pcl::PointCloud<pcl::PointXYZ>::Ptr in(new pcl::PointCloud<pcl::PointXYZ>);
  in->reserve(points->size());
  for (const Vector3f& p : *points) in->push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  pcl::PointCloud<pcl::PointXYZ> out;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(in);
  const auto leaf = static_cast<float>(leaf_m);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.filter(out);
  points->clear();
  points->reserve(out.size());
  for (const pcl::PointXYZ& p : out) points->emplace_back(p.x, p.y, p.z);
}

}  // namespace pose::semantic::internal
