#include "pose/sim/mission_output.hpp"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "pose/core/error.hpp"
#include "pose/map/map_export.hpp"
#include "pose/semantic/object_export.hpp"
#include "pose/sim/view3d_data.hpp"

namespace pose::sim {
namespace {

void writeText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw IoError("cannot write '" + path.string() + "'");
}

using Json = nlohmann::ordered_json;

Json vlmJson(const robot::VlmReport& v) {
  return {{"provider", v.provider},
          {"provider_is_model", v.provider_is_model},
          {"note", v.provider_is_model ? "verdicts from a model" : "verdicts from " + v.provider},
          {"sessions", v.sessions},
          {"consults", v.consults},
          {"skipped_consults", v.skipped_consults},
          {"heartbeats", v.heartbeats},
          {"arrivals", v.arrivals},
          {"failed_calls", v.failures},
          {"tokens_estimated", v.tokens_estimated},
          {"tokens_k_total", v.tokens_k_at.empty() ? 0.0 : v.tokens_k_at.back().second}};
}

/// Where the wall time went: the one block that differs between runs of the same inputs.
Json computeJson(const MissionResult& r, const GroundTruthStats& g) {
  const double sim_s = r.metrics.t_end_s;
  Json c = {{"wall_s", r.compute.wall_s},
            {"sim_s", sim_s},
            {"speedup", r.compute.wall_s > 0 ? sim_s / r.compute.wall_s : 0.0},
            {"lidar_s", r.compute.lidar_s},
            {"insert_s", r.compute.insert_s},
            {"coverage_s", r.compute.coverage_s},
            {"ground_truth_s", {{"flood_fill", g.solids_s}, {"surface", g.surface_s},
                                {"observable", g.observable_s}, {"scene_volume", g.volume_s}}},
            {"camera_s", r.compute.camera_s},
            {"semantic_s", r.compute.semantic_s},
            {"frames", r.metrics.frames},
            {"scans", r.compute.scans},
            {"points", r.compute.points}};
  if (!r.compute.planner_cycle_ms.empty()) {
    const CycleTimeStats p = cycleTimeStats(r.compute.planner_cycle_ms);
    c["planner"] = {{"cycles", p.cycles}, {"mean_ms", p.mean_ms}, {"p95_ms", p.p95_ms}, {"max_ms", p.max_ms}};
  }
  return c;
}

Json timeseriesJson(const std::vector<TimeSample>& all, size_t from, size_t to) {
  Json series = Json::array();
  for (size_t i = from; i < to; ++i) {
    const TimeSample& s = all[i];
    series.push_back({{"t", s.t_s}, {"c_o", s.c_o}, {"c_s", s.c_s}, {"dist_m", s.dist_m}, {"n_post", s.n_post}});
  }
  return series;
}

Json completionJson(const Completion& c, const GroundTruth& truth, Json after_cutoff) {
  Json per_target = Json::array();
  for (size_t i = 0; i < truth.targets.size() && i < c.target_coverage.size(); ++i) {
    per_target.push_back({{"name", truth.targets[i].name}, {"coverage", c.target_coverage[i]}});
  }
  return {{"reached", c.reached},
          {"end_reason", c.end_reason},
          {"t_s", c.t_s},
          {"l_m", c.l_m},
          {"n_post", c.n_post},
          {"c_o", c.c_o},
          {"c_s", c.c_s},
          {"c_o_observable", c.c_o_observable},
          {"targets", per_target},
          {"timeseries_after_cutoff", std::move(after_cutoff)}};
}

}  // namespace

CycleTimeStats cycleTimeStats(std::vector<double> ms) {
  CycleTimeStats c;
  if (ms.empty()) return c;
  std::sort(ms.begin(), ms.end());
  double sum = 0.0;
  for (double m : ms) sum += m;
  c.cycles = ms.size();
  c.mean_ms = sum / static_cast<double>(ms.size());
  c.p95_ms = ms[static_cast<size_t>(std::ceil(0.95 * static_cast<double>(ms.size()))) - 1];  // nearest rank
  c.max_ms = ms.back();
  return c;
}

