#pragma once
/// The data of a mission report's 3D view (bench/scripts/view3d/view3d.js draws it):
/// `view3d_data.js`, a script that sets `window.POSE_VIEW3D` so that the report opens from
/// file:// without a server (browsers refuse fetch() there but load <script src>).
///
/// Format (version 1): a JSON object with the run's summary (scene, method, seed, size_m,
/// resolution_m, t_end_s, t_eff_s, l_eff_m, n_post, c_o, c_s), `objects` (id, class,
/// target, voxels, oriented box: center, axes (3 column vectors), size), `postures` (t, x,
/// y, yaw, pitch, roll), `viewpoints` (sim::viewpointMarks: t, object, candidate, sector,
/// x, y, status) and `buffers`, the large arrays as binary: each {type ("int32", "uint16",
/// "float64"), components, count, encoding "deflate-base64", data} — little-endian values,
/// zlib-compressed (RFC 1950, what DecompressionStream("deflate") reads), then base64:
///   voxels       int32 × 3  occupied voxel keys (floor(p / resolution_m)), sorted z, y, x
///   voxel_object uint16     per voxel: 1 + index into `objects`, 0 for none
///   track        float64 × 6  MissionResult::track: t, x, y, yaw, pitch, roll
///   timeseries   float64 × 5  t, c_o, c_s, dist_m, n_post
#include <string>
#include <vector>

#include "pose/semantic/object_model.hpp"
#include "pose/sim/mission.hpp"

namespace pose::sim {

/// The script text (see above). `r.map` must be set; objects are optional. `boxes` are
/// semantic::orientedBoxes(*r.objects) (empty without objects).
std::string view3dDataJs(const MissionResult& r, const SimWorld& world, const std::vector<semantic::OrientedBox>& boxes);

}  // namespace pose::sim
