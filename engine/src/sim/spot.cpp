#include "pose/sim/spot.hpp"

#include <cmath>

#include "pose/core/error.hpp"
#include "pose/core/rotation.hpp"

namespace pose::sim {

void SpotParams::validate() const {
  requireArgument(speed_mps > 0, "SpotParams", "speed_mps", speed_mps, "must be > 0");
  requireArgument(turn_rate_radps > 0, "SpotParams", "turn_rate_radps", turn_rate_radps, "must be > 0");
  requireArgument(pitch_rate_radps > 0, "SpotParams", "pitch_rate_radps", pitch_rate_radps, "must be > 0");
  requireArgument(roll_rate_radps > 0, "SpotParams", "roll_rate_radps", roll_rate_radps, "must be > 0");
  requireArgument(pitch_max_rad > 0 && pitch_max_rad < kPi / 2, "SpotParams", "pitch_max_rad", pitch_max_rad,
                  "must lie in (0, pi/2)");
  requireArgument(roll_max_rad > 0 && roll_max_rad < kPi / 2, "SpotParams", "roll_max_rad", roll_max_rad,
                  "must lie in (0, pi/2)");
  requireArgument(posture_hold_s >= 0, "SpotParams", "posture_hold_s", posture_hold_s, "must be >= 0");
}

Isometry3d bodyPose(const robot::BodyState& s, const SpotParams& p) {
  return isometryFromYawPitchRoll(Vector3d(s.x_m, s.y_m, p.body_height_m), s.yaw_rad, s.pitch_rad, s.roll_rad);
}
Isometry3d lidarPose(const robot::BodyState& s, const SpotParams& p) {
  return bodyPose(s, p) * Eigen::Translation3d(p.lidar_offset_B);
}
Isometry3d cameraPose(const robot::BodyState& s, const SpotParams& p) {
  return bodyPose(s, p) * Eigen::Translation3d(p.camera_offset_B);
}

robot::BodyState MotionSegment::at(double t_s) const {
  const double s = duration_s <= 0.0 ? 1.0 : std::clamp(t_s / duration_s, 0.0, 1.0);
  robot::BodyState st;
  st.x_m = from.x_m + s * (to.x_m - from.x_m);
  st.y_m = from.y_m + s * (to.y_m - from.y_m);
  st.yaw_rad = wrapAngle(from.yaw_rad + s * wrapAngle(to.yaw_rad - from.yaw_rad));
  st.pitch_rad = from.pitch_rad + s * (to.pitch_rad - from.pitch_rad);
  st.roll_rad = from.roll_rad + s * (to.roll_rad - from.roll_rad);
  return st;
}

SpotKinematics::SpotKinematics(const SpotParams& params) : params_(params) { params_.validate(); }

std::vector<MotionSegment> SpotKinematics::turnTo(const robot::BodyState& from, double yaw_rad) const {
  const double delta = wrapAngle(yaw_rad - from.yaw_rad);
  if (std::abs(delta) < 1e-12) return {};
  robot::BodyState to = from;
  to.yaw_rad = wrapAngle(yaw_rad);
  return {{MotionSegment::Kind::kTurn, from, to, std::abs(delta) / params_.turn_rate_radps}};
}

std::vector<MotionSegment> SpotKinematics::driveTo(const robot::BodyState& from, double x_m, double y_m,
                                                   bool reverse) const {
  const double dx = x_m - from.x_m, dy = y_m - from.y_m;
  const double length = std::hypot(dx, dy);
  if (length < 1e-9) return {};
  std::vector<MotionSegment> out = turnTo(from, std::atan2(dy, dx) + (reverse ? kPi : 0.0));
  robot::BodyState start = out.empty() ? from : out.back().to;
  robot::BodyState end = start;
  end.x_m = x_m;
  end.y_m = y_m;
  out.push_back({MotionSegment::Kind::kDrive, start, end, length / params_.speed_mps});
  return out;
}

void SpotKinematics::checkPosture(double pitch_rad, double roll_rad) const {
  constexpr double kSlack = 1e-9;
  if (!(std::abs(pitch_rad) <= params_.pitch_max_rad + kSlack) ||
      !(std::abs(roll_rad) <= params_.roll_max_rad + kSlack)) {
    throw InvalidArgument("posture (pitch " + std::to_string(pitch_rad * kRadToDeg) + " deg, roll " +
                          std::to_string(roll_rad * kRadToDeg) + " deg) exceeds the body limits (" +
                          std::to_string(params_.pitch_max_rad * kRadToDeg) + ", " +
                          std::to_string(params_.roll_max_rad * kRadToDeg) + " deg)");
  }
}

std::vector<MotionSegment> SpotKinematics::observe(const robot::BodyState& from, double pitch_rad, double roll_rad,
                                                   double hold_s) const {
  checkPosture(pitch_rad, roll_rad);
  requireArgument(hold_s >= 0.0 && std::isfinite(hold_s), "observe", "hold_s", hold_s, "must be >= 0");
  auto change = [&](const robot::BodyState& a, double pitch, double roll) {
    robot::BodyState b = a;
    b.pitch_rad = pitch;
    b.roll_rad = roll;
    const double t = robot::tiltTimeS(pitch - a.pitch_rad, roll - a.roll_rad, params_.pitch_rate_radps,
                                      params_.roll_rate_radps);
    return MotionSegment{MotionSegment::Kind::kPosture, a, b, t};
  };
  std::vector<MotionSegment> out;
  out.push_back(change(from, pitch_rad, roll_rad));
  out.push_back({MotionSegment::Kind::kHold, out.back().to, out.back().to, hold_s});
  out.push_back(change(out.back().to, 0.0, 0.0));
  return out;
}

bool footprintCollides(const raycast::MeshScene& scene, const SpotParams& p, double x_m, double y_m,
                       double yaw_rad) {
  const double hl = p.footprint_length_m / 2, hw = p.footprint_width_m / 2;
  const double c = std::cos(yaw_rad), s = std::sin(yaw_rad);
  auto corner = [&](double u, double v) { return Eigen::Vector2d(x_m + c * u - s * v, y_m + s * u + c * v); };
  const Eigen::Vector2d k[4] = {corner(hl, hw), corner(-hl, hw), corner(-hl, -hw), corner(hl, -hw)};
  const std::pair<int, int> edges[6] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {0, 2}, {1, 3}};
  for (const double z : {0.1, 0.3, 0.6}) {
    for (const auto& [a, b] : edges) {
      const Eigen::Vector2d d = k[b] - k[a];
      const Vector3f origin(static_cast<float>(k[a].x()), static_cast<float>(k[a].y()), static_cast<float>(z));
      const Vector3f dir(static_cast<float>(d.x()), static_cast<float>(d.y()), 0.0f);
      if (scene.castRay(origin, dir, static_cast<float>(d.norm())).hit()) return true;
    }
  }
  return false;
}

}  // namespace pose::sim
