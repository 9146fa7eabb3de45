#include "pose/semantic/object_map.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>

namespace pose::semantic {

ObjectMap::ObjectMap(const ObjectMapOptions& options) : options_(options) {}

const ObjectModel* ObjectMap::find(uint32_t id) const {
  for (const auto& o : objects_)
    if (o->id() == id) return o.get();
  return nullptr;
}

double ObjectMap::voxelOverlap(const sensors::Detection& d, const ObjectModel& o) const {
  const double inv = 1.0 / options_.resolution_m;
  std::vector<uint64_t> keys;
  keys.reserve(d.points_W.size());
  for (const Vector3f& p : d.points_W) {
    const Vector3d s = p.cast<double>() * inv;
    keys.push_back(packVoxelKey(map::VoxelKey(static_cast<int>(std::floor(s.x())), static_cast<int>(std::floor(s.y())),
                                              static_cast<int>(std::floor(s.z())))));
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  if (keys.empty()) return 0.0;
  size_t touching = 0;
  for (const uint64_t packed : keys) {
    const map::VoxelKey k = unpackVoxelKey(packed);
    bool hit = o.hasVoxel(k);
    for (int axis = 0; axis < 3 && !hit; ++axis) {
      for (int sgn : {-1, 1}) {
        map::VoxelKey n = k;
        n[axis] += sgn;
        hit = hit || o.hasVoxel(n);
      }
    }
    touching += hit;
  }
  return static_cast<double>(touching) / static_cast<double>(keys.size());
}

std::vector<uint32_t> ObjectMap::integrate(const std::vector<sensors::Detection>& detections, const cv::Mat& rgb,
                                           const Isometry3d& T_W_C, double t_s,
                                           std::vector<AddedVoxels>* added_voxels) {
  // Larger detections choose first.
  std::vector<size_t> order(detections.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return detections[a].points_W.size() > detections[b].points_W.size();
  });
  std::vector<uint32_t> result(detections.size(), 0);
  std::set<uint32_t> claimed;  // objects that already took a detection of this frame
  for (const size_t i : order) {
    const sensors::Detection& d = detections[i];
    ++stats_.detections;
    AlignedBox3d box;
    for (const Vector3f& p : d.points_W) box.extend(p.cast<double>());
    const Vector3d centre = box.center();

    std::vector<std::pair<double, size_t>> by_voxels;  // (overlap, index)
    AlignedBox3d near_box = box;  // only models within a voxel can share surface
    near_box.min().array() -= 2 * options_.resolution_m;
    near_box.max().array() += 2 * options_.resolution_m;
    for (size_t k = 0; k < objects_.size(); ++k) {
      const ObjectModel& o = *objects_[k];
      if (o.classId() != d.class_id || claimed.count(o.id()) || !o.box().intersects(near_box)) continue;
      const double overlap = voxelOverlap(d, o);
      if (overlap >= options_.min_voxel_overlap) by_voxels.emplace_back(overlap, k);
    }
    size_t target = objects_.size();
    if (!by_voxels.empty()) {
      std::sort(by_voxels.begin(), by_voxels.end(), [&](const auto& a, const auto& b) {
        return a.first != b.first ? a.first > b.first : objects_[a.second]->id() < objects_[b.second]->id();
      });
      // The best-overlapping model takes the detection. Other models it overlaps strongly
      // (>= merge_overlap: the detection spans them) are the same object found twice and
      // are absorbed, the oldest id staying; touching neighbours overlap only at the seam.
      std::vector<size_t> same = {by_voxels.front().second};
      for (size_t c = 1; c < by_voxels.size(); ++c)
        if (by_voxels[c].first >= options_.merge_overlap) same.push_back(by_voxels[c].second);
      size_t keep = same.front();
      for (size_t k : same)
        if (objects_[k]->id() < objects_[keep]->id()) keep = k;
      std::vector<size_t> absorbed;
      for (size_t k : same) {
        if (k == keep) continue;
        objects_[keep]->absorb(*objects_[k]);
        absorbed.push_back(k);
        ++stats_.merges;
      }
      const uint32_t keep_id = objects_[keep]->id();
      std::sort(absorbed.rbegin(), absorbed.rend());
      for (size_t k : absorbed) objects_.erase(objects_.begin() + static_cast<std::ptrdiff_t>(k));
      for (size_t k = 0; k < objects_.size(); ++k)
        if (objects_[k]->id() == keep_id) target = k;
      ++stats_.matched_by_voxels;
    } else {
      // No shared surface: the detection shows only the side facing the camera, and the
      // object extends behind it. Assume it is about as deep as it is wide: push the
      // detection's centre away from the camera by half its horizontal extent, and match
      // an object whose box, inflated by δ_b (plus a voxel of quantisation), holds that
      // point. Neighbours side by side do not qualify: the centre moves in depth only.
      Vector3d away = centre - T_W_C.translation();
      away.z() = 0.0;
      const double extent = std::max(box.sizes().x(), box.sizes().y());
      const Vector3d probe = away.norm() > 1e-9 ? Vector3d(centre + away.normalized() * (extent / 2)) : centre;
      double nearest = std::numeric_limits<double>::infinity();
      for (size_t k = 0; k < objects_.size(); ++k) {
        const ObjectModel& o = *objects_[k];
        if (o.classId() != d.class_id || claimed.count(o.id())) continue;
        AlignedBox3d inflated = o.box();
        inflated.min().array() -= options_.box_inflation_m + options_.resolution_m;
        inflated.max().array() += options_.box_inflation_m + options_.resolution_m;
        if (!inflated.contains(probe)) continue;
        const double dist = (o.centroid() - probe).norm();
        if (dist < nearest) {
          nearest = dist;
          target = k;
        }
      }
      if (target < objects_.size()) ++stats_.matched_by_box;
    }
    if (target == objects_.size()) {
      objects_.push_back(std::make_unique<ObjectModel>(next_id_++, d.class_id, options_.resolution_m,
                                                       options_.num_sectors));
      ++stats_.new_objects;
    }
    ObjectModel& o = *objects_[target];
    claimed.insert(o.id());
    const std::vector<map::VoxelKey> added = o.integrate(d, rgb, T_W_C, t_s);
    if (added_voxels) added_voxels->push_back({o.id(), o.classId(), added});
    result[i] = o.id();
  }
  return result;
}

}  // namespace pose::semantic
