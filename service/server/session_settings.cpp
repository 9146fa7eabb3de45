#include "server/session_settings.hpp"

#include <algorithm>
#include <regex>

#include "pose/core/error.hpp"
#include "pose/params/parameter_set.hpp"
#include "wire/wire.hpp"

namespace pose::service {

mapping::FrameMapperOptions SessionSettings::mapperOptions() const {
  mapping::FrameMapperOptions o = brief.profile.mapping;
  o.panorama_width = panorama_width;
  o.panorama_height = panorama_height;
  o.semantic_mapping = !occupancy_only;
  o.fusion.num_classes = static_cast<int>(brief.class_names.size());
  return o;
}

namespace {

void setClasses(const v1::OpenSessionRequest& r, methods::MissionBrief* brief) {
  if (r.class_names_size() > 0) {
    brief->class_names.assign(r.class_names().begin(), r.class_names().end());
  } else {
    brief->class_names = {"background"};
    brief->class_names.insert(brief->class_names.end(), r.target_classes().begin(), r.target_classes().end());
  }
  if (brief->class_names.size() > 65535) throw InvalidArgument("class_names: more than 65535 classes");
  for (const std::string& t : r.target_classes()) {
    const auto it = std::find(brief->class_names.begin(), brief->class_names.end(), t);
    if (it == brief->class_names.end()) throw InvalidArgument("target class '" + t + "' is not in class_names");
    const auto id = static_cast<uint16_t>(it - brief->class_names.begin());
    if (std::find(brief->target_classes.begin(), brief->target_classes.end(), id) == brief->target_classes.end()) {
      brief->target_classes.push_back(id);
    }
  }
  std::sort(brief->target_classes.begin(), brief->target_classes.end());
}

}  // namespace

SessionSettings settingsFromRequest(const v1::OpenSessionRequest& r) {
  SessionSettings s;
  static const std::regex kName("[A-Za-z0-9_.-]{1,64}");
  if (!std::regex_match(r.robot_name(), kName)) {
    throw InvalidArgument("robot_name '" + r.robot_name() + "' must be 1-64 characters of A-Z a-z 0-9 _ . -");
  }
  s.robot_name = r.robot_name();
  s.method = r.method().empty() ? "pose" : r.method();
  (void)methods::methodSpec(s.method);  // throws naming the available methods
  s.vlm_provider = r.vlm_provider();
  s.seed = r.seed();
  params::ParameterSet parameters = params::ParameterSet::builtin(r.profile().empty() ? "sim" : r.profile());
  if (!r.parameters_yaml().empty()) parameters.overrideFrom(r.parameters_yaml(), "parameters_yaml");
  s.brief.profile = methods::buildProfile(parameters);
  if (!r.has_exploration_bounds()) throw InvalidArgument("exploration_bounds is not set");
  s.brief.bounds_W = wire::boxFromWire(r.exploration_bounds(), "exploration_bounds");
  if ((s.brief.bounds_W.sizes().array() <= 0.0).any()) throw InvalidArgument("exploration_bounds is empty");
  setClasses(r, &s.brief);
  if ((r.panorama_width() == 0) != (r.panorama_height() == 0)) {
    throw InvalidArgument("panorama_width and panorama_height must both be set or both be 0");
  }
  if (r.panorama_width() > 16384 || r.panorama_height() > 16384) {
    throw InvalidArgument("panorama size " + std::to_string(r.panorama_width()) + " x " +
                          std::to_string(r.panorama_height()) + " exceeds 16384");
  }
  s.panorama_width = s.brief.profile.mapping.panorama_width;
  s.panorama_height = s.brief.profile.mapping.panorama_height;
  if (r.panorama_width() > 0) {
    s.panorama_width = static_cast<int>(r.panorama_width());
    s.panorama_height = static_cast<int>(r.panorama_height());
  }
  s.occupancy_only = r.occupancy_only();
  return s;
}

}  // namespace pose::service
