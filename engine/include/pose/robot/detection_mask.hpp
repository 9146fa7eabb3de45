#pragma once
/// What a robot's detector reports with a camera frame: one entry per instance mask of the
/// frame's instance image (the image itself travels with the frame).
#include <cstdint>

namespace pose::robot {

/// One instance mask of a frame: the id its pixels carry in the instance image, its class
/// (an index into the mission's class names) and the detector's confidence in [0, 1]
/// (1 for the simulator's ground-truth masks).
struct MaskInfo {
  int32_t mask_id = 0;
  uint16_t class_id = 0;
  float score = 1.0f;
};

}  // namespace pose::robot
