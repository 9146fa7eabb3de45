#include "pose/semantic/object_model.hpp"

#include <algorithm>
#include <cmath>

#include "pose/core/error.hpp"
#include "internal/geometry_kernels.hpp"

namespace pose::semantic {

ObjectModel::ObjectModel(uint32_t id, uint16_t class_id, double resolution_m, int num_sectors)
    : id_(id), class_id_(class_id), resolution_(resolution_m), sectors_(static_cast<size_t>(num_sectors)) {
  requireArgument(resolution_m > 0, "ObjectModel", "resolution_m", resolution_m, "must be > 0");
  requireArgument(num_sectors >= 1, "ObjectModel", "num_sectors", num_sectors, "must be >= 1");
}

int ObjectModel::sectorOf(const Vector3d& viewpoint_W) const {
  const Vector3d c = centroid();
  double a = std::atan2(viewpoint_W.y() - c.y(), viewpoint_W.x() - c.x());
  if (a < 0) a += 2 * kPi;
  const int n = static_cast<int>(sectors_.size());
  return std::min(n - 1, static_cast<int>(a / (2 * kPi / n)));
}

std::vector<map::VoxelKey> ObjectModel::integrate(const sensors::Detection& d, const cv::Mat& rgb,
                                                  const Isometry3d& T_W_C, double t_s) {
  std::vector<map::VoxelKey> added;
  const double inv = 1.0 / resolution_;
  for (const Vector3f& p : d.points_W) {
    const Vector3d s = p.cast<double>() * inv;
    const map::VoxelKey k(static_cast<int>(std::floor(s.x())), static_cast<int>(std::floor(s.y())),
                          static_cast<int>(std::floor(s.z())));
    if (!voxels_.insert(packVoxelKey(k)).second) continue;
    added.push_back(k);
    const Vector3d centre = (k.cast<double>().array() + 0.5).matrix() * resolution_;
    centre_sum_ += centre;
    box_.extend(centre - Vector3d::Constant(resolution_ / 2));
    box_.extend(centre + Vector3d::Constant(resolution_ / 2));
  }
  cloud_.insert(cloud_.end(), d.points_W.begin(), d.points_W.end());
  if (cloud_.size() > 2 * cloud_compacted_size_ + 20000) compactCloud();
  ++observations_;
  if (voxels_.empty()) return added;
  SectorStats& s = sectors_[static_cast<size_t>(sectorOf(T_W_C.translation()))];
  s.seen = true;
  ++s.observations;
  s.points += d.points_W.size();
  s.new_voxels += added.size();
  if (d.mask_pixels > s.key_frame.mask_pixels) {
    s.key_frame.mask_pixels = d.mask_pixels;
    s.key_frame.T_W_C = T_W_C;
    s.key_frame.t_s = t_s;
    s.key_frame.roi = d.mask_box & cv::Rect(0, 0, rgb.cols, rgb.rows);
    s.key_frame.crop = s.key_frame.roi.area() > 0 ? rgb(s.key_frame.roi).clone() : cv::Mat();
    s.key_frame.mask = cv::Mat();
    if (!s.key_frame.crop.empty() && !d.mask.empty() && s.key_frame.roi == d.mask_box) s.key_frame.mask = d.mask.clone();
  }
  return added;
}

void ObjectModel::absorb(const ObjectModel& other) {
  for (const uint64_t p : other.voxels_) {
    if (!voxels_.insert(p).second) continue;
    const Vector3d centre = (unpackVoxelKey(p).cast<double>().array() + 0.5).matrix() * resolution_;
    centre_sum_ += centre;
  }
  box_.extend(other.box_);
  cloud_.insert(cloud_.end(), other.cloud_.begin(), other.cloud_.end());
  compactCloud();
  observations_ += other.observations_;
  for (size_t i = 0; i < sectors_.size() && i < other.sectors_.size(); ++i) {
    SectorStats& a = sectors_[i];
    const SectorStats& b = other.sectors_[i];
    a.seen = a.seen || b.seen;
    a.observations += b.observations;
    a.points += b.points;
    a.new_voxels += b.new_voxels;
    if (b.key_frame.mask_pixels > a.key_frame.mask_pixels) a.key_frame = b.key_frame;
  }
}

std::vector<map::VoxelKey> ObjectModel::voxels() const {
  std::vector<uint64_t> packed(voxels_.begin(), voxels_.end());
  std::sort(packed.begin(), packed.end());
  std::vector<map::VoxelKey> out;
  out.reserve(packed.size());
  for (uint64_t p : packed) out.push_back(unpackVoxelKey(p));
  return out;
}

Vector3d ObjectModel::centroid() const {
  return voxels_.empty() ? Vector3d::Zero() : Vector3d(centre_sum_ / static_cast<double>(voxels_.size()));
}

OrientedBox ObjectModel::orientedBox() const {
  std::vector<Vector3d> centres;
  centres.reserve(voxels_.size());
  for (const map::VoxelKey& k : voxels()) centres.push_back((k.cast<double>().array() + 0.5).matrix() * resolution_);
  OrientedBox b = internal::optimalOrientedBox(centres);
  b.size += Vector3d::Constant(resolution_);
  return b;
}

void ObjectModel::compactCloud() {
  internal::voxelGridFilter(&cloud_, resolution_ / 4.0);
  cloud_compacted_size_ = cloud_.size();
}

}  // namespace pose::semantic
