#pragma once
/// What an OpenSession request asks for, validated: the robot, the method, the mission
/// brief (bounds, classes, targets) and the parameter profile with the request's overrides.
#include <cstdint>
#include <string>

#include "pose/mapping/frame_mapper.hpp"
#include "pose/methods/methods.hpp"
#include "pose/v1/pose.pb.h"

namespace pose::service {

struct SessionSettings {
  std::string robot_name, method = "pose", vlm_provider;
  uint64_t seed = 1;
  /// bounds, classes, targets and the profile (brief.profile.name: "sim", "real").
  methods::MissionBrief brief;
  int panorama_width = 1024, panorama_height = 512;
  bool occupancy_only = false;
  /// VLM calls are saved under this folder ("" = not saved).
  std::string vlm_log_dir;
  /// The session is recorded to this MCAP file (OpenSession.record_mcap; "" = not recorded).
  std::string recording_path;

  const std::string& profile() const { return brief.profile.name; }
  /// The mapping step's options: the profile's, with the request's panorama size, class
  /// count and semantic switch.
  mapping::FrameMapperOptions mapperOptions() const;
};

/// The settings an OpenSession request asks for; throws InvalidArgument naming the field
/// (FormatError naming the line for bad parameters_yaml).
SessionSettings settingsFromRequest(const v1::OpenSessionRequest& request);

}  // namespace pose::service
