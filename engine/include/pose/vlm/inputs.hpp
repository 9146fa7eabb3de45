#pragma once
/// The inputs of one session call, built from the live maps (POSE Sec. IV-C "Inputs", the
/// session figure): (a) the top-down map crop around the object with its mapped voxels and
/// the numbered candidates; (b) up to three first-person sector images from the object's
/// key frames with the mapped voxels re-projected as a tint; (c) the candidate table and
/// the filled text template. Heartbeats send only the map crop and text.
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pose/map/occupancy_map.hpp"
#include "pose/planning/semantic_viewpoints.hpp"
#include "pose/planning/traversability.hpp"
#include "pose/semantic/object_model.hpp"
#include "pose/sensors/omni_camera.hpp"
#include "pose/vlm/call.hpp"

namespace pose::vlm {

using planning::Vector2d;
using planning::Vector2i;

/// The sensor geometry the prompt states (DESIGN.md §4 parameters).
struct SensorGeometry {
  double lidar_height_m = 0.70, camera_height_m = 0.80;
  double half_fov_rad = 22.5 * kDegToRad;
  double detection_range_m = 6.0;  ///< d_max
  double ray_range_m = 8.0;        ///< ρ_max
  std::vector<double> pitches_rad, rolls_rad, standoffs_m;
  int panorama_width = 1024, panorama_height = 512;
};

/// A previous consult, as the prompt recalls it.
struct ConsultRecord {
  double t_s = 0.0;
  std::vector<int> keep;
  double confidence = 0.0;
  bool done = false;
  std::string reason;
  std::string outcome;  ///< "accepted", "failed: …", "late", "stale"
};

/// What the prompt says about the object beyond the facts.
struct ObjectHistory {
  double first_seen_s = 0.0;
  double t_s = 0.0;
  size_t voxels_at_last_consult = 0;
  int consult_count = 0;  ///< consults before this one
  std::vector<ConsultRecord> records;
};

struct SectorImage {
  int sector = 0;
  cv::Mat image;  ///< BGR, the key-frame crop with the tint, scaled to a readable size
  int mask_pixels = 0, tinted_pixels = 0;
  double tintFraction() const { return mask_pixels > 0 ? static_cast<double>(tinted_pixels) / mask_pixels : 0.0; }
};

struct InputOptions {
  int max_sector_images = 3;
  int sector_image_px = 256;   ///< longer side of a sector image after scaling
  int map_crop_max_px = 512;   ///< longer side of the map crop
  double crop_margin_m = 1.0;  ///< beyond the largest standoff
  int max_tint_voxels = 3000;  ///< larger objects are tinted from an even subsample
};

/// Re-projects the mapped voxels the key frame's camera can see (ray cast in the current
/// map; occluded ones are not tinted) onto its crop: tint fraction = tinted mask pixels /
/// mask pixels. Empty image when the key frame has no crop.
SectorImage tintKeyFrame(const map::OccupancyMap& map, const std::vector<map::VoxelKey>& voxels,
                         const semantic::KeyFrame& key_frame, int sector, const sensors::Panorama& panorama,
                         const InputOptions& options);

/// Every key frame tinted (sector order), and the best `max_sector_images` of them: the
/// largest masks, seen sectors first.
std::vector<SectorImage> tintedSectorImages(const map::OccupancyMap& map, const semantic::ObjectModel& object,
                                            const sensors::Panorama& panorama, const InputOptions& options);
std::vector<SectorImage> chooseSectorImages(const std::vector<SectorImage>& all, int max_images);

/// Top of the object as its key frames show it (ConsultFacts::visible_top_z); the mapped top
/// when no key frame has a mask.
double visibleTopZ(const semantic::ObjectModel& object, const sensors::Panorama& panorama);

/// The top-down crop: unknown grey, free light, obstacles dark, the object's voxels red,
/// candidates as numbered dots (green open, grey visited, thick ring kept), the robot blue.
cv::Mat mapCrop(const planning::TraversabilityGrid& grid, const semantic::ObjectModel& object,
                const std::vector<planning::SemanticCandidate>& candidates, const planning::SectorBook& book,
                const std::vector<int>& kept, const Vector2d& robot_W, double max_standoff_m,
                const InputOptions& options);

/// PNG-encodes an image for a request.
Image encodeImage(const std::string& name, const cv::Mat& bgr);

std::string systemPrompt(CallKind kind);
/// The filled consult template: sensor geometry, object class and mapped history, sector
/// observation states, previous consult records and the consult count, the candidate table,
/// the guardrail, and the reply format.
std::string consultPrompt(const ConsultFacts& facts, const SensorGeometry& geometry, const ObjectHistory& history);
std::string heartbeatPrompt(const ConsultFacts& facts, const ObjectHistory& history);
std::string arrivalPrompt(const ConsultFacts& facts, const SensorGeometry& geometry);

}  // namespace pose::vlm
