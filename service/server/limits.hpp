#pragma once
/// What one request or one client may cost the planning server. Every limit has a name (the
/// `pose serve` flag that sets it) and a request past it is refused before any work starts,
/// with RESOURCE_EXHAUSTED and a message naming the limit and its value (LimitExceeded).
/// docs/usage.md lists them with their defaults and what they bound.
#include <cstdint>
#include <string>

#include "pose/core/error.hpp"

namespace pose::service {

struct ServiceLimits {
  // --- sessions ----------------------------------------------------------------------------
  /// Open sessions on the server (--max-sessions).
  int max_sessions = 32;
  /// Footprint of OpenSession.exploration_bounds (--max-session-area-m2). The planner keeps
  /// a 2-D grid over it (0.2 m cells, ~5 bytes each: 30 MB for the default 500 m x 500 m).
  double max_session_area_m2 = 250000.0;
  /// Height of the exploration bounds (--max-session-height-m).
  double max_session_height_m = 100.0;
  /// Every world coordinate a request carries (bounds, poses, sensor origins, boxes, ray
  /// origins) lies within +-this (--max-coordinate-m); the map's keys reach far beyond.
  double max_coordinate_m = 100000.0;
  /// StreamFrames and WatchTour calls open at once per bearer token (--max-streams-per-token;
  /// with one --token, or none, a server-wide cap).
  int max_streams_per_token = 16;

  // --- sensor frames -----------------------------------------------------------------------
  /// Decoded pixels of one image, panorama or mask (--max-image-pixels; 4096 x 2048). Also
  /// caps OpenSession's panorama size, so a small PNG cannot inflate into a huge one.
  uint64_t max_image_pixels = uint64_t{4096} * 2048;
  /// Points in one frame's cloud (--max-frame-points; an OS-1-64 at 2048 columns sends 131 072).
  uint64_t max_frame_points = 2000000;

  // --- queries -----------------------------------------------------------------------------
  /// CastRays: rays x ceil(max_range_m / resolution) voxel steps per call (--max-ray-steps;
  /// about 4 CPU-seconds on the development machine).
  uint64_t max_ray_steps = 250000000;
  /// EvaluatePostureGrid: voxel steps per call, summed over the candidates: the directions
  /// of the kernel's lattice towards the box x ceil(range_m / resolution) x (1 + postures / 8)
  /// (--max-posture-work; like max-ray-steps, a few CPU-seconds).
  uint64_t max_posture_work = 250000000;
  /// EvaluatePostureGrid: voxels of one object's box grid, shared by its candidates: the
  /// inflated box within the reach of their sensors (--max-posture-box-voxels; a 4-byte
  /// posture mask each, plus the region's 1-byte codes, while it is evaluated).
  uint64_t max_posture_box_voxels = uint64_t{1} << 24;
  /// SolveTsp: nodes (--max-tsp-nodes; n^2 costs travel in the request).
  uint32_t max_tsp_nodes = 2000;
  /// SolveTsp: perturbation rounds a request may ask for (--max-tsp-iterations).
  int64_t max_tsp_iterations = 1000000;
  /// SolveTsp: wall-clock time of one search, whatever the request or its deadline says
  /// (--max-tsp-ms); the best tour found by then is the answer.
  double max_tsp_time_ms = 10000.0;
};

/// A request or a client went past one of the ServiceLimits (RESOURCE_EXHAUSTED).
class LimitExceeded : public Error {
 public:
  using Error::Error;
};

/// A limit's value as the flag takes it: integers exactly, others to 6 digits.
std::string formatLimit(double value);

/// Throws LimitExceeded("<what> <value> exceeds the limit <name> = <limit>") unless value <= limit
/// (a NaN value is past every limit).
void requireWithin(double value, double limit, const std::string& what, const char* name);

}  // namespace pose::service