std::string metricsJson(const MissionResult& r, const GroundTruth& truth) {
  Json j;
  j["scene"] = r.metrics.scene;
  j["method"] = r.metrics.method;
  j["seed"] = r.metrics.seed;
  j["finished"] = r.metrics.finished;
  j["end_reason"] = r.metrics.end_reason;
  j["t_eff_s"] = r.metrics.t_eff_s;
  j["l_eff_m"] = r.metrics.l_eff_m;
  j["n_post"] = r.metrics.n_post;
  j["c_o"] = r.metrics.c_o;
  j["c_s"] = r.metrics.c_s;
  j["c_o_max"] = truth.coMax();
  j["c_o_observable"] = r.metrics.c_o_observable;
  j["tokens_k"] = r.metrics.tokens_k;
  if (r.metrics.vlm) j["vlm"] = vlmJson(*r.metrics.vlm);
  j["auc_o_own"] = r.metrics.auc_o_own;
  Json targets = Json::array();
  for (size_t i = 0; i < truth.targets.size(); ++i) {
    targets.push_back({{"name", truth.targets[i].name},
                       {"instance_id", truth.targets[i].instance_id},
                       {"surface_voxels", truth.targets[i].voxels.size()},
                       {"coverage_at_end", i < r.metrics.target_coverage.size() ? r.metrics.target_coverage[i] : 0.0},
                       {"observable_voxels", truth.targets[i].observable_voxels},
                       {"c_o_max", truth.targets[i].coMax()}});
  }
  j["targets"] = targets;
  const GroundTruthStats& g = truth.stats;
  j["ground_truth"] = {{"surface_voxels", truth.targetVoxels()},
                       {"observable_voxels", truth.observableVoxels()},
                       {"c_o_max", truth.coMax()},
                       {"c_o_max_noise_free", g.c_o_max_noise_free},
                       {"observe_range_m", g.observe_range_m},
                       {"oracle_positions", g.oracle_positions},
                       {"mesh_components_closed", g.closed_components},
                       {"mesh_components_open", g.open_components},
                       {"flood_cell_m", g.flood_cell_m},
                       {"exterior_cells", g.exterior_cells},
                       {"samples", g.samples},
                       {"samples_in_solid", g.samples_in_solid},
                       {"samples_enclosed", g.samples_enclosed},
                       {"samples_unresolved", g.samples_unresolved},
                       {"observed_outside_bound", r.metrics.observed_outside_bound}};
  j["scene_volume_voxels"] = truth.scene_volume_voxels;
  j["c_o_source"] = r.outputs.objects ? "object_models" : "occupancy_map";
  const sensors::FusionStats& f = r.metrics.fusion;
  j["fusion"] = {{"frames", r.metrics.frames},          {"points", f.points},
                 {"beyond_range", f.beyond_range}, {"not_imaged", f.not_imaged},
                 {"background", f.background},   {"ground", f.ground},
                 {"edge_rejected", f.edge_rejected},
                 {"accepted", f.accepted},       {"in_small_masks", f.in_small_masks},
                 {"masks", f.masks},             {"masks_unknown_class", f.masks_unknown_class},
                 {"masks_empty", f.masks_empty}, {"masks_few_points", f.masks_few_points},
                 {"objects", r.metrics.objects}};
  j["compute"] = computeJson(r, g);
  j["collisions"] = r.metrics.collisions;
  // The paper's run up to where the rule stopped it; the samples after it go with the
  // completion.
  const std::vector<TimeSample>& all = r.metrics.timeseries;
  const size_t paper = std::min(r.metrics.paper_samples, all.size());
  j["completion"] = completionJson(r.metrics.completion, truth, timeseriesJson(all, paper, all.size()));
  j["timeseries"] = timeseriesJson(all, 0, paper);
  return j.dump(2) + "\n";
}

void writeTopDownPng(const MissionResult& r, const SimWorld& world, const std::filesystem::path& path,
                     double px_per_m) {
  const int w = static_cast<int>(std::ceil(world.spec.size_m.x() * px_per_m));
  const int h = static_cast<int>(std::ceil(world.spec.size_m.y() * px_per_m));
  // Per column: 0 unknown, 1 free, 2 occupied (in the obstacle band 0.1–2.5 m).
  cv::Mat state(h, w, CV_8UC1, cv::Scalar(0));
  const map::OccupancyMap& m = *r.outputs.map;
  auto pixel = [&](double x, double y) {
    return cv::Point(static_cast<int>(x * px_per_m), h - 1 - static_cast<int>(y * px_per_m));
  };
  m.forEachKnownVoxel([&](const map::VoxelKey& key, int16_t raw) {
    const Vector3d c = m.centerOf(key);
    const cv::Point p = pixel(c.x(), c.y());
    if (p.x < 0 || p.y < 0 || p.x >= w || p.y >= h) return;
    uint8_t& s = state.at<uint8_t>(p);
    const bool occ = m.stateOf(raw) == map::VoxelState::kOccupied && c.z() > 0.1 && c.z() < 2.5;
    s = std::max<uint8_t>(s, occ ? 2 : 1);
  });
  cv::Mat img(h, w, CV_8UC3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint8_t s = state.at<uint8_t>(y, x);
      img.at<cv::Vec3b>(y, x) = s == 2 ? cv::Vec3b(60, 60, 60) : (s == 1 ? cv::Vec3b(245, 245, 245) : cv::Vec3b(170, 170, 170));
    }
  for (size_t i = 0; i < world.spec.objects.size(); ++i) {
    if (!world.spec.objects[i].target) continue;
    const AlignedBox3f b = world.object_meshes_W[i].bounds();
    cv::rectangle(img, pixel(b.min().x(), b.min().y()), pixel(b.max().x(), b.max().y()), cv::Scalar(0, 0, 0),
                  std::max(1, static_cast<int>(px_per_m / 10)));
  }
  std::vector<cv::Point> path_px;
  for (const TrackPoint& p : r.outputs.track) path_px.push_back(pixel(p.state.x_m, p.state.y_m));
  if (path_px.size() > 1) cv::polylines(img, path_px, false, cv::Scalar(200, 80, 0), 2, cv::LINE_AA);
  for (const ExecutedPosture& p : r.outputs.postures) {
    cv::drawMarker(img, pixel(p.state.x_m, p.state.y_m), cv::Scalar(0, 0, 230), cv::MARKER_STAR,
                   static_cast<int>(px_per_m * 1.2), 2, cv::LINE_AA);
  }
  if (!cv::imwrite(path.string(), img)) throw IoError("cannot write '" + path.string() + "'");
}

