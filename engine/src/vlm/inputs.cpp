#include "pose/vlm/inputs.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pose/core/error.hpp"

namespace pose::vlm {
namespace {

std::string f1(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", v);
  return b;
}
std::string f2(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}
std::string deg(double rad) { return std::to_string(static_cast<int>(std::lround(rad * kRadToDeg))); }

std::string list(const std::vector<int>& ids) {
  std::string s = "[";
  for (size_t i = 0; i < ids.size(); ++i) s += (i ? ", " : "") + std::to_string(ids[i]);
  return s + "]";
}

/// Seen from `cam`: within range and not occluded in the current map (S(v)'s test).
bool visibleFrom(const map::OccupancyMap& map, const Vector3d& cam, const map::VoxelKey& k, double range_m) {
  const double r = (map.centerOf(k) - cam).norm();
  return r >= map.resolution() && r <= range_m && planning::voxelUnoccluded(map, cam, k);
}

cv::Mat scaledTo(const cv::Mat& img, int longer_px, int interpolation) {
  if (img.empty()) return img;
  const double s = static_cast<double>(longer_px) / std::max(img.cols, img.rows);
  cv::Mat out;
  cv::resize(img, out, cv::Size(std::max(1, static_cast<int>(std::lround(img.cols * s))),
                                std::max(1, static_cast<int>(std::lround(img.rows * s)))),
             0, 0, interpolation);
  return out;
}

}  // namespace

SectorImage tintKeyFrame(const map::OccupancyMap& map, const std::vector<map::VoxelKey>& voxels,
                         const semantic::KeyFrame& kf, int sector, const sensors::Panorama& pano,
                         const InputOptions& options) {
  SectorImage out;
  out.sector = sector;
  if (!kf.valid() || kf.crop.empty()) return out;
  cv::Mat tint(kf.crop.size(), CV_8UC1, cv::Scalar(0));
  const Isometry3d T_C_W = kf.T_W_C.inverse();
  const Vector3d cam = kf.T_W_C.translation();
  const double px_per_rad = pano.width() / (2.0 * kPi);
  const size_t stride = std::max<size_t>(1, (voxels.size() + options.max_tint_voxels - 1) / options.max_tint_voxels);
  for (size_t i = 0; i < voxels.size(); i += stride) {
    const Vector3d p = map.centerOf(voxels[i]);
    if (!visibleFrom(map, cam, voxels[i], 60.0)) continue;
    const Vector3d p_C = T_C_W * p;
    const Eigen::Vector2d uv = pano.project(p_C);
    // Side of the voxel's footprint in pixels; subsampled voxels cover their share.
    const double side = std::max(1.0, map.resolution() / p_C.norm() * px_per_rad * std::sqrt(static_cast<double>(stride)));
    const cv::Point2d c(uv.x() - kf.roi.x, uv.y() - kf.roi.y);
    const int h = static_cast<int>(std::ceil(side / 2));
    cv::rectangle(tint, cv::Point(static_cast<int>(c.x) - h, static_cast<int>(c.y) - h),
                  cv::Point(static_cast<int>(c.x) + h, static_cast<int>(c.y) + h), cv::Scalar(255), cv::FILLED);
  }
  cv::Mat mask = kf.mask.empty() ? cv::Mat(kf.crop.size(), CV_8UC1, cv::Scalar(255)) : kf.mask;
  cv::Mat tinted_mask;
  cv::bitwise_and(tint, mask, tinted_mask);
  out.mask_pixels = cv::countNonZero(mask);
  out.tinted_pixels = cv::countNonZero(tinted_mask);
  // Magenta tint over the mapped part (no scene class renders magenta), outline in yellow.
  cv::Mat img = kf.crop.clone();
  cv::Mat magenta(img.size(), img.type(), cv::Scalar(255, 0, 255));
  cv::Mat blended;
  cv::addWeighted(img, 0.45, magenta, 0.55, 0.0, blended);
  blended.copyTo(img, tinted_mask);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask.clone(), contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::drawContours(img, contours, -1, cv::Scalar(0, 230, 255), 1);
  out.image = scaledTo(img, options.sector_image_px, cv::INTER_NEAREST);
  return out;
}

std::vector<SectorImage> tintedSectorImages(const map::OccupancyMap& map, const semantic::ObjectModel& object,
                                            const sensors::Panorama& pano, const InputOptions& options) {
  const std::vector<map::VoxelKey> voxels = object.voxels();
  std::vector<SectorImage> all;
  for (size_t s = 0; s < object.sectors().size(); ++s) {
    const semantic::KeyFrame& kf = object.sectors()[s].key_frame;
    if (!kf.valid()) continue;
    SectorImage im = tintKeyFrame(map, voxels, kf, static_cast<int>(s), pano, options);
    if (!im.image.empty()) all.push_back(std::move(im));
  }
  return all;
}

std::vector<SectorImage> chooseSectorImages(const std::vector<SectorImage>& all, int max_images) {
  std::vector<SectorImage> best = all;
  std::stable_sort(best.begin(), best.end(), [](const SectorImage& a, const SectorImage& b) { return a.mask_pixels > b.mask_pixels; });
  if (static_cast<int>(best.size()) > max_images) best.resize(static_cast<size_t>(std::max(0, max_images)));
  std::sort(best.begin(), best.end(), [](const SectorImage& a, const SectorImage& b) { return a.sector < b.sector; });
  return best;
}

double visibleTopZ(const semantic::ObjectModel& object, const sensors::Panorama& pano) {
  double top = object.voxelCount() > 0 ? object.box().max().z() : 0.0;
  const Vector3d c = object.centroid();
  for (const semantic::SectorStats& s : object.sectors()) {
    const semantic::KeyFrame& kf = s.key_frame;
    if (!kf.valid() || kf.mask.empty()) continue;
    for (int row = 0; row < kf.mask.rows; ++row) {
      cv::Point loc;
      double maxv = 0;
      cv::minMaxLoc(kf.mask.row(row), nullptr, &maxv, nullptr, &loc);
      if (maxv <= 0) continue;
      const Vector3d d_W = kf.T_W_C.linear() * pano.unproject(kf.roi.x + loc.x, kf.roi.y + row);
      const Vector3d cam = kf.T_W_C.translation();
      const double r = (c.head<2>() - cam.head<2>()).norm();
      const double horiz = d_W.head<2>().norm();
      if (horiz > 1e-6) top = std::max(top, cam.z() + r * d_W.z() / horiz);
      break;
    }
  }
  return top;
}

cv::Mat mapCrop(const planning::TraversabilityGrid& grid, const semantic::ObjectModel& object,
                const std::vector<planning::SemanticCandidate>& candidates, const planning::SectorBook& book,
                const std::vector<int>& kept, const Vector2d& robot_W, double max_standoff_m, const InputOptions& o) {
  const AlignedBox3d box = object.box();
  const double margin = max_standoff_m + o.crop_margin_m;
  const Vector2d lo = box.min().head<2>() - Vector2d::Constant(margin);
  const Vector2d hi = box.max().head<2>() + Vector2d::Constant(margin);
  const double cell = grid.options().cell_m;
  const int cols = std::max(1, static_cast<int>(std::ceil((hi.x() - lo.x()) / cell)));
  const int rows = std::max(1, static_cast<int>(std::ceil((hi.y() - lo.y()) / cell)));
  const int scale = std::max(1, o.map_crop_max_px / std::max(cols, rows));
  cv::Mat img(rows * scale, cols * scale, CV_8UC3);
  // North up: image row 0 is the crop's largest y.
  auto pixel = [&](const Vector2d& p) {
    return cv::Point(static_cast<int>((p.x() - lo.x()) / cell * scale), static_cast<int>((hi.y() - p.y()) / cell * scale));
  };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const Vector2d p(lo.x() + (c + 0.5) * cell, hi.y() - (r + 0.5) * cell);
      const Vector2i gc = grid.cellOf(p);
      planning::CellState st = planning::CellState::kUnknown;
      if (grid.inside(gc)) st = grid.state(gc);
      const cv::Scalar colour = st == planning::CellState::kFree       ? cv::Scalar(235, 235, 235)
                                : st == planning::CellState::kObstacle ? cv::Scalar(60, 60, 60)
                                                                       : cv::Scalar(150, 150, 150);
      cv::rectangle(img, cv::Rect(c * scale, r * scale, scale, scale), colour, cv::FILLED);
    }
  }
  for (const map::VoxelKey& k : object.voxels()) {
    const Vector2d p((k.x() + 0.5) * object.resolution(), (k.y() + 0.5) * object.resolution());
    const cv::Point q = pixel(p);
    cv::rectangle(img, cv::Rect(q.x - 1, q.y - 1, 3, 3), cv::Scalar(40, 40, 220), cv::FILLED);
  }
  for (const planning::SemanticCandidate& v : candidates) {
    const cv::Point q = pixel(v.position_W);
    const bool open = !book.retired(v.object_id, v.sector);
    const bool is_kept = std::find(kept.begin(), kept.end(), v.id) != kept.end();
    cv::circle(img, q, 5, open ? cv::Scalar(60, 180, 60) : cv::Scalar(120, 120, 120), cv::FILLED);
    if (is_kept) cv::circle(img, q, 8, cv::Scalar(0, 140, 255), 2);
    cv::putText(img, std::to_string(v.id), q + cv::Point(6, -6), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  const cv::Point rq = pixel(robot_W);
  if (rq.x >= 0 && rq.y >= 0 && rq.x < img.cols && rq.y < img.rows) cv::circle(img, rq, 6, cv::Scalar(220, 80, 30), cv::FILLED);
  return img;
}

Image encodeImage(const std::string& name, const cv::Mat& bgr) {
  Image im;
  im.name = name;
  im.width = bgr.cols;
  im.height = bgr.rows;
  if (!cv::imencode(".png", bgr, im.png)) throw IoError("cannot PNG-encode the VLM image '" + name + "'");
  return im;
}

std::string systemPrompt(CallKind kind) {
  switch (kind) {
    case CallKind::kConsult:
      return "You plan inspection viewpoints for a legged robot that maps target objects with a 360-degree LiDAR "
             "and an omnidirectional camera. You answer with JSON only, following the given schema.";
    case CallKind::kHeartbeat:
      return "You check whether an earlier viewpoint verdict for a robot inspecting an object still holds. "
             "You answer with JSON only, following the given schema.";
    case CallKind::kArrival:
      return "You choose body postures (pitch, roll) for a legged robot standing at an inspection viewpoint. "
             "You answer with JSON only, following the given schema.";
  }
  return "";
}

namespace {

std::string sensorSection(const SensorGeometry& g) {
  std::string s = "## Sensor geometry\n";
  s += "- LiDAR: 360 deg azimuth, +-" + f1(g.half_fov_rad * kRadToDeg) + " deg elevation band about the body z axis, centre " +
       f2(g.lidar_height_m) + " m above the floor when level; ray-cast range " + f1(g.ray_range_m) + " m.\n";
  s += "- Camera: omnidirectional panorama " + std::to_string(g.panorama_width) + " x " +
       std::to_string(g.panorama_height) + " px, " + f2(g.camera_height_m) + " m above the floor; detections used up to " +
       f1(g.detection_range_m) + " m.\n";
  s += "- Body postures: pitch in {";
  for (size_t i = 0; i < g.pitches_rad.size(); ++i) s += (i ? ", " : "") + deg(g.pitches_rad[i]);
  s += "} deg (negative raises the front, the band then reaches higher), roll in {";
  for (size_t i = 0; i < g.rolls_rad.size(); ++i) s += (i ? ", " : "") + deg(g.rolls_rad[i]);
  s += "} deg.\n- Candidate standoffs: {";
  for (size_t i = 0; i < g.standoffs_m.size(); ++i) s += (i ? ", " : "") + f1(g.standoffs_m[i]);
  s += "} m from the object centroid, 8 sectors of 45 deg counter-clockwise from +x (east).\n";
  return s;
}

std::string objectSection(const ConsultFacts& f, const ObjectHistory& h) {
  std::string s = "## Object\n";
  s += "- Object " + std::to_string(f.object_id) + ", class '" + f.class_name + "'.\n";
  s += "- Mapped history: first seen at t = " + f1(h.first_seen_s) + " s; now t = " + f1(h.t_s) + " s; " +
       std::to_string(f.voxels) + " surface voxels mapped (" + std::to_string(h.voxels_at_last_consult) +
       " at the previous consult); mapped height " + f2(f.mapped_bottom_z) + " to " + f2(f.mapped_top_z) +
       " m; the camera sees it up to about " + f2(f.visible_top_z) + " m.\n";
  s += "- Overall tint (mapped share of the object's pixels in the key frames): " +
       (f.tint_fraction < 0 ? std::string("no key frame yet") : std::to_string(static_cast<int>(std::lround(100 * f.tint_fraction))) + " %") +
       ".\n";
  return s;
}

std::string sectorSection(const ConsultFacts& f) {
  std::string s = "## Sector observation states\n| sector | seen | observations | tint | visited |\n|---|---|---|---|---|\n";
  for (const SectorFacts& sf : f.sectors) {
    s += "| " + std::to_string(sf.sector) + " | " + (sf.seen ? "yes" : "no") + " | " + std::to_string(sf.observations) +
         " | " + (sf.tint_fraction < 0 ? std::string("-") : std::to_string(static_cast<int>(std::lround(100 * sf.tint_fraction))) + " %") +
         " | " + (sf.retired ? "yes" : "no") + " |\n";
  }
  return s;
}

std::string historySection(const ObjectHistory& h) {
  std::string s = "## Previous consults (" + std::to_string(h.consult_count) + " so far)\n";
  if (h.records.empty()) return s + "- none: this is the first consult for this object.\n";
  for (const ConsultRecord& r : h.records) {
    s += "- t = " + f1(r.t_s) + " s: keep " + list(r.keep) + ", confidence " + f2(r.confidence) + ", done " +
         (r.done ? "true" : "false") + " (" + r.outcome + "): " + r.reason + "\n";
  }
  return s;
}

std::string tableSection(const ConsultFacts& f) {
  std::string s = "## Candidate table\n| id | sector | standoff m |";
  for (double p : f.pitches_rad) s += " reach at pitch " + deg(p) + " m |";
  s += " S px2 | S in band px2 | posture (pitch, roll) deg | G posture voxels | G level voxels |\n"
       "|---|---|---|";
  for (size_t i = 0; i < f.pitches_rad.size(); ++i) s += "---|";
  s += "---|---|---|---|---|\n";
  size_t visited = 0;
  for (const planning::CandidateRow& r : f.table) {
    if (!r.sector_open) {  // cannot be kept: a verdict naming it changes nothing
      ++visited;
      continue;
    }
    // Appended cell by cell: GCC 12 warns falsely (-Wrestrict) on "literal" + string&&.
    auto cell = [&s](const std::string& v) {
      s += ' ';
      s += v;
      s += " |";
    };
    s += '|';
    cell(std::to_string(r.id));
    cell(std::to_string(r.sector));
    cell(f1(r.standoff_m));
    for (double h : r.reach_height_m) cell(f2(h));
    cell(std::to_string(static_cast<long>(std::lround(r.score_px2))));
    cell(std::to_string(static_cast<long>(std::lround(r.tilted_score_px2))));
    std::string posture = "(";
    posture += deg(r.pitch_rad);
    posture += ", ";
    posture += deg(r.roll_rad);
    posture += ')';
    cell(posture);
    cell(std::to_string(r.posture_gain));
    cell(std::to_string(r.level_gain));
    s += '\n';
  }
  if (visited > 0) s += "(" + std::to_string(visited) + " candidates of visited sectors not listed: they cannot be kept.)\n";
  return s;
}

}  // namespace

std::string consultPrompt(const ConsultFacts& f, const SensorGeometry& g, const ObjectHistory& h) {
  std::string s = "# Consult: which inspection viewpoints of this object are still worth visiting?\n\n";
  s += sensorSection(g) + "\n" + objectSection(f, h) + "\n" + sectorSection(f) + "\n" + historySection(h) + "\n" + tableSection(f);
  s += "\n## Images\n- map_crop: top-down map around the object (grey unknown, light free, dark obstacles, red the "
       "object's mapped voxels, green dots open candidates numbered by id, grey dots visited ones, blue the robot).\n"
       "- sector_K: the best camera view of the object from sector K; magenta tint = surface already mapped, yellow "
       "outline = the object's mask.\n";
  s += "\n## Task\nKeep the candidates that can observe untinted regions of the object or sectors not yet seen, and "
       "prune the redundant ones (views that would only re-observe tinted surface). Keep at most " +
       std::to_string(f.max_keep) +
       " ids from the candidate table. Each candidate carries its posture (the body tilt it would observe with) and the "
       "unknown voxels of the object's box that posture and a level one would reach; a kept candidate is visited with its "
       "posture. Judge by position, the reach heights and those gains.\n";
  s += "Guardrail: once the object is mostly tinted (and seen from at least half of the sectors), declare it done with at most one further candidate.\n";
  s += "\nReply with JSON: {\"keep\": [ids], \"confidence\": 0..1, \"reason\": \"one sentence\", \"done\": true|false}.\n";
  return s;
}

std::string heartbeatPrompt(const ConsultFacts& f, const ObjectHistory& h) {
  std::string s = "# Heartbeat: does the current verdict for this object still hold?\n\n";
  s += objectSection(f, h) + "\n";
  s += "- Current verdict: keep " + list(f.kept_ids) + ", done " + (f.verdict_done ? "true" : "false") +
       "; the object has grown by " + std::to_string(static_cast<int>(std::lround(100 * f.growth_since_verdict))) +
       " % since.\n\n" + sectorSection(f) + "\n" + tableSection(f);
  s += "\nThe image map_crop shows the map now (kept candidates ringed in orange).\n";
  s += "Answer \"ok\" if the kept candidates are still informative on the updated map, else \"stale\".\n";
  s += "Reply with JSON: {\"status\": \"ok\" | \"stale\", \"reason\": \"one sentence\"}.\n";
  return s;
}

std::string arrivalPrompt(const ConsultFacts& f, const SensorGeometry& g) {
  std::string s = "# Arrival: which postures should the robot take here?\n\n";
  s += sensorSection(g) + "\n";
  s += "The robot stands at an inspection viewpoint facing object " + std::to_string(f.object_id) + " (class '" +
       f.class_name + "', mapped height " + f2(f.mapped_bottom_z) + " to " + f2(f.mapped_top_z) +
       " m). The image panorama is what its camera sees now.\n\n";
  s += "## Unknown object voxels each posture's LiDAR band would reach\n| pitch deg | roll deg | voxels |\n|---|---|---|\n";
  const size_t nr = std::max<size_t>(1, f.rolls_rad.size());
  for (size_t i = 0; i < f.posture_gains.size(); ++i) {
    s += "| " + deg(f.pitches_rad[i / nr]) + " | " + deg(f.rolls_rad[i % nr]) + " | " + std::to_string(f.posture_gains[i]) + " |\n";
  }
  s += "\nChoose the postures (on the grid above) that observe the object's unmapped parts best; an empty list keeps "
       "the body level.\nReply with JSON: {\"postures\": [{\"pitch_deg\": p, \"roll_deg\": r}], \"confidence\": 0..1, "
       "\"reason\": \"one sentence\"}.\n";
  return s;
}

}  // namespace pose::vlm
