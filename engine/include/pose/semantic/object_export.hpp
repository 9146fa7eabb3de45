#pragma once
/// Export of the object models: every object's dense cloud coloured by object (PLY and PCD,
/// written with PCL) and a JSON summary (id, class, centroid, box, voxel count, sectors).
#include <filesystem>
#include <string>
#include <vector>

#include "pose/semantic/object_map.hpp"

namespace pose::semantic {

/// Every model's orientedBox(), in objects() order: the slow part of the exports (CGAL, ~10 ms
/// a model), so a run computes them once for all of its outputs.
std::vector<OrientedBox> orientedBoxes(const ObjectMap& objects);
/// JSON summary; class_names[k] names class k (ids beyond the table print as numbers).
std::string objectsJson(const ObjectMap& objects, const std::vector<std::string>& class_names);
/// The same with the models' oriented boxes given (orientedBoxes(objects)).
std::string objectsJson(const ObjectMap& objects, const std::vector<std::string>& class_names,
                        const std::vector<OrientedBox>& boxes);
/// Writes <stem>.ply and <stem>.pcd (binary); nothing when there is no object yet.
/// Throws IoError.
void writeObjectClouds(const ObjectMap& objects, const std::filesystem::path& stem);

}  // namespace pose::semantic