std::string trajectoryJson(const MissionResult& r, const SimWorld& world) {
  Json j;
  j["scene"] = r.metrics.scene;
  j["size_m"] = {world.spec.size_m.x(), world.spec.size_m.y()};
  nlohmann::ordered_json objects = nlohmann::ordered_json::array();
  for (const ObjectSpec& o : world.spec.objects) {
    const raycast::TriangleMesh mesh = o.worldMesh();
    if (mesh.vertices.empty()) continue;
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e18), hi = Eigen::Vector2d::Constant(-1e18);
    for (const Vector3f& v : mesh.vertices) {
      lo = lo.cwiseMin(v.head<2>().cast<double>());
      hi = hi.cwiseMax(v.head<2>().cast<double>());
    }
    objects.push_back({{"name", o.name}, {"class", o.semantic_class}, {"target", o.target},
                       {"min", {lo.x(), lo.y()}}, {"max", {hi.x(), hi.y()}}});
  }
  j["objects"] = objects;
  // The driven track (every turn, drive and posture change), not straight lines between
  // the scans' positions: the figure then shows where the robot went round obstacles.
  nlohmann::ordered_json path = nlohmann::ordered_json::array();
  for (const TrackPoint& p : r.outputs.track) {
    if (path.empty() || path.back()[0] != p.state.x_m || path.back()[1] != p.state.y_m) {
      path.push_back({p.state.x_m, p.state.y_m});
    }
  }
  j["path"] = path;
  nlohmann::ordered_json postures = nlohmann::ordered_json::array();
  for (const ExecutedPosture& p : r.outputs.postures) {
    postures.push_back({{"t", p.t_s}, {"x", p.state.x_m}, {"y", p.state.y_m}, {"yaw", p.state.yaw_rad},
                        {"pitch", p.state.pitch_rad}, {"roll", p.state.roll_rad}});
  }
  j["postures"] = postures;
  return j.dump();
}

void writeMissionOutputs(const MissionResult& r, const SimWorld& world, const GroundTruth& truth,
                         const std::filesystem::path& dir, bool clouds) {
  std::filesystem::create_directories(dir);
  std::ostringstream csv;
  csv << "t_s,c_o,c_s,dist_m,n_post\n";
  for (const TimeSample& s : r.metrics.timeseries) {
    csv << s.t_s << ',' << s.c_o << ',' << s.c_s << ',' << s.dist_m << ',' << s.n_post << '\n';
  }
  writeText(dir / "timeseries.csv", csv.str());
  writeTopDownPng(r, world, dir / "topdown.png");
  writeText(dir / "trajectory.json", trajectoryJson(r, world));
  const std::vector<semantic::OrientedBox> boxes = r.outputs.objects ? semantic::orientedBoxes(*r.outputs.objects)
                                                             : std::vector<semantic::OrientedBox>{};
  writeText(dir / "view3d_data.js", view3dDataJs(r, world, boxes));
  if (r.outputs.objects) {
    writeText(dir / "objects.json", semantic::objectsJson(*r.outputs.objects, world.class_names, boxes));
    if (clouds) semantic::writeObjectClouds(*r.outputs.objects, dir / "objects");
  }
  if (clouds) map::writeVoxelsPly(*r.outputs.map, map::VoxelState::kOccupied, dir / "occupied_voxels.ply");
  if (!r.outputs.events.empty()) {
    std::ostringstream log;
    log.setf(std::ios::fixed);
    log.precision(1);
    for (const auto& [t, text] : r.outputs.events) log << t << " s  " << text << '\n';
    writeText(dir / "events.log", log.str());
  }
  // Last: a folder with metrics.json is a complete run (the benchmark suite resumes on it).
  writeText(dir / "metrics.json", metricsJson(r, truth));
}

}  // namespace pose::sim
